#!/usr/bin/env bash
# A single-node Slurm cluster in a temporary directory, for the tests and the
# bench: munged, slurmctld and slurmd as plain processes (no systemd), no
# accounting storage, fast scheduling. Needs root (slurmd starts jobs as the
# submitting user).
#
#   source tests/slurm/cluster.sh; cluster_start DIR   # exports SLURM_CONF
#   cluster_stop DIR
cluster_free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

cluster_start() {
  local d=$1
  mkdir -p "$d"/state "$d"/slurmd "$d"/munge
  chmod 700 "$d"/munge
  dd if=/dev/urandom of="$d"/munge/munge.key bs=1024 count=1 status=none
  chmod 400 "$d"/munge/munge.key
  munged --force --key-file="$d"/munge/munge.key --socket="$d"/munge/munge.socket \
    --pid-file="$d"/munge/munged.pid --log-file="$d"/munge/munged.log \
    --seed-file="$d"/munge/munged.seed || return 1
  local cpus ctld_port slurmd_port mem
  cpus=$(nproc)
  ctld_port=$(cluster_free_port)
  slurmd_port=$(cluster_free_port)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
  cat > "$d"/slurm.conf <<CONF
ClusterName=platoonlab-test
SlurmctldHost=localhost
SlurmUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$d/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/slurmd
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ReturnToService=2
MinJobAge=2
KillWait=1
InactiveLimit=0
MessageTimeout=10
NodeName=localhost NodeHostname=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$d/slurm.conf
  slurmctld -c -f "$d"/slurm.conf || return 1
  slurmd -N localhost -f "$d"/slurm.conf || return 1
  local i
  for i in $(seq 1 100); do
    if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      return 0
    fi
    sleep 0.2
  done
  echo "slurm did not come up; see $d/slurmctld.log, $d/slurmd.log" >&2
  return 1
}

cluster_stop() {
  local d=$1 f
  scancel --user="$(id -un)" 2>/dev/null || true
  for f in slurmd.pid slurmctld.pid munge/munged.pid; do
    if [[ -s $d/$f ]]; then
      kill "$(cat "$d/$f")" 2>/dev/null || true
    fi
  done
  for f in slurmd.pid slurmctld.pid munge/munged.pid; do
    for _ in $(seq 1 50); do
      [[ -s $d/$f ]] && kill -0 "$(cat "$d/$f")" 2>/dev/null || break
      sleep 0.1
    done
  done
}
