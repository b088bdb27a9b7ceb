#!/usr/bin/env bash
# The batch of every example scenario and a sweep shard, --jobs 2 with pictures, under
# ThreadSanitizer (.ci/tsan.cmake, .ci/tsan.supp). Fails when TSan reports anything that the
# suppressions do not cover. Slow (minutes): a nightly or manual CI stage, not a ctest.
# SKELARM_TSAN_ALL=OFF instruments only the job code (a quicker build; see .ci/tsan.cmake).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
build=${SKELARM_TSAN_BUILD:-build-tsan}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELARM_BUILD_BENCH=OFF \
  -DSKELARM_BUILD_NOMALLOC=OFF -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
  -DCMAKE_PROJECT_INCLUDE="$src/.ci/tsan.cmake" -DSKELARM_TSAN_ALL="${SKELARM_TSAN_ALL:-ON}" \
  > /dev/null
cmake --build "$build" -j2 --target skelarm
bin=$PWD/$build/tools/skelarm
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
opts="halt_on_error=0 second_deadlock_stack=1 report_signal_unsafe=0 history_size=4"
opts="$opts suppressions=$src/.ci/tsan.supp exitcode=0"
(cd "$work" && TSAN_OPTIONS="$opts log_path=$work/batch" \
  "$bin" batch "$src"/scenarios/*.toml --jobs 2 --out all --quiet)
(cd "$work" && TSAN_OPTIONS="$opts log_path=$work/sweep" \
  "$bin" sweep "$src/scenarios/reach.toml" --sweep "$src/scenarios/sweeps/gains.toml" \
  --shard 0/4 --jobs 2 --out sw --quiet) || true  # the sweep's thresholds may fail (exit 1)
if compgen -G "$work/batch.*" > /dev/null || compgen -G "$work/sweep.*" > /dev/null; then
  cat "$work"/batch.* "$work"/sweep.* 2> /dev/null
  echo "tsan-batch: ThreadSanitizer reports above" >&2
  exit 1
fi
echo "tsan-batch: no ThreadSanitizer reports"
