// The toml++ library itself, compiled once into skelarm_io from Debian's libtomlplusplus-dev
// header (the other files of skelarm_io include it with TOML_HEADER_ONLY=0, as declarations).
// Built as Debian builds libtomlplusplus.so: assertions off here whatever the build's flags
// (the fuzzing build undefines NDEBUG), sanitizers off (engine/io/CMakeLists.txt); see
// docs/notes/toml-plusplus.md.
#ifndef NDEBUG
#define NDEBUG
#endif
#define TOML_IMPLEMENTATION
#include <toml++/toml.h>
