#!/usr/bin/env bash
# Merge the shards of a skelarm sweep into one report. submit.sh queues it after the array
# with --dependency=afterok:<array job id> (every task succeeded) or, with ALLOW_MISSING=1,
# afterany:<array job id> (every task ended, however) and --allow-missing. Alone:
#   OUT=$SCRATCH/gains sbatch deploy/slurm/merge.sbatch
#
#SBATCH --job-name=skelarm-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=skelarm-merge-%j.out
# (%j is this job's id.)

# Stop at the first failing command, unset variable or failing pipe stage.
set -euo pipefail

# The skelarm executable (a path, or a name on PATH).
SKELARM=${SKELARM:-skelarm}
# The folder the sweep tasks wrote into: shards in $OUT/shards, the merge goes to $OUT/merged.
OUT=${OUT:?set OUT to the folder given to sweep.sbatch}
# Non-empty: merge what is there and only list the missing runs (--allow-missing).
ALLOW_MISSING=${ALLOW_MISSING:-}

# Say what this job merges, for the log file.
echo "skelarm merge: $OUT/shards -> $OUT/merged on $(hostname)"

# The merge command: reads every shard-I-of-N.json and run folder under $OUT/shards, checks
# each expanded run is there exactly once, writes index.html, summary.json, junit.xml and
# summary.md into $OUT/merged. Exit 1 (the job FAILS) when a run is missing or duplicated,
# unless --allow-missing; the missing runs are named in this job's log.
args=(merge "$OUT/shards" --out "$OUT/merged")
# Accept a partial sweep when asked to.
if [ -n "$ALLOW_MISSING" ]; then args+=(--allow-missing); fi

# Run it; its exit code is the job's.
"$SKELARM" "${args[@]}"

# Where to look.
echo "skelarm merge: open $OUT/merged/index.html (summary: $OUT/merged/summary.md)"
