#!/usr/bin/env bash
# A one-node Slurm cluster in a folder, for trying the batch scripts and for the Slurm tests:
# Debian's munged, slurmctld and slurmd, configured and run as root with every file (key,
# sockets, state, logs) under DIR, on loopback ports, without systemd or cgroups.
#
#   tools/slurm/local_cluster.sh start DIR [PORT]   prints `export SLURM_CONF=DIR/slurm.conf`
#   tools/slurm/local_cluster.sh stop DIR
#
# Exit code 77 from start: Slurm cannot run here (not root, or a daemon missing), said on stderr.
set -euo pipefail

cmd=${1:-}
dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop DIR [PORT]" >&2; exit 2; }

stop() {
  if [ -f "$dir/slurm.conf" ]; then
    SLURM_CONF="$dir/slurm.conf" scontrol shutdown >/dev/null 2>&1 || true
  fi
  for pid in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
    [ -f "$pid" ] || continue
    p=$(cat "$pid")
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; kill "$p" 2>/dev/null || true; sleep 0.2; done
    kill -9 "$p" 2>/dev/null || true
  done
}

if [ "$cmd" = stop ]; then
  stop
  exit 0
fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop DIR [PORT]" >&2; exit 2; }

unavailable() { echo "local_cluster.sh: Slurm cannot start here: $*" >&2; exit 77; }
[ "$(id -u)" -eq 0 ] || unavailable "slurmd must run as root to start jobs as their user"
for tool in munged slurmctld slurmd sbatch scontrol squeue; do
  command -v "$tool" >/dev/null || unavailable "$tool is not installed (tools/setup.sh installs slurmctld, slurmd, slurm-client and munge)"
done

port=${3:-16817}
host=$(hostname -s)
mkdir -p "$dir"/{munge,state,spool,log}
chmod 700 "$dir/munge"
head -c 1024 /dev/urandom >"$dir/munge/munge.key"
chmod 600 "$dir/munge/munge.key"
# The socket path must stay under the 108 bytes of a Unix socket name.
munged --force --socket="$dir/munge/socket" --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" ||
  unavailable "munged did not start ($(tail -n 3 "$dir/log/munged.log" 2>/dev/null))"

cat >"$dir/slurm.conf" <<CONF
ClusterName=focustune-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
KillWait=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2)) State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -i || { stop; unavailable "slurmctld did not start: $(tail -n 3 "$dir/log/slurmctld.log")"; }
slurmd || { stop; unavailable "slurmd did not start: $(tail -n 3 "$dir/log/slurmd.log")"; }
for _ in $(seq 100); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && { echo "export SLURM_CONF=$dir/slurm.conf"; exit 0; }
  sleep 0.2
done
stop
unavailable "the node did not come up (sinfo: ${state:-nothing}); see $dir/log"
