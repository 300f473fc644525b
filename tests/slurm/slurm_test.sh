#!/usr/bin/env bash
# A real single-node Slurm cluster (Debian's slurm-wlm and munge), started and
# stopped by this test: studies/smoke.yaml submitted as the README says, one
# task cancelled, the study resumed as documented, the dependent merge run,
# and the merged file compared bit for bit with a local `torsim study`; then a
# combine: refine study (the tests' region plugin) submitted the same way, its
# rounds run as arrays of shards by its driver job, the driver cancelled and
# resumed, the file compared with a local refinement's.
#   slurm_test.sh TORSIM SOURCE_DIR WORK_DIR REGION_PLUGIN_DIR
# Exit 77 (ctest: skipped, with the reason printed) where Slurm cannot start.
set -euo pipefail
torsim=$1 src=$2 D=$3/slurm region=$4
skip() { echo "SKIP: $*"; exit 77; }
for b in munged slurmctld slurmd sbatch squeue scancel sinfo runuser; do
  command -v "$b" >/dev/null || skip "$b is not installed (cmake/install-deps.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" = 0 ] || skip "starting slurmd needs root"
[ -r /etc/munge/munge.key ] || skip "no /etc/munge/munge.key (reinstall munge)"
id munge >/dev/null 2>&1 || skip "no munge user"

rm -rf "$D"
mkdir -p "$D/state" "$D/spool" "$D/run"
# munged runs as the munge user: its files live where that user can reach them
# even if the build tree sits in a private folder (mktemp -d is mode 700).
M=$(mktemp -d /tmp/torsim-munge.XXXXXX)
chmod 755 "$M"
mkdir -p "$M/munge" "$M/munge-socket"
ln -s "$M/munge" "$D/munge"
ln -s "$M/munge-socket" "$D/munge-socket"
cp /etc/munge/munge.key "$M/munge/munge.key"
chown -R munge:munge "$M/munge" "$M/munge-socket"
chmod 700 "$M/munge"
chmod 755 "$M/munge-socket"  # munged: every client must reach the socket
chmod 400 "$D/munge/munge.key"

pids=()
stop() {  # what this test started, by its pid files
  for f in "$D/run/slurmd.pid" "$D/run/slurmctld.pid" "$M/munge/munged.pid"; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
  done
  sleep 1
  for f in "$D/run/slurmd.pid" "$D/run/slurmctld.pid" "$M/munge/munged.pid"; do
    [ -f "$f" ] && kill -9 "$(cat "$f")" 2>/dev/null || true
  done
  rm -rf "$M"
}
trap stop EXIT

runuser -u munge -- munged --socket="$M/munge-socket/munge.sock" --pid-file="$M/munge/munged.pid" \
  --key-file="$M/munge/munge.key" --log-file="$M/munge/munged.log" \
  --seed-file="$M/munge/munged.seed" || skip "munged does not start: $(tail -3 "$M/munge/munged.log" 2>/dev/null)"

host=$(hostname -s)
node=$(slurmd -C | head -1 | sed "s/^NodeName=[^ ]*/NodeName=$host NodeAddr=127.0.0.1/")
base=$(( 20000 + $$ % 20000 ))
cat > "$D/slurm.conf" <<CONF
ClusterName=torsimtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$base
SlurmdPort=$((base + 1))
AuthType=auth/munge
AuthInfo=socket=$M/munge-socket/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/run/slurmctld.pid
SlurmdPidFile=$D/run/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerParameters=sched_interval=1
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
KillWait=10
$node State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$D/slurm.conf
slurmctld -f "$SLURM_CONF" || skip "slurmctld does not start: $(tail -3 "$D/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" || skip "slurmd does not start: $(tail -3 "$D/slurmd.log" 2>/dev/null)"
for i in $(seq 60); do
  [ "$(sinfo -h -o %T 2>/dev/null | head -1)" = idle ] && break
  sleep 0.5
done
[ "$(sinfo -h -o %T 2>/dev/null | head -1)" = idle ] || skip "the node did not come up: $(sinfo 2>&1 | tail -2)"
echo "slurm up: $(sinfo -h -o '%N %c CPUs %T')"

wait_queue() {  # until no job is left (or fail after $1 s)
  for i in $(seq $(( $1 * 2 ))); do
    [ -z "$(squeue -h 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  echo "jobs still queued after $1 s:"; squeue; return 1
}

out=$D/out
submit=("$src/studies/slurm-submit.sh" "$src/studies/smoke.yaml" --shards 4 --out "$out" --cpus 2)
export TORSIM=$torsim

# A request no node can meet is refused at once, not left PENDING.
if "${submit[@]:0:4}" --out "$out" --cpus 99 2>"$D/err.txt"; then
  echo "FAIL: --cpus 99 was accepted"; exit 1
fi
grep -q "largest node has" "$D/err.txt" || { cat "$D/err.txt"; exit 1; }

# An array index that is not a shard of the count (a hand-made submission)
# fails with a message, and runs nothing.
bad=$(sbatch --parsable --array=5 --output="$D/bad-%a.out" \
      --export=ALL,TORSIM="$torsim",TORSIM_STUDY="$src/studies/smoke.yaml",TORSIM_OUT="$D/bad",TORSIM_SHARDS=4 \
      "$src/studies/slurm-task.sh")
wait_queue 60
grep -q "array index 5 is not a shard of 1..4" "$D/bad-5.out" || { echo "FAIL: bad array index"; cat "$D/bad-5.out"; exit 1; }
[ ! -e "$D/bad" ] || { echo "FAIL: the bad task wrote something"; exit 1; }

# The README's submission; tasks take the whole node (2 CPUs), so they run one
# at a time and task 4 is still pending when it is cancelled.
"${submit[@]}" | tee "$D/submit1.txt"
job=$(sed -n 's/.* submitted as job \([0-9]*\)$/\1/p' "$D/submit1.txt" | head -1)
scancel "${job}_4"
wait_queue 120
for k in 1 2 3; do [ -f "$out/smoke-shard${k}of4.h5" ] || { echo "FAIL: shard $k missing"; ls "$out" "$out/logs"; cat "$out"/logs/*; exit 1; }; done
[ ! -f "$out/smoke-shard4of4.h5" ] || { echo "FAIL: the cancelled shard ran"; exit 1; }
[ ! -f "$out/smoke.h5" ] || { echo "FAIL: the merge ran without shard 4"; exit 1; }
set +e
"$torsim" status "$src/studies/smoke.yaml" --shards 4 --dir "$out" | tee "$D/status1.txt"
rc=$?
set -e
[ $rc = 3 ] && grep -q "6 of 8 runs done, 2 missing" "$D/status1.txt" || { echo "FAIL: status rc $rc"; exit 1; }

# Resume as documented: the same command again; only shard 4 is submitted.
"${submit[@]}" | tee "$D/submit2.txt"
grep -q "shards 4 of 4 submitted" "$D/submit2.txt" || { echo "FAIL: finished shards resubmitted"; exit 1; }
wait_queue 120
[ -f "$out/smoke.h5" ] || { echo "FAIL: no merged file"; ls "$out"; cat "$out"/logs/*merge*; exit 1; }
"$torsim" status "$src/studies/smoke.yaml" --shards 4 --dir "$out" >/dev/null

"$torsim" study "$src/studies/smoke.yaml" -o "$D/local.h5" -q >/dev/null
# Two study files equal bit for bit but for the timing variables; KEY=VALUE
# pairs are root attributes the second must have.
same_study() {
  /usr/bin/python3 - "$@" <<'PY'
import sys
import h5py
import numpy as np
timing = {"wall_time", "run_seconds", "round_wall_seconds", "round_run_seconds"}
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    assert sorted(a) == sorted(b), (sorted(a), sorted(b))
    for n in a:
        if n in timing:
            continue
        x, y = a[n][()], b[n][()]
        assert x.shape == y.shape, n
        if x.dtype.kind == "f":
            assert x.tobytes() == y.tobytes(), n + " differs bitwise"
        else:
            assert np.array_equal(x, y), n
    for kv in sys.argv[3:]:
        k, v = kv.split("=")
        assert str(b.attrs[k]) == v, (k, b.attrs[k], v)
    print(f"{sys.argv[2]}: {b['run'].size} runs, {sys.argv[1]}'s bit for bit")
PY
}
same_study "$D/local.h5" "$out/smoke.h5" total_runs=8 study_runs=8
echo "merged file of the Slurm shards equals the local study bit for bit"
echo "slurm: submit, cancel, resume, dependent merge: ok"

# combine: refine: a driver job (1 CPU) and each round an array of 2 one-CPU
# shards sharing the run cache; the driver computes no run itself.
cat > "$D/disk.yaml" <<YAML
base: $src/configs/paper-reference.yaml
set:
  plugin_path: [$region]
  contact.torsion: {plugin: region, params: {shape: circle, radius: 0.5}}
  t_end: 0.001
  output.series: false
combine: refine
refine: {classify: status, initial: 5, levels: 2}
axes:
  - {key: contact.torsion.params.x, range: [-1, 1]}
  - {key: contact.torsion.params.y, range: [-1, 1]}
YAML
rout=$D/refine
"$src/studies/slurm-submit.sh" "$D/disk.yaml" --shards 2 --out "$rout" --cpus 1 | tee "$D/submit3.txt"
grep -q "the refinement of disk (combine: refine" "$D/submit3.txt" || { echo "FAIL: no driver job"; exit 1; }
# The driver cancelled while round 1's array runs; the same command resumes it.
for i in $(seq 240); do
  [ -n "$(squeue -h -n torsim-disk-round1 -o %A)" ] && break
  sleep 0.5
done
[ -n "$(squeue -h -n torsim-disk-round1 -o %A)" ] || { echo "FAIL: no round 1"; squeue; cat "$rout"/logs/*; exit 1; }
scancel --name=torsim-disk-refine
wait_queue 240
[ ! -f "$rout/disk.h5" ] || { echo "FAIL: the cancelled driver finished"; exit 1; }
"$src/studies/slurm-submit.sh" "$D/disk.yaml" --shards 2 --out "$rout" --cpus 1 > "$D/submit4.txt"
wait_queue 240
grep -q "round 1: its 2 shards are done" "$rout"/logs/torsim-disk-refine-*.out \
  || { echo "FAIL: the resumed driver ran round 1 again"; cat "$rout"/logs/torsim-disk-refine-*.out; exit 1; }
[ -f "$rout/disk.h5" ] || { echo "FAIL: no refinement file"; ls -R "$rout"; cat "$rout"/logs/*; exit 1; }
grep -q "left 0 runs out of the cache" "$rout"/logs/torsim-disk-refine-*.out \
  || { echo "FAIL: the driver computed runs"; cat "$rout"/logs/torsim-disk-refine-*.out; exit 1; }
n_tasks=$(ls "$rout"/logs/torsim-disk-round*_*.out | wc -l)
[ "$n_tasks" = 6 ] || { echo "FAIL: $n_tasks round tasks, not 3 rounds x 2"; ls "$rout/logs"; exit 1; }
"$torsim" status "$D/disk.yaml" --dir "$rout" | grep -q "done: $rout/disk.h5" || { echo "FAIL: status"; exit 1; }
[ ! -e "$rout/disk.rounds" ] && [ ! -e "$rout/disk.h5.refine" ] || { echo "FAIL: left over"; ls "$rout"; exit 1; }
"$torsim" study "$D/disk.yaml" -o "$D/disk-local.h5" -q >/dev/null
same_study "$D/disk-local.h5" "$rout/disk.h5" refine_rounds=3
echo "refinement on Slurm: 3 rounds of 2 shards, the local refinement's file bit for bit"
echo "slurm: combine: refine, rounds as arrays: ok"
