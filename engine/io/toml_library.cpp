// The toml++ library itself, compiled once into skelarm_io from Debian's libtomlplusplus-dev
// header (the other files of skelarm_io include it with TOML_HEADER_ONLY=0, as declarations).
#define TOML_IMPLEMENTATION
#include <toml++/toml.h>
