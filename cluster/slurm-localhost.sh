#!/bin/bash
# A single-node SLURM on this machine (Debian's slurm-wlm and munge), for the cluster test:
#   cluster/slurm-localhost.sh start DIR   -> daemons up, prints "export SLURM_CONF=DIR/slurm.conf"
#   cluster/slurm-localhost.sh stop DIR    -> daemons down
# Needs root (it starts munged and the SLURM daemons); installs nothing (make setup does).
set -euo pipefail
cmd=${1:?usage: $0 start|stop DIR}
D=$(realpath -m "${2:?usage: $0 start|stop DIR}")
case "$cmd" in
start)
  for exe in munged slurmctld slurmd srun sinfo; do
    command -v "$exe" >/dev/null || { echo "error: $exe not found: run make setup (apt-get install -y slurm-wlm munge)" >&2; exit 2; }
  done
  mkdir -p "$D/state" "$D/spool"
  # munge runs as its own user: its folder must be reachable by it (a test's tmp dir is root-only)
  M=$(mktemp -d /tmp/slurm-localhost-munge.XXXXXX)
  chmod 755 "$M"
  echo "$M" > "$D/munge_dir"
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
  cat > "$D/slurm.conf" <<CONF
ClusterName=localhost
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmdSpoolDir=$D/spool
StateSaveLocation=$D/state
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  # munge: its own socket and pid in DIR, the key Debian's package made
  [ -s /etc/munge/munge.key ] || { echo "error: /etc/munge/munge.key missing (reinstall munge)" >&2; exit 2; }
  chown munge:munge "$M"
  runuser -u munge -- munged --socket="$M/munge.socket" --pid-file="$M/munged.pid" \
      --log-file="$M/munged.log" --seed-file="$M/munged.seed"
  # SLURM's clients and daemons find munge's socket through the plugin's default unless told:
  # AuthInfo names it
  sed -i "s|^AuthType=auth/munge|AuthType=auth/munge\nAuthInfo=socket=$M/munge.socket|" "$D/slurm.conf"
  export SLURM_CONF="$D/slurm.conf"
  slurmctld
  slurmd
  for i in $(seq 1 60); do
    state=$(sinfo -h -N -o %t 2>/dev/null | head -1 || true)
    [ "$state" = idle ] && break
    sleep 1
  done
  if [ "$state" != idle ]; then
    echo "error: the node did not come up (state '${state:-none}'); logs in $D" >&2
    tail -5 "$D/slurmctld.log" "$D/slurmd.log" >&2 || true
    exit 1
  fi
  echo "export SLURM_CONF=$D/slurm.conf"
  ;;
stop)
  M=$(cat "$D/munge_dir" 2>/dev/null || true)
  for pidf in "$D/slurmd.pid" "$D/slurmctld.pid" ${M:+"$M/munged.pid"}; do
    [ -f "$pidf" ] && kill "$(cat "$pidf")" 2>/dev/null || true
  done
  sleep 1
  [ -n "$M" ] && rm -rf "$M"
  ;;
*)
  echo "usage: $0 start|stop DIR" >&2; exit 2 ;;
esac
