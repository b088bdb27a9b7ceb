#!/usr/bin/env bash
# CI stage: a real Slurm on localhost runs a sweep as a job array and a dependent job merges the
# shards (skelarm merge); the merged summary.json must equal the unsharded sweep's byte for byte,
# and the shards' runs the unsharded ones (every metric except wall times, every log channel bit
# for bit). Usage: bash .ci/slurm.sh BUILD_DIR   (as root; slurm-wlm and munge
# installed). The daemons are stopped at the end whatever happened.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
skelarm="$build/tools/skelarm"
work=$(mktemp -d /tmp/skelarm-slurm.XXXXXX)
chmod 755 "$work"
conf="$work/slurm.conf"
host=$(hostname -s)

stop_daemons() {
  SLURM_CONF="$conf" scontrol shutdown >/dev/null 2>&1 || true
  sleep 1
  [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
  [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
  [ -n "${started_munged:-}" ] && runuser -u munge -- munged --stop >/dev/null 2>&1 || true
}
trap stop_daemons EXIT

mkdir -p "$work"/{state,spool,log}
cat > "$conf" <<EOF
ClusterName=skelarm-ci
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=30 State=UP
EOF
export SLURM_CONF="$conf"

echo "-- munged, slurmctld, slurmd on $host"
[ -s /etc/munge/munge.key ] || { dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; }
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if ! munge -n >/dev/null 2>&1; then
  runuser -u munge -- munged
  started_munged=1
fi
munge -n | unmunge >/dev/null
slurmctld -f "$conf"
slurmd -f "$conf"
for _ in $(seq 1 30); do
  sinfo -h -o '%T' 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo

echo "-- a 40-run sweep: 4 array tasks, then a dependent merge job"
sweep="$work/gains.toml"
cp scenarios/reach.toml "$sweep"
cat >> "$sweep" <<'EOF'

[sweep]
"controller.kp" = [100, 150, 200, 300, 400]
"controller.kd" = [20, 30]
"controller.model_error.mass_scale" = { from = 0.9, to = 1.2, count = 4 }
EOF
"$skelarm" sweep "$sweep" --list | wc -l | grep -qx 40
array=$(sbatch --parsable --array=0-3 --chdir="$work" -o "$work/log/shard-%a.out" \
  --wrap "'$skelarm' sweep '$sweep' --no-render --quiet --jobs 1 --out '$work/sharded'; test \$? -le 1")
check=$(sbatch --parsable --dependency=afterok:"$array" --chdir="$work" -o "$work/log/merge.out" \
  --wrap "'$skelarm' merge '$work/sharded' --out '$work/sharded'; echo \$? > '$work/merged.txt'")
"$skelarm" sweep "$sweep" --no-render --quiet --out "$work/whole" || [ $? -le 1 ]

deadline=$((SECONDS + 150))
until [ -f "$work/merged.txt" ]; do
  if [ $SECONDS -gt $deadline ]; then
    echo "slurm: jobs did not finish within 150 s" >&2
    squeue; cat "$work"/log/*.out "$work/log/slurmctld.log" | tail -50 >&2
    exit 1
  fi
  if ! squeue -h -j "$check" 2>/dev/null | grep -q .; then
    sleep 1
    [ -f "$work/merged.txt" ] || { echo "slurm: the merge job ended without running (a shard failed?)" >&2; cat "$work"/log/*.out >&2; exit 1; }
  fi
  sleep 1
done
[ "$(ls "$work"/sharded/shard-*-of-4.json | wc -l)" = 4 ]
[ "$(cat "$work/merged.txt")" -le 1 ] || { echo "slurm: merge failed" >&2; cat "$work/log/merge.out" >&2; exit 1; }

echo "-- the merged summary equals the unsharded sweep's; sharded runs equal the unsharded ones"
/usr/bin/python3 .ci/compare_sweep_runs.py "$work/whole" "$work/sharded" 40
echo "slurm stage: ok"
