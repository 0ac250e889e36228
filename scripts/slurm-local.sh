#!/usr/bin/env bash
# A single-node Slurm on localhost for tests: munged, slurmctld and slurmd from Debian's
# packages (munge, slurm-wlm), with their own ports, key, spool, state and logs under STATE_DIR.
# Nothing outside STATE_DIR is touched (no /etc/slurm, no /etc/munge, no system services).
#
#   eval "$(scripts/slurm-local.sh start STATE_DIR)"   # prints: export SLURM_CONF=...
#   sbatch --wrap hostname ...
#   scripts/slurm-local.sh stop STATE_DIR               # kills the daemons, keeps the logs
#
# start waits until the node is idle (30 s at most) and otherwise says why and exits 1, after
# stopping what it started. slurmd launches jobs as their users, so it has to run as root.
set -euo pipefail

usage() { echo "usage: scripts/slurm-local.sh start|stop STATE_DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
action=$1
state=$2
log() { echo "slurm-local: $*" >&2; }

stop() {
  local s=$1
  for name in slurmd slurmctld munged; do
    local pid_file="$s/run/$name.pid"
    [ -f "$pid_file" ] || continue
    local pid
    pid=$(cat "$pid_file")
    if kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pid_file"
  done
}

# The last lines of a daemon's log, for a failure message.
tail_of() { [ -f "$1" ] && tail -n 5 "$1" | sed 's/^/    /' >&2 || true; }

fail() {
  log "$1"
  for f in "$state"/log/*.log; do [ -f "$f" ] && { echo "  $f:" >&2; tail_of "$f"; }; done
  stop "$state"
  exit 1
}

# A TCP port nobody listens on (the kernel picks it; a race with another process is possible
# but the daemons then fail to bind and say so).
free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

case "$action" in
  stop)
    stop "$state"
    exit 0
    ;;
  start) ;;
  *) usage ;;
esac

for cmd in munged slurmctld slurmd sbatch sinfo scontrol; do
  command -v "$cmd" >/dev/null ||
    { log "$cmd not found (scripts/install-deps.sh installs munge and slurm-wlm)"; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { log "must run as root: slurmd launches jobs as their users"; exit 1; }

mkdir -p "$state"
state=$(cd "$state" && pwd)
mkdir -p "$state"/{munge,run,spool,statesave,log}
chmod 700 "$state/munge"
# A key of this cluster's own (munged refuses a key others can read).
head -c 1024 /dev/urandom > "$state/munge/munge.key"
chmod 400 "$state/munge/munge.key"
socket="$state/munge/munge.socket"
# --force: the state folder sits under /tmp, whose sticky world-writable bit munged distrusts.
munged --force --key-file="$state/munge/munge.key" --socket="$socket" \
  --pid-file="$state/run/munged.pid" --log-file="$state/log/munged.log" \
  --seed-file="$state/munge/munged.seed" ||
  fail "munged did not start"

host=$(hostname -s)
# The node as slurmd sees it (CPUs, sockets, cores, memory), so the controller never drains it
# for promising more than the machine has.
node=$(slurmd -C | head -n 1 | sed -e "s/^NodeName=[^ ]*//")
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
cat > "$state/slurm.conf" <<CONF
# Written by scripts/slurm-local.sh: a one-node cluster for tests.
ClusterName=pipescan-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$state/statesave
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/run/slurmctld.pid
SlurmdPidFile=$state/run/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
# Finished jobs stay known to scontrol for 10 minutes: without accounting, that is where
# Snakemake's Slurm executor reads their state.
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1$node State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$state/slurm.conf"
slurmctld -c -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 60); do
  if [ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = "idle" ]; then
    echo "export SLURM_CONF=$(printf %q "$SLURM_CONF")"
    log "up: node $host, controller on 127.0.0.1:$ctld_port, state in $state"
    exit 0
  fi
  sleep 0.5
done
fail "the node did not become idle within 30 s (sinfo says: $(sinfo -h -o '%T %E' 2>&1 | head -n 1))"
