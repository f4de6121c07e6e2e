#!/usr/bin/env bash
# Runs the `dem reproduce --quick` campaign twice — locally, and as a job array on a real
# single-node Slurm cluster brought up on this machine — and checks that both collect into
# the same summary.json outside `provenance`, and that a mixed campaign (half the members
# from each) does too. Needs root (installs Debian's slurmctld, slurmd, slurm-client, munge
# if missing). No systemd: munged, slurmctld and slurmd are started here in the foreground
# and stopped by their own PIDs on exit.
#   usage: [DEM=target/debug/dem] bash scripts/slurm_check.sh [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
work=${1:-$(mktemp -d /tmp/pc04-slurm.XXXXXX)}
mkdir -p "$work"
work=$(cd "$work" && pwd)

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  echo "installing slurmctld slurmd slurm-client munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null ||
    { apt-get update >/dev/null && apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null; }
fi
# DEM=path/to/dem uses an existing binary (CI passes the one `cargo test` built with the
# optimised test profile, to save a second compilation); otherwise build the release one
if [ -n "${DEM:-}" ]; then
  dem=$(cd "$(dirname "$DEM")" && pwd)/$(basename "$DEM")
else
  cargo build --release -p dem-cli
  dem=$repo/target/release/dem
fi
[ -x "$dem" ] || { echo "no dem binary at $dem" >&2; exit 1; }

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# munge: a key of our own, a socket of our own
mkdir -p "$work/munge" && chmod 700 "$work/munge"
[ -f "$work/munge/munge.key" ] || dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$work/munge/munge.key"
sock=$work/munge/munge.socket
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$sock" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/munge.seed" \
  > "$work/munge/munged.out" 2>&1 &
pids+=($!)

node=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/{printf "%d", $2/1024*0.8}' /proc/meminfo)
mkdir -p "$work/slurm/state" "$work/slurm/spool"
export SLURM_CONF=$work/slurm/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=pc04check
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmctldPort=6817
SlurmdPort=6818
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/slurmctld.log
SlurmdLogFile=$work/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=check Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -f "$SLURM_CONF" > "$work/slurm/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurm/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  state=$(sinfo -h -n "$node" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || { echo "Slurm node not idle (state '$state'); logs in $work/slurm" >&2; tail -20 "$work/slurm/slurmctld.log" "$work/slurm/slurmd.log" >&2 || true; exit 1; }
echo "Slurm up: node $node, $cpus CPUs, ${mem} MB"

# 1. the cluster campaign: plan, one array task per member, collect
"$dem" reproduce plan --out "$work/cluster" --quick
( cd / && timeout 1800 sbatch --wait "$work/cluster/reproduce.sbatch" ) ||
  { echo "the Slurm array failed or timed out; task logs in $work/cluster/slurm" >&2; tail -5 "$work/cluster/slurm/"*.out >&2 || true; exit 1; }
"$dem" reproduce collect --out "$work/cluster" > /dev/null

# 2. the same campaign locally, all three steps in one command
"$dem" reproduce --out "$work/local" --quick > /dev/null

# 3. a mixed campaign: even members from the cluster, odd ones from the local run
mkdir -p "$work/mixed/members"
cp "$work/cluster/plan.json" "$work/mixed/"
i=0
for f in $(ls "$work/cluster/members" | sort); do
  if [ $((i % 2)) = 0 ]; then cp "$work/cluster/members/$f" "$work/mixed/members/"; else cp "$work/local/members/$f" "$work/mixed/members/"; fi
  i=$((i + 1))
done
"$dem" reproduce collect --out "$work/mixed" > /dev/null

python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
def load(name):
    s = json.load(open(f"{work}/{name}/summary.json"))
    s.pop("provenance")
    return s
cluster, local, mixed = load("cluster"), load("local"), load("mixed")
assert cluster["members_done"] == cluster["members_planned"], cluster["missing"]
assert cluster == local, "cluster and local summaries differ outside provenance"
assert cluster == mixed, "mixed and cluster summaries differ outside provenance"
print(f"slurm check passed: {cluster['members_done']} members; cluster, local and mixed summary.json agree outside provenance")
PY
for b in "$work/cluster/beds/"*.snap; do
  cmp "$b" "$work/local/beds/$(basename "$b")" || { echo "bed $(basename "$b") differs between cluster and local" >&2; exit 1; }
done
echo "bed snapshots identical between cluster and local"

# 4. the fast preset (--fast): members side by side (--jobs 2) and one after the other on two
# threads (--jobs 1 --threads 2) give the same summary outside provenance, which names the preset
# (the quick beds run on one range whatever the pool: the thread split is tested in
# tests/physics/t11_threads*.rs)
for j in 2 1; do
  mkdir -p "$work/fast$j/beds" && cp "$work/local/beds/"*.snap "$work/fast$j/beds/"
done
"$dem" reproduce --out "$work/fast2" --quick --fast --jobs 2 > /dev/null
"$dem" reproduce --out "$work/fast1" --quick --fast --jobs 1 --threads 2 > /dev/null
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
a, b = (json.load(open(f"{work}/fast{j}/summary.json")) for j in (2, 1))
plan = json.load(open(f"{work}/fast2/plan.json"))
preset = a["provenance"]["preset"]
assert preset["name"] == "fast" and plan["sizes"]["dt_s"] == preset["dt_s"], preset
assert plan["sizes"]["integrator"] == preset["integrator"] == "PredictedVelocity"
assert a["members_done"] == a["members_planned"], a["missing"]
a.pop("provenance"); b.pop("provenance")
assert a == b, "--fast: --jobs 2 and --jobs 1 summaries differ outside provenance"
print(f"fast check passed: {a['members_done']} members at dt {preset['dt_s']} s; --jobs 2 and --jobs 1 agree")
PY
