#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for tests (docs/scale_out.md, "The
# one-node test cluster"):
#
#   tests/slurm/one_node_slurm.sh start DIR   munged, slurmctld and slurmd; prints SLURM_CONF=DIR/slurm.conf
#   tests/slurm/one_node_slurm.sh stop DIR    stops the three by their pid files
#
# Point SLURM_CONF at DIR/slurm.conf to use it (sbatch, squeue, scontrol, sinfo).
# Needs root and Debian's slurm-wlm and munge (scripts/setup.sh); no systemd, no
# cgroups, no accounting (follow jobs with squeue or scontrol show job).
#
# Everything lives under DIR except munged's socket, pid, seed and log: munged
# runs as the munge user and refuses a socket folder that not every user can
# reach, which DIR need not be, so they go to /run/munge/ictinus-<hash of DIR>/.
# This munged is our own (own socket, AuthInfo=socket=...), and the ports are
# picked free from 6900 up, so a system Slurm or munged is never touched. A start
# over a previous run's DIR stops its daemons first and starts from clean state.
#
# Fails with one line on stderr saying why (a missing package, munge not
# working, the node not idle in time, with the log's tail); it never skips.
set -euo pipefail

me="one_node_slurm.sh"
die() {
  echo "$me: $*" >&2
  exit 1
}

[[ $# -eq 2 && ($1 == start || $1 == stop) ]] || die "usage: $me start|stop DIR"
action=$1
mkdir -p "$2"
dir="$(cd "$2" && pwd)"
conf="$dir/slurm.conf"
munge_dir="/run/munge/ictinus-$(printf '%s' "$dir" | cksum | cut -d' ' -f1)"
socket="$munge_dir/munge.socket"
idle_timeout_s=30

# alive PID: PID runs (a zombie does not: where PID 1 reaps late, killed daemons
# linger as zombies).
alive() {
  local stat
  stat="$(cat "/proc/$1/stat" 2>/dev/null)" || return 1
  stat=${stat##*) }
  [[ ${stat%% *} != Z ]]
}

# stop FILE:NAME...: ends the processes whose pids the FILEs hold (TERM, then
# KILL after 10 s), all at once, and removes the FILEs. A pid that is gone, or
# is no longer NAME, is left alone.
stop() {
  local pids=() entry file pid
  for entry in "$@"; do
    file=${entry%:*}
    [[ -f $file ]] || continue
    pid="$(cat "$file" 2>/dev/null || true)"
    if [[ $pid =~ ^[0-9]+$ ]] && alive "$pid" && [[ "$(cat "/proc/$pid/comm" 2>/dev/null)" == "${entry##*:}" ]]; then
      kill "$pid" 2>/dev/null || true
      pids+=("$pid")
    fi
    rm -f "$file"
  done
  for _ in $(seq 100); do
    local running=0
    for pid in "${pids[@]}"; do alive "$pid" && running=1; done
    ((running)) || return 0
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -9 "$pid" 2>/dev/null || true; done
}

stop_all() {
  stop "$dir/run/slurmd.pid:slurmd" "$dir/run/slurmctld.pid:slurmctld"
  stop "$munge_dir/munged.pid:munged"
  rm -rf "$munge_dir"
}

if [[ $action == stop ]]; then
  stop_all
  exit 0
fi

# --- start -------------------------------------------------------------------
[[ $(id -u) -eq 0 ]] || die "must run as root (slurmd and SlurmUser=root)"
export PATH="$PATH:/usr/sbin" # munged, slurmctld and slurmd live there
for tool in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol runuser; do
  command -v "$tool" >/dev/null || die "$tool not found: install slurm-wlm and munge (scripts/setup.sh)"
done
[[ -r /etc/munge/munge.key ]] || die "/etc/munge/munge.key missing: reinstall munge (apt-get install --reinstall munge)"
id munge >/dev/null 2>&1 || die "no munge user: reinstall munge"

stop_all # a previous run's daemons, if any
rm -rf "$dir/state" "$dir/spool" "$dir/run" "$dir/log"
mkdir -p "$dir/state" "$dir/spool" "$dir/run" "$dir/log"

# munged, as the munge user, on its own socket.
mkdir -p /run/munge "$munge_dir"
chown munge:munge /run/munge "$munge_dir"
chmod 755 /run/munge "$munge_dir"
rm -f "$munge_dir"/munge.socket* "$munge_dir/munged.log"
runuser -u munge -- munged --socket="$socket" --pid-file="$munge_dir/munged.pid" \
  --log-file="$munge_dir/munged.log" --seed-file="$munge_dir/munged.seed" ||
  die "munged did not start: $(tail -n 1 "$munge_dir/munged.log" 2>/dev/null)"
munge -n --socket="$socket" | unmunge --socket="$socket" >/dev/null 2>&1 ||
  die "munge is not working (munge -n | unmunge --socket=$socket failed): $(tail -n 1 "$munge_dir/munged.log" 2>/dev/null)"

# port_free PORT: nothing listens on PORT here (bash's /dev/tcp; no ss on a bare image).
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
ctld_port=""
for port in $(seq 6900 2 6998); do
  if port_free "$port" && port_free $((port + 1)); then
    ctld_port=$port
    break
  fi
done
[[ -n $ctld_port ]] || die "no two free TCP ports in 6900-6999 for slurmctld and slurmd"

node="$(hostname -s)"
cpus="$(nproc)"
# A little under the machine's memory, so that jobs may ask for --mem (slurmd drains
# a node whose configured RealMemory exceeds what it finds).
memory_mb=$(($(awk '/^MemTotal:/ { print $2 }' /proc/meminfo) / 1024 * 9 / 10))
cat >"$conf" <<EOF
# Written by tests/slurm/one_node_slurm.sh: a one-node test cluster.
ClusterName=ictinus-test
SlurmctldHost=$node
SlurmctldPort=$ctld_port
SlurmdPort=$((ctld_port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
# cgroup plugins do not work without systemd / a cgroup mount.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
# Schedule at once on submit and on job end (the default waits up to 3 s each time).
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
MailProg=/bin/true
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
NodeName=$node CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"

log_tail() { tail -n 3 "$1" 2>/dev/null | tr '\n' ' '; }
slurmctld -f "$conf" || die "slurmctld did not start: $(log_tail "$dir/log/slurmctld.log")"
slurmd -f "$conf" || die "slurmd did not start: $(log_tail "$dir/log/slurmd.log")"

state=""
for _ in $(seq $((idle_timeout_s * 5))); do
  state="$(sinfo --noheader --nodes="$node" --format=%T 2>/dev/null || true)"
  [[ $state == idle ]] && break
  sleep 0.2
done
if [[ $state != idle ]]; then
  why="node $node is '${state:-unknown}', not idle, after $idle_timeout_s s; slurmctld.log: $(log_tail "$dir/log/slurmctld.log")"
  why+=" slurmd.log: $(log_tail "$dir/log/slurmd.log")"
  stop_all
  die "$why"
fi
echo "SLURM_CONF=$conf"
