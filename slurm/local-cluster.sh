#!/usr/bin/env bash
# A single-node SLURM cluster on this machine, for trying slurm/submit.sh without a real
# cluster and for tests/slurm (Debian 12: slurm-wlm and munge, as root; loopback only).
#   slurm/local-cluster.sh start BASE    daemons with state, logs and config under BASE;
#                                        prints the SLURM_CONF to export for the clients
#   slurm/local-cluster.sh stop BASE     SIGTERM to the daemons whose pids are under BASE
# Everything stays under BASE; nothing system-wide is touched.
set -euo pipefail
cmd=${1:-} base=${2:-}
[ -n "$cmd" ] && [ -n "$base" ] || { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
mkdir -p "$base"
base=$(cd "$base" && pwd)
conf=$base/slurm.conf

stop() {
  local p f pid
  for p in slurmd slurmctld munged; do
    f=$base/run/$p.pid
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
    # Wait until it is gone, so its state files are complete before BASE is removed.
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    rm -f "$f"
  done
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "local-cluster.sh: start or stop, got $cmd" >&2; exit 2; }
for b in munged mungekey slurmctld slurmd sbatch; do
  command -v "$b" >/dev/null || { echo "local-cluster.sh: $b missing (scripts/install-deps.sh)" >&2; exit 2; }
done
stop
mkdir -p "$base"/munge/{run,key,log,lib} "$base"/state/{ctld,d} "$base"/run "$base"/log
chmod 755 "$base" "$base/munge" "$base/munge/run"
# munged refuses a socket whose every ancestor directory is not executable by all.
d=$base
while [ "$d" != / ]; do
  d=$(dirname "$d")
  [ "$(( 0$(stat -c %a "$d") & 1 ))" -eq 1 ] ||
    { echo "local-cluster.sh: $d is not executable by all (munged needs that); chmod o+x it or pick another BASE" >&2; exit 2; }
done
chmod 700 "$base/munge/key" "$base/munge/log" "$base/munge/lib"
[ -f "$base/munge/key/munge.key" ] || mungekey --create --keyfile="$base/munge/key/munge.key"
chmod 600 "$base/munge/key/munge.key"
cpus=$(nproc)
cat > "$conf" <<CONF
ClusterName=efference
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=${EFFERENCE_SLURMCTLD_PORT:-6817}
SlurmdPort=${EFFERENCE_SLURMD_PORT:-6818}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$base/munge/run/munge.socket
StateSaveLocation=$base/state/ctld
SlurmdSpoolDir=$base/state/d
SlurmctldPidFile=$base/run/slurmctld.pid
SlurmdPidFile=$base/run/slurmd.pid
SlurmctldLogFile=$base/log/slurmctld.log
SlurmdLogFile=$base/log/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
setsid munged -F --key-file "$base/munge/key/munge.key" --socket "$base/munge/run/munge.socket" \
  --pid-file "$base/run/munged.pid" --log-file "$base/munge/log/munged.log" \
  --seed-file "$base/munge/lib/munged.seed" </dev/null >"$base/log/munged.out" 2>&1 &
for _ in $(seq 50); do [ -S "$base/munge/run/munge.socket" ] && break; sleep 0.1; done
[ -S "$base/munge/run/munge.socket" ] ||
  { echo "local-cluster.sh: munged did not start:" >&2; tail -n 3 "$base/log/munged.out" >&2; stop; exit 1; }
setsid slurmctld -D -f "$conf" </dev/null >"$base/log/slurmctld.out" 2>&1 &
setsid slurmd -D -f "$conf" -N localhost </dev/null >"$base/log/slurmd.out" 2>&1 &
export SLURM_CONF=$conf
for _ in $(seq 100); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && { echo "SLURM_CONF=$conf"; exit 0; }
  sleep 0.2
done
echo "local-cluster.sh: the node did not become idle; logs in $base/log" >&2
stop
exit 1
