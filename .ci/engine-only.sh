#!/usr/bin/env bash
# The engine builds and passes its tests with Eigen, NLopt and Boost alone. Run by .ci/run inside
# its own mount namespace (unshare -m), where the headers of every other library skelarm uses
# (TOML, JSON, zip, zlib, GL, PNG, FreeType, CLI11) are hidden: a directory behind an empty
# one, a single header behind a file that stops the compiler.
set -euo pipefail
cd "$(dirname "$0")/.."
hidden_dir=$(mktemp -d)
hidden_header=$(mktemp --suffix=.h)
echo '#error "hidden by .ci/engine-only.sh: the engine must not need this header"' > "$hidden_header"
for d in toml++ nlohmann CLI GL EGL GLES GLES2 GLES3 KHR freetype2 libpng16; do
  [ -d "/usr/include/$d" ] && mount --bind "$hidden_dir" "/usr/include/$d"
done
for f in zip.h png.h pngconf.h zlib.h; do
  [ -f "/usr/include/$f" ] && mount --bind "$hidden_header" "/usr/include/$f"
done
build=${SKELARM_ENGINE_ONLY_BUILD:-build-engine-only}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELARM_ENGINE_ONLY=ON > /dev/null
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2
