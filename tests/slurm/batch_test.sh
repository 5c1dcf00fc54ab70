#!/bin/sh
# `ndtslam batch --slurm` end to end on a real single-node Slurm started here:
# munged, slurmctld and slurmd from Debian's packages with a slurm.conf in a temp folder, run
# as root. The same manifest runs locally and through Slurm; the aggregated tables must be
# identical. Only the daemons started here are stopped. Exit 77 (ctest: skipped) with the
# reason where Slurm cannot start.
# Usage: batch_test.sh NDTSLAM_BINARY TEST_DATA_DIR
set -u
NDTSLAM=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
DATA=$(cd "$2" && pwd)
T=""  # the temp folder, once made: skip() and fail() may run before it exists
skip() {
    echo "SKIPPED: $*"
    [ -n "$T" ] && for f in "$T"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -5 "$f"; }; done
    exit 77
}
fail() {
    echo "FAILED: $*"
    [ -n "$T" ] && for f in "$T"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done
    exit 1
}
for b in munged mungekey slurmctld slurmd sbatch scontrol; do
    command -v "$b" > /dev/null 2>&1 || skip "$b not installed (scripts/setup installs slurmctld slurmd slurm-client munge)"
done
[ "$(id -u)" = 0 ] || skip "slurmd needs root here"
T=$(mktemp -d /tmp/ndtslam-slurm-XXXXXX)
[ -d /sys/fs/cgroup ] || { rmdir "$T"; T=""; skip "no cgroup filesystem at /sys/fs/cgroup (slurmd needs it; a chroot without /sys?)"; }
chmod 755 "$T"
stop() {
    for p in slurmd slurmctld munged; do
        [ -f "$T/$p.pid" ] || continue
        pid=$(cat "$T/$p.pid")
        kill "$pid" 2> /dev/null
        # Bounded wait for it to exit before its folder goes.
        i=0
        while kill -0 "$pid" 2> /dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    done
    rm -rf "$T"
}
trap stop EXIT INT TERM

HOST=$(hostname -s)
CPUS=$(nproc)
# Ports that nothing else uses: from the temp folder's name, within 20000-29999.
PORT=$(( 20000 + $(printf '%s' "$T" | cksum | cut -d' ' -f1) % 9990 ))
mungekey -c -k "$T/munge.key" > /dev/null 2>&1 || skip "mungekey cannot create a key"
chmod 600 "$T/munge.key"
munged -f --key-file="$T/munge.key" --socket="$T/munge.sock" --pid-file="$T/munged.pid" \
    --log-file="$T/munged.log" --seed-file="$T/munge.seed" || skip "munged does not start (see $T/munged.log)"
mkdir -p "$T/state" "$T/spool"
cat > "$T/slurm.conf" << CONF
ClusterName=ndtslamtest
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge.sock
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$HOST CPUs=$CPUS State=UNKNOWN
PartitionName=ndtslam Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"
slurmctld -f "$SLURM_CONF" > "$T/slurmctld.start.log" 2>&1 || skip "slurmctld does not start (see its log)"
slurmd -f "$SLURM_CONF" > "$T/slurmd.start.log" 2>&1 || skip "slurmd does not start (see its log)"
# Wait for the controller to answer (it forks before it listens): bounded readiness poll.
i=0
until scontrol ping 2> /dev/null | grep -q UP; do
    i=$((i + 1))
    [ $i -gt 100 ] && skip "slurmctld does not answer"
    sleep 0.2
done

# The manifest: two KITTI slices with ground truth and one broken drive.
W="$T/work"
mkdir -p "$W/broken"
cp "$DATA/kitti00/seq/velodyne/000000.bin" "$W/broken/000000.bin"
head -c 1001 "$DATA/kitti00/seq/velodyne/000001.bin" > "$W/broken/000001.bin"
S="$DATA/kitti00/seq"
cat > "$W/drives.yaml" << YAML
- name: kitti-a
  input: $S
  count: 8
  gt: $S/poses.txt
  gt_format: kitti
  gt_calib: $S/calib.txt
  gt_times: $S/times.txt
- name: broken
  input: broken
- name: kitti-b
  input: $S
  start: 10
  count: 8
  mode: paper
  gt: $S/poses.txt
  gt_format: kitti
  gt_calib: $S/calib.txt
  gt_times: $S/times.txt
YAML
"$NDTSLAM" batch "$W/drives.yaml" --out "$W/local" --jobs 2 --quiet
[ $? = 1 ] || fail "local batch: expected exit 1 (one broken drive)"
OUT=$("$NDTSLAM" batch "$W/drives.yaml" --out "$W/slurm" --slurm --partition ndtslam --time 00:10:00) || fail "batch --slurm: $OUT"
echo "$OUT"
AGG=$(printf '%s' "$OUT" | sed -n 's/.*aggregation job \([0-9]*\).*/\1/p')
[ -n "$AGG" ] || fail "no aggregation job id in: $OUT"
# Block until the aggregation job has ended (sbatch --wait on a job that depends on it).
timeout 600 sbatch --wait --quiet --partition ndtslam --dependency=afterany:"$AGG" --output=/dev/null --wrap true \
    || fail "waiting for the aggregation job"
[ -f "$W/slurm/batch.md" ] || fail "no batch.md from the Slurm aggregation job (logs in $W/slurm/slurm)"
cmp "$W/local/batch.md" "$W/slurm/batch.md" || { diff "$W/local/batch.md" "$W/slurm/batch.md"; fail "Slurm and local results differ"; }
grep -q '"status": "failed"' "$W/slurm/broken/entry.json" || fail "the broken drive is not recorded as failed"
grep -q '| kitti-a | ok |' "$W/slurm/batch.md" || fail "kitti-a did not finish"
echo "Slurm batch = local batch ($(grep -c '^| kitti' "$W/slurm/batch.md") drives done, 1 failure recorded)"
exit 0
