#!/usr/bin/env bash
# The scene half of render (plain-data scenes, plots, tessellation) builds and passes its tests
# with no GL package, and render itself configures without one. Run by .ci/run inside its own
# mount namespace (unshare -m), where the GL, EGL and OSMesa headers are hidden.
set -euo pipefail
cd "$(dirname "$0")/.."
hidden_dir=$(mktemp -d)
for d in GL EGL GLES GLES2 GLES3 KHR; do
  [ -d "/usr/include/$d" ] && mount --bind "$hidden_dir" "/usr/include/$d"
done
build=${SKELARM_SCENE_BUILD:-build-scene-no-gl}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELARM_WITH_OSMESA=OFF \
  -DSKELARM_WITH_EGL=OFF -DSKELARM_BUILD_BENCH=OFF -DSKELARM_BUILD_NOMALLOC=OFF > /dev/null
cmake --build "$build" -j2 --target skelarm_scene_tests skelarm_render
ctest --test-dir "$build" --output-on-failure -j2 -R '^scene:'
