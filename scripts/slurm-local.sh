#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, to try scripts/slurm-sweep.sh
# (and to test it: scripts/test-slurm.sh) without a cluster. Needs root and
# Debian's slurmctld, slurmd, slurm-client and munge (scripts/install-deps.sh
# installs them).
#
#   bash scripts/slurm-local.sh start DIR   # then: export SLURM_CONF=DIR/slurm.conf
#   bash scripts/slurm-local.sh stop DIR
#
# DIR holds the configuration, the controller's state, the node's spool and
# both daemons' logs; one partition `mobman` with this machine's cores. The
# daemons listen on ports 16817 and 16818 (not Slurm's defaults, so that a
# real installation on the machine is left alone). munged is started if it
# is not running, and then stopped with the daemons; a munged that was
# already running is left alone.
set -euo pipefail
usage() {
  echo "usage: bash scripts/slurm-local.sh start|stop DIR" >&2
  exit 2
}
[ $# -eq 2 ] || usage
action="$1"
dir="$(realpath -m "$2")"
conf="$dir/slurm.conf"

# Stops the daemons and waits until they are gone (a controller saves its
# state first: about a second; after 10 s it is killed).
stop() {
  local f pid
  for f in slurmd slurmctld munged; do
    [ -f "$dir/$f.pid" ] || continue
    pid="$(cat "$dir/$f.pid")"
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$dir/$f.pid"
  done
}

# The last lines of a daemon's log, for a message that says why.
log_tail() {
  [ -f "$dir/$1.log" ] && tail -n 5 "$dir/$1.log" | sed 's/^/  /' >&2 || true
}

case "$action" in
  stop)
    stop
    exit 0
    ;;
  start) ;;
  *) usage ;;
esac

if [ "$(id -u)" -ne 0 ]; then
  echo "slurm-local: the daemons run as root here; run this as root" >&2
  exit 2
fi
for tool in slurmctld slurmd munged sbatch sinfo; do
  if ! command -v "$tool" >/dev/null && [ ! -x "/usr/sbin/$tool" ]; then
    echo "slurm-local: '$tool' is not installed (bash scripts/install-deps.sh installs it)" >&2
    exit 2
  fi
done
if [ -e "$dir" ] && [ -n "$(ls -A "$dir" 2>/dev/null)" ]; then
  echo "slurm-local: '$dir' exists and is not empty; choose another DIR" >&2
  exit 2
fi
mkdir -p "$dir/state" "$dir/spool"
host="$(hostname -s)"
cat >"$conf" <<EOF
# A one-node cluster written by scripts/slurm-local.sh.
ClusterName=mobman-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=mobman Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

# munge authenticates the daemons and the clients to each other.
if ! munge -n >/dev/null 2>&1; then
  if [ ! -f /etc/munge/munge.key ]; then
    echo "slurm-local: /etc/munge/munge.key is missing (reinstall munge: it makes the key)" >&2
    exit 1
  fi
  mkdir -p /run/munge
  chown munge:munge /run/munge
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 1 50); do munge -n >/dev/null 2>&1 && break; sleep 0.1; done
  if ! munge -n >/dev/null 2>&1; then
    echo "slurm-local: munged did not start (see /var/log/munge/munged.log)" >&2
    exit 1
  fi
  mkdir -p "$dir"
  cp /run/munge/munged.pid "$dir/munged.pid"  # ours: stopped with the cluster
fi

export SLURM_CONF="$conf"
if ! /usr/sbin/slurmctld -f "$conf"; then
  echo "slurm-local: slurmctld did not start; its log:" >&2
  log_tail slurmctld
  exit 1
fi
if ! /usr/sbin/slurmd -f "$conf"; then
  echo "slurm-local: slurmd did not start; its log:" >&2
  log_tail slurmd
  stop
  exit 1
fi
# The node registers within a few seconds; 30 s is a daemon that is stuck.
for _ in $(seq 1 60); do
  state="$(sinfo --noheader --format=%T 2>/dev/null || true)"
  [ "$state" = "idle" ] && break
  sleep 0.5
done
if [ "$state" != "idle" ]; then
  echo "slurm-local: the node is '${state:-not known}' after 30 s, not idle; the logs:" >&2
  log_tail slurmctld
  log_tail slurmd
  stop
  exit 1
fi
echo "slurm-local: one node ($host, $(nproc) CPUs) up; export SLURM_CONF=$conf"
