#!/usr/bin/env bash
# Bounded fuzzing step for CI: build the libFuzzer configuration (clang) and run each target
# for its share of a fixed time budget on a temporary copy of its seed corpus (the repository
# is not modified). The targets run SKELARM_FUZZ_PARALLEL at a time, in waves, and each gets
# budget / waves seconds, so the whole fuzzing stage takes about the budget.
# Exits non-zero when the build fails or any target reports a crash, a sanitizer finding, a
# timeout or an out-of-memory; the reproducing input is kept in the artifact folder.
#
# Environment (all optional):
#   SKELARM_FUZZ_BUILD_DIR  build folder                        (default: <repo>/build-fuzz)
#   SKELARM_FUZZ_BUDGET     seconds of fuzzing in all           (default: 80)
#   SKELARM_FUZZ_TIME       seconds per target, instead of its share of the budget
#   SKELARM_FUZZ_JOBS       build parallelism                   (default: 2)
#   SKELARM_FUZZ_ARTIFACTS  where reproducers go                (default: <build dir>/fuzz-artifacts)
#   SKELARM_FUZZ_TARGETS    targets to run          (default: "scenario npz export meta_toml")
#   SKELARM_FUZZ_PARALLEL   targets fuzzed at once              (default: 2, one per core)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${SKELARM_FUZZ_BUILD_DIR:-$root/build-fuzz}"
budget="${SKELARM_FUZZ_BUDGET:-80}"
jobs="${SKELARM_FUZZ_JOBS:-2}"
artifacts="${SKELARM_FUZZ_ARTIFACTS:-$build/fuzz-artifacts}"
targets="${SKELARM_FUZZ_TARGETS:-scenario npz export meta_toml}"
parallel="${SKELARM_FUZZ_PARALLEL:-2}"
[ "$parallel" -ge 1 ] 2>/dev/null || parallel=1
count=$(wc -w <<<"$targets")
waves=$(( (count + parallel - 1) / parallel ))
seconds="${SKELARM_FUZZ_TIME:-$(( budget / waves ))}"

echo "== fuzz build ($build)"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DSKELARM_FUZZ=ON \
  -DSKELARM_BUILD_TESTS=OFF -DSKELARM_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
build_targets=()
for t in $targets; do build_targets+=("${t}_fuzz"); done
cmake --build "$build" -j "$jobs" --target "${build_targets[@]}"

# Readable stack traces when llvm-symbolizer is installed; leaks are findings too.
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ]; then
  for s in llvm-symbolizer llvm-symbolizer-14 /usr/lib/llvm-14/bin/llvm-symbolizer; do
    if command -v "$s" >/dev/null 2>&1; then export ASAN_SYMBOLIZER_PATH="$(command -v "$s")"; break; fi
  done
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

work="$(mktemp -d "${TMPDIR:-/tmp}/skelarm-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$artifacts"

# One target: fuzz a copy of its corpus; the exit status is libFuzzer's (0: no finding).
fuzz() {
  local t="$1"
  mkdir -p "$work/$t"
  cp "$here/corpus/$t/"* "$work/$t/"
  # libFuzzer adds inputs to the corpus copy and writes reproducers under $artifacts only.
  (cd "$work" && exec "$build/tests/fuzz/${t}_fuzz" -max_total_time="$seconds" -timeout=5 \
     -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/${t}-" "$work/$t") \
    >"$work/$t.log" 2>&1
}

declare -A status
echo "== fuzzing ${targets// /, }: ${seconds} s each, ${parallel} at a time"
wave=()
run_wave() {
  declare -A pids
  for t in "${wave[@]}"; do fuzz "$t" & pids[$t]=$!; done
  for t in "${wave[@]}"; do if wait "${pids[$t]}"; then status[$t]=0; else status[$t]=$?; fi; done
  wave=()
}
for t in $targets; do
  wave+=("$t")
  if [ "${#wave[@]}" -ge "$parallel" ]; then run_wave; fi
done
if [ "${#wave[@]}" -gt 0 ]; then run_wave; fi

failed=()
for t in $targets; do
  if [ "${status[$t]}" = 0 ]; then
    echo "== ${t}_fuzz: no findings" \
         "($(grep -m1 -oE 'number_of_executed_units: *[0-9]+' "$work/$t.log" | grep -oE '[0-9]+$') inputs," \
         "peak RSS $(grep -m1 -oE 'peak_rss_mb: *[0-9]+' "$work/$t.log" | grep -oE '[0-9]+$') MB)"
  else
    echo "!! ${t}_fuzz FAILED (exit status ${status[$t]}); the end of its output:"
    tail -n 80 "$work/$t.log"
    ls -l "$artifacts" | grep -F "${t}-" || true
    failed+=("$t")
  fi
done

# The finding in short, last, where a log that keeps only its head and tail still shows it:
# the target's own message (oracle failure, uncaught exception, sanitizer report) and the
# reproducer as base64, so it can be rebuilt where the artifact folder is out of reach
# (printf %s | base64 -d > crash).
summarise_finding() {
  local t="$1" f
  echo "-- ${t}_fuzz: what it reported"
  grep -m 8 -E 'ORACLE FAILURE|terminate called|what\(\)|ERROR: |runtime error|SUMMARY' \
    "$work/$t.log" | cut -c1-400 || true
  for f in "$artifacts/${t}-"*; do
    [ -f "$f" ] || continue
    [ "$(stat -c %s "$f")" -le 8192 ] || { echo "-- $(basename "$f"): $(stat -c %s "$f") bytes"; continue; }
    echo "-- $(basename "$f") as base64:"
    base64 -w 0 "$f"
    echo
  done
}

if [ "${#failed[@]}" -ne 0 ]; then
  echo "== fuzzing found problems in: ${failed[*]} (reproducers in $artifacts;" \
       "re-run one with: $build/tests/fuzz/<target>_fuzz <file>)"
  for t in "${failed[@]}"; do summarise_finding "$t"; done
  exit 1
fi
echo "== fuzzing: no findings"
