#!/usr/bin/env bash
# One shard of a skelarm sweep, as one task of a Slurm job array. Submit it with submit.sh
# (which also queues the merge), or alone:
#   SCENARIO=$PWD/scenarios/reach.toml SWEEP=$PWD/scenarios/sweeps/gains.toml OUT=$SCRATCH/gains \
#     sbatch --array=0-3%2 deploy/slurm/sweep.sbatch
#
# --array: the task IDs. skelarm takes its shard from SLURM_ARRAY_TASK_ID, _COUNT, _MIN and
# _STEP: shard = (ID - MIN) / STEP, shard count = COUNT, and the shard runs the runs whose
# index ≡ shard (mod COUNT). So
#   --array=0-3      4 shards, IDs 0 1 2 3
#   --array=0-15%4   16 shards, at most 4 running at once (%K only limits concurrency)
#   --array=10-40:10 4 shards with IDs 10 20 30 40 (a step; they are shards 0 1 2 3)
# An ID list with gaps (--array=1,5,6) is refused: give contiguous IDs or a constant step.
# The options on the sbatch command line replace the #SBATCH defaults below.
#
#SBATCH --job-name=skelarm-sweep
#SBATCH --array=0-3%4
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=skelarm-sweep-%A_%a.out
# (%A is the array's job id, %a the task ID: one log file per shard.)

# Stop at the first failing command, unset variable or failing pipe stage.
set -euo pipefail

# The skelarm executable (a path, or a name on PATH).
SKELARM=${SKELARM:-skelarm}
# The scenario; a relative path is taken from the submission folder (Slurm's working folder).
SCENARIO=${SCENARIO:?set SCENARIO to the scenario TOML (with a [sweep] table, or give SWEEP)}
# Optional separate sweep file (--sweep); empty: the scenario's own [sweep] table.
SWEEP=${SWEEP:-}
# Where the shards write; every task must see the same folder (shared storage). Default:
# one folder per array job under $SCRATCH (or $HOME when the site has no SCRATCH).
OUT=${OUT:-${SCRATCH:-$HOME}/skelarm/${SLURM_ARRAY_JOB_ID:-manual}}
# Rerunning one shard: SHARD=I/N gives --shard I/N, which wins over the array variables.
# Submit it as a one-task array (a lone `--array=2` would be shard 0 of 1, the whole sweep):
#   SHARD=2/4 OUT=... SCENARIO=... sbatch --array=0 deploy/slurm/sweep.sbatch
SHARD=${SHARD:-}
# Pictures of each run: empty (the default) means --no-render; RENDER=1 draws them.
RENDER=${RENDER:-}

# Say what this task is, for the log file.
echo "skelarm sweep: ${SHARD:+shard $SHARD, }task ${SLURM_ARRAY_TASK_ID:-?} of array ${SLURM_ARRAY_JOB_ID:-?}" \
  "(${SLURM_ARRAY_TASK_COUNT:-?} tasks, min ${SLURM_ARRAY_TASK_MIN:-?}," \
  "step ${SLURM_ARRAY_TASK_STEP:-1}) on $(hostname) -> $OUT/shards"

# The run command. No --shard: skelarm reads SLURM_ARRAY_TASK_* itself. --jobs: one parallel
# run per CPU Slurm gave the task. Each run lands in $OUT/shards/<run name>/ and the task
# writes $OUT/shards/shard-I-of-N.json (the shard's runs and their exit codes).
args=(sweep "$SCENARIO" --out "$OUT/shards" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet)
# The explicit shard when rerunning one.
if [ -n "$SHARD" ]; then args+=(--shard "$SHARD"); fi
# Add the sweep file when one is given.
if [ -n "$SWEEP" ]; then args+=(--sweep "$SWEEP"); fi
# No pictures unless asked for.
if [ -z "$RENDER" ]; then args+=(--no-render); fi

# Run it, keeping the exit code instead of letting set -e end the script.
rc=0
"$SKELARM" "${args[@]}" || rc=$?

# Exit code 1 means every run finished but some failed a threshold or diverged: that is a
# result, recorded in the manifest, which the merge reports. The task still succeeds so that
# the merge's --dependency=afterok fires. Anything else (2 bad input, 3 unwritable output,
# 4 a bug, 130/143 a signal: no manifest) fails the task, and the merge will not run.
if [ "$rc" -le 1 ]; then
  exit 0
fi
echo "skelarm sweep: exit code $rc" >&2
exit "$rc"
