#!/usr/bin/env bash
# Submit a skelarm sweep to Slurm: a job array of SHARDS tasks (sweep.sbatch), then the merge
# (merge.sbatch), which waits for the array. Prints both job ids. Run it on a login node:
#   SCENARIO=scenarios/reach.toml SWEEP=scenarios/sweeps/gains.toml SHARDS=8 MAX_PARALLEL=4 \
#     deploy/slurm/submit.sh
# Every setting is an environment variable with a default:
#   SCENARIO      scenario TOML (required)
#   SWEEP         separate [sweep] file (default: none, the scenario's own [sweep])
#   SHARDS        array tasks = shards (default 4)
#   MAX_PARALLEL  tasks running at once, the %K of --array (default: SHARDS)
#   ARRAY         the whole --array value (default 0-$((SHARDS-1))%MAX_PARALLEL); a step works
#                 too: ARRAY=0-30:10 is 4 shards
#   CPUS          CPUs per task = parallel runs per shard (default 2)
#   OUT           shared result folder (default $SCRATCH/skelarm/<scenario>-<date-time>)
#   SKELARM       the skelarm executable (default: skelarm on PATH)
#   RENDER        non-empty: draw each run's pictures (default: --no-render)
#   ALLOW_MISSING non-empty: merge after the array whatever happened (afterany) with
#                 --allow-missing, instead of only after every task succeeded (afterok)
#   PARTITION, TIME, ACCOUNT  passed to sbatch when set
#   SBATCH_EXTRA  more sbatch options for both jobs (word-split)

# Stop at the first failing command, unset variable or failing pipe stage.
set -euo pipefail

# The folder of this script, to find sweep.sbatch and merge.sbatch beside it.
here=$(cd "$(dirname "$0")" && pwd)

# Absolute paths, so the jobs find the files whatever their working folder.
SCENARIO=$(realpath "${SCENARIO:?set SCENARIO to the scenario TOML}")
# The sweep file, absolute too when given.
SWEEP=${SWEEP:+$(realpath "$SWEEP")}
# The shard count and the concurrency limit.
SHARDS=${SHARDS:-4}
MAX_PARALLEL=${MAX_PARALLEL:-$SHARDS}
# The --array value: task IDs 0..SHARDS-1, at most MAX_PARALLEL at once.
ARRAY=${ARRAY:-0-$((SHARDS - 1))%$MAX_PARALLEL}
# CPUs per task; sweep.sbatch runs that many runs in parallel (--jobs).
CPUS=${CPUS:-2}
# One result folder per submission, on shared storage.
OUT=${OUT:-${SCRATCH:-$HOME}/skelarm/$(basename "$SCENARIO" .toml)-$(date +%Y%m%d-%H%M%S)}
# The executable; resolved here so that the jobs run the same one.
SKELARM=${SKELARM:-skelarm}
if [[ $SKELARM == */* ]]; then SKELARM=$(realpath "$SKELARM"); fi
RENDER=${RENDER:-}
ALLOW_MISSING=${ALLOW_MISSING:-}

# Options both jobs share: the site's partition, time limit and account when set, and extras.
common=()
if [ -n "${PARTITION:-}" ]; then common+=(--partition "$PARTITION"); fi
if [ -n "${TIME:-}" ]; then common+=(--time "$TIME"); fi
if [ -n "${ACCOUNT:-}" ]; then common+=(--account "$ACCOUNT"); fi
# shellcheck disable=SC2206  # SBATCH_EXTRA is meant to be split into words
if [ -n "${SBATCH_EXTRA:-}" ]; then common+=($SBATCH_EXTRA); fi

# The logs go beside the results, one file per task (%A array id, %a task ID, %j job id).
mkdir -p "$OUT/logs"

# The variables the jobs read, passed explicitly (on top of the submitting environment).
vars="ALL,SKELARM=$SKELARM,SCENARIO=$SCENARIO,SWEEP=$SWEEP,OUT=$OUT,RENDER=$RENDER"
vars+=",ALLOW_MISSING=$ALLOW_MISSING"

# Check the scenario and count its runs before queueing anything (exit 2 on bad input).
list=(sweep "$SCENARIO" --list)
if [ -n "$SWEEP" ]; then list+=(--sweep "$SWEEP"); fi
runs=$("$SKELARM" "${list[@]}" | wc -l)

# The array. --parsable prints just the job id (";cluster" on a multi-cluster site: cut it).
array=$(sbatch --parsable "${common[@]}" --array="$ARRAY" --cpus-per-task="$CPUS" \
  --export="$vars" --output="$OUT/logs/sweep-%A_%a.out" "$here/sweep.sbatch")
array=${array%%;*}

# The merge waits for the array: afterok = only when every task succeeded (a failed shard
# leaves the merge pending with DependencyNeverSatisfied; scancel it, rerun the shard and
# submit merge.sbatch alone). afterany = when every task ended, succeeded or not; only
# meaningful with --allow-missing, which ALLOW_MISSING gives merge.sbatch.
if [ -n "$ALLOW_MISSING" ]; then dep="afterany:$array"; else dep="afterok:$array"; fi
merge=$(sbatch --parsable "${common[@]}" --dependency="$dep" --export="$vars" \
  --output="$OUT/logs/merge-%j.out" "$here/merge.sbatch")
merge=${merge%%;*}

# Report what was queued: the job ids first, on one line each, for scripts (ids=$(submit.sh)).
echo "array $array"
echo "merge $merge"
echo "submit: $runs runs in $SHARDS shards (--array=$ARRAY, $CPUS CPUs each), merge after $dep" >&2
echo "submit: results in $OUT/shards, report in $OUT/merged, logs in $OUT/logs" >&2
