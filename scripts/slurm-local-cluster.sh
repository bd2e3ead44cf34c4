#!/usr/bin/env bash
# slurm-local-cluster.sh: a real single-node Slurm cluster on loopback, without systemd.
#
#   slurm-local-cluster.sh [--install] start  DIR   start munged, slurmctld, slurmd (idempotent)
#   slurm-local-cluster.sh             stop   DIR   stop exactly the daemons started from DIR
#   slurm-local-cluster.sh             status DIR   show each daemon and the node state; rc 0 = all up
#   slurm-local-cluster.sh             env    DIR   print the environment for client commands
#
# Everything (munge key and socket, slurm.conf, cgroup.conf, pid files, logs, spool, state) lives in DIR;
# nothing is written to /etc and the system munge key/socket are never used. Client commands find the
# cluster through `export SLURM_CONF=DIR/slurm.conf` (printed by `start` and `env`).
#
# Cluster: munged + slurmctld (SlurmctldHost=<hostname -s>(127.0.0.1)) + slurmd for one node named
# `localhost` (NodeAddr=127.0.0.1), partition `debug`. No slurmdbd: AccountingStorageType=none and
# JobCompType=jobcomp/filetxt writing DIR/log/jobcomp.log, one line per finished job with JobState,
# ExitCode, ArrayJobId and ArrayTaskId (parsed by jobs/execution/slurm/jobcomp_parse.h; `sacct -c` reads it too).
# Finished jobs also stay in `scontrol show job` for MinJobAge=600 s. Why not slurmdbd: it needs
# MariaDB (24 more packages, ~10 s more start-up) and the jobcomp log already carries the final state
# and exit code of every array task.
# No cgroups: proctrack/linuxproc + task/none (so OUT_OF_MEMORY is never produced here).
# Test-friendly settings: batch_sched_delay=0 (no 3 s gap between batch job starts), KillWait=5,
# OverTimeLimit=0, partition OverSubscribe=YES:4 (jobs that pass --oversubscribe may share cores;
# others get exclusive cores as usual).
#
# Requirements: root, Debian 12 packages slurm-wlm and munge (`--install` apt-gets them), a
# non-loopback IPv4 address somewhere (glibc's AI_ADDRCONFIG, else slurmctld cannot bind: see
# queue-and-slurm notes pitfall 15). Ports: SLURM_LOCAL_CTLD_PORT (default 6817) and
# SLURM_LOCAL_D_PORT (default 6818) on 127.0.0.1; they must be free.
# Other knobs: SLURM_LOCAL_MAX_ARRAY_SIZE (default 1001, Slurm's default), SLURM_LOCAL_STOP_TIMEOUT_S
# (default 30: TERM, then KILL).
#
# stop: cancels the jobs of this cluster, then stops slurmd, slurmctld and munged, each by the pid in
# its own pid file and only if /proc/PID/comm names that daemon; leftover slurmstepd processes are
# signalled only if their environment carries this cluster's SLURM_CONF. Logs and state stay in DIR.
set -euo pipefail

die() { echo "slurm-local-cluster: error: $*" >&2; exit 1; }
note() { echo "slurm-local-cluster: $*" >&2; }

install=0
if [[ "${1:-}" == "--install" ]]; then install=1; shift; fi
cmd="${1:-}"
dir_arg="${2:-}"
[[ -n "$cmd" && -n "$dir_arg" && $# -eq 2 ]] || {
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
case "$cmd" in start|stop|status|env) ;; *) die "unknown command '$cmd' (start|stop|status|env)";; esac

ctld_port="${SLURM_LOCAL_CTLD_PORT:-6817}"
d_port="${SLURM_LOCAL_D_PORT:-6818}"
max_array_size="${SLURM_LOCAL_MAX_ARRAY_SIZE:-1001}"
stop_timeout_s="${SLURM_LOCAL_STOP_TIMEOUT_S:-30}"

need_bins=(munged mungekey munge unmunge slurmctld slurmd scontrol sinfo squeue scancel sbatch)
missing_bins() {
  local b out=()
  for b in "${need_bins[@]}"; do
    command -v "$b" >/dev/null 2>&1 || [[ -x "/usr/sbin/$b" ]] || out+=("$b")
  done
  echo "${out[*]:-}"
}
export PATH="$PATH:/usr/sbin:/sbin"

if [[ "$cmd" == "start" ]]; then
  [[ "$(id -u)" == 0 ]] || die "must run as root (SlurmUser=root; slurmd must start jobs as their user)"
  miss="$(missing_bins)"
  if [[ -n "$miss" && $install == 1 ]]; then
    note "installing slurm-wlm munge"
    apt-get -o DPkg::Lock::Timeout=600 install -y --no-install-recommends slurm-wlm munge >&2 \
      || die "apt-get install failed (try 'apt-get update' first)"
    miss="$(missing_bins)"
  fi
  [[ -z "$miss" ]] || die "missing: $miss. Install with:
  apt-get install -y --no-install-recommends slurm-wlm munge
(or rerun with --install)"
fi

mkdir -p "$dir_arg" 2>/dev/null || true
[[ -d "$dir_arg" ]] || die "state directory '$dir_arg' does not exist and cannot be created"
DIR="$(cd "$dir_arg" && pwd -P)"
[[ "$DIR" != *[[:space:]]* ]] || die "state directory '$DIR' contains whitespace (slurm.conf cannot quote it)"
CONF="$DIR/slurm.conf"

pid_file() {
  case "$1" in
    munged) echo "$DIR/munge/munged.pid" ;;
    slurmctld) echo "$DIR/run/slurmctld.pid" ;;
    slurmd) echo "$DIR/run/slurmd.pid" ;;
  esac
}

# True if process $1 is named $2 (/proc/PID/comm). Builtins only: forks are slow in sandboxes.
has_comm() {
  local c=""
  { read -r c <"/proc/$1/comm"; } 2>/dev/null || return 1
  [[ "$c" == "$2" ]]
}

# Prints the pid of daemon $1 if its pid file names a live process whose comm is the daemon's name.
live_pid() {
  local f pid=""
  f="$(pid_file "$1")"
  [[ -r "$f" ]] || return 1
  read -r pid <"$f" || [[ -n "$pid" ]] || return 1
  pid="${pid//[^0-9]/}"
  [[ -n "$pid" ]] && has_comm "$pid" "$1" || return 1
  echo "$pid"
}

print_env() {
  echo "export SLURM_CONF=$CONF"
}

slurm_env() { env SLURM_CONF="$CONF" "$@"; }

node_state() { slurm_env sinfo -h -N -n localhost -o %T 2>/dev/null | head -n1; }

port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

# --- stop ---------------------------------------------------------------------------------------
stop_pid() {
  local name="$1" pid="$2" i
  kill -TERM "$pid" 2>/dev/null || return 0
  for ((i = 0; i < stop_timeout_s * 10; i++)); do
    has_comm "$pid" "$name" || return 0
    sleep 0.1
  done
  note "$name (pid $pid) ignored SIGTERM for ${stop_timeout_s} s: SIGKILL"
  kill -KILL "$pid" 2>/dev/null || true
}

# slurmstepd processes of this cluster: their environment carries SLURM_CONF=$CONF (set when slurmd
# was started by this script), which tells them apart from any other cluster's steps.
our_stepds() {
  local p entry
  for p in /proc/[0-9]*; do
    has_comm "${p#/proc/}" slurmstepd || continue
    while IFS= read -r -d '' entry; do
      if [[ "$entry" == "SLURM_CONF=$CONF" ]]; then echo "${p#/proc/}"; break; fi
    done 2>/dev/null <"$p/environ"
  done
}

do_stop() {
  local pid any=0 jobs i
  if pid="$(live_pid slurmctld)"; then
    jobs="$(slurm_env squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ' || true)"
    if [[ -n "${jobs// /}" ]]; then
      note "cancelling jobs: $jobs"
      # shellcheck disable=SC2086
      slurm_env scancel $jobs 2>/dev/null || true
      for ((i = 0; i < 100; i++)); do
        [[ -z "$(slurm_env squeue -h -o %A 2>/dev/null || true)" ]] && break
        sleep 0.1
      done
    fi
  fi
  # slurmd and slurmctld shut down independently (each takes 1-2 s): signal both, then wait.
  local names=() pids=() k
  for name in slurmd slurmctld; do
    if pid="$(live_pid "$name")"; then
      kill -TERM "$pid" 2>/dev/null || true
      names+=("$name"); pids+=("$pid"); any=1
    fi
  done
  for k in "${!pids[@]}"; do
    stop_pid "${names[$k]}" "${pids[$k]}"; note "stopped ${names[$k]} (pid ${pids[$k]})"
  done
  for pid in $(our_stepds); do
    stop_pid slurmstepd "$pid"; note "stopped leftover slurmstepd (pid $pid)"
  done
  if pid="$(live_pid munged)"; then
    stop_pid munged "$pid"; any=1; note "stopped munged (pid $pid)"
  fi
  rm -f "$DIR/munge/munge.socket.2" "$DIR/munge/munge.socket.2.lock"
  [[ $any == 1 ]] || note "nothing was running from $DIR"
}

# --- status -------------------------------------------------------------------------------------
do_status() {
  local rc=0 name pid
  for name in munged slurmctld slurmd; do
    if pid="$(live_pid "$name")"; then echo "$name: running (pid $pid)"; else echo "$name: stopped"; rc=1; fi
  done
  if live_pid slurmctld >/dev/null; then
    echo "node localhost: $(node_state || echo unknown)"
  fi
  return $rc
}

# --- start --------------------------------------------------------------------------------------
write_configs() {
  local host topo cpus boards sockets cores threads mem real_mem tmp
  host="$(hostname -s)"
  [[ -n "$host" ]] || die "hostname -s is empty"
  topo="$(slurmd -C 2>/dev/null | head -n1)" || die "'slurmd -C' failed"
  get() { sed -n "s/.*\b$1=\([0-9]*\).*/\1/p" <<<"$topo"; }
  cpus="$(get CPUs)"; boards="$(get Boards)"; sockets="$(get SocketsPerBoard)"
  cores="$(get CoresPerSocket)"; threads="$(get ThreadsPerCore)"; mem="$(get RealMemory)"
  [[ -n "$cpus" && -n "$sockets" && -n "$cores" && -n "$threads" && -n "$mem" ]] \
    || die "cannot read the node topology from 'slurmd -C': $topo"
  # Advertising more memory than slurmd detects DRAINs the node: 90 %.
  real_mem=$((mem * 9 / 10))
  tmp="$CONF.new"
  cat >"$tmp" <<EOF
# Generated by scripts/slurm-local-cluster.sh; regenerated at every start.
ClusterName=local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket.2
StateSaveLocation=$DIR/ctld
SlurmdSpoolDir=$DIR/d
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=100000
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.log
MinJobAge=600
KillWait=5
OverTimeLimit=0
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
MaxJobCount=100000
MaxArraySize=$max_array_size
MailProg=/bin/true
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus Boards=${boards:-1} SocketsPerBoard=$sockets CoresPerSocket=$cores ThreadsPerCore=$threads RealMemory=$real_mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE OverSubscribe=YES:4 State=UP
EOF
  # Read only if a cgroup plugin is configured; kept so switching to proctrack/cgroup is one line.
  cat >"$DIR/cgroup.conf" <<EOF
CgroupPlugin=autodetect
IgnoreSystemd=yes
ConstrainCores=no
ConstrainRAMSpace=no
EOF
  if [[ -f "$CONF" ]] && cmp -s "$tmp" "$CONF"; then
    rm -f "$tmp"; return 1
  fi
  mv -f "$tmp" "$CONF"
  return 0
}

show_logs() {
  local f
  for f in "$DIR/log/munged.log" "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" "$DIR"/log/*.stderr; do
    [[ -s "$f" ]] || continue
    echo "----- tail $f" >&2
    tail -n 15 "$f" >&2
  done
}

start_fail() { note "$*"; show_logs; die "start failed; state and logs are in $DIR (run 'stop $DIR' to clean up)"; }

start_munged() {
  local i
  if live_pid munged >/dev/null; then return 0; fi
  mkdir -p "$DIR/munge"
  chmod 0755 "$DIR/munge"
  if [[ ! -s "$DIR/munge/munge.key" ]]; then
    mungekey --create --keyfile="$DIR/munge/munge.key" >/dev/null 2>&1 \
      || dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
  fi
  chmod 0400 "$DIR/munge/munge.key"
  rm -f "$DIR/munge/munge.socket.2" "$DIR/munge/munge.socket.2.lock"
  munged --key-file="$DIR/munge/munge.key" --socket="$DIR/munge/munge.socket.2" \
    --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/log/munged.log" \
    --seed-file="$DIR/munge/munged.seed" </dev/null >"$DIR/log/munged.stderr" 2>&1 \
    || start_fail "munged did not start"
  for ((i = 0; i < 50; i++)); do
    if munge -n -S "$DIR/munge/munge.socket.2" 2>/dev/null | unmunge -S "$DIR/munge/munge.socket.2" >/dev/null 2>&1; then
      return 0
    fi
    sleep 0.1
  done
  start_fail "munged does not answer on $DIR/munge/munge.socket.2"
}

start_slurmctld() {
  local i
  if live_pid slurmctld >/dev/null; then return 0; fi
  port_in_use "$ctld_port" && start_fail "port $ctld_port (slurmctld) is in use; set SLURM_LOCAL_CTLD_PORT"
  SLURM_CONF="$CONF" slurmctld -f "$CONF" -i </dev/null >"$DIR/log/slurmctld.stderr" 2>&1 \
    || start_fail "slurmctld did not start"
  for ((i = 0; i < 300; i++)); do
    if slurm_env scontrol ping 2>/dev/null | grep -q 'is UP'; then return 0; fi
    live_pid slurmctld >/dev/null || { [[ $i -lt 20 ]] || start_fail "slurmctld exited"; }
    sleep 0.1
  done
  start_fail "slurmctld not UP after 30 s"
}

start_slurmd() {
  local i st
  if ! live_pid slurmd >/dev/null; then
    port_in_use "$d_port" && start_fail "port $d_port (slurmd) is in use; set SLURM_LOCAL_D_PORT"
    SLURM_CONF="$CONF" slurmd -f "$CONF" -N localhost </dev/null >"$DIR/log/slurmd.stderr" 2>&1 \
      || start_fail "slurmd did not start"
  fi
  for ((i = 0; i < 300; i++)); do
    st="$(node_state || true)"
    case "$st" in
      idle*|mixed*|allocated*|completing*) return 0 ;;
      drain*|down*) slurm_env scontrol update nodename=localhost state=resume >/dev/null 2>&1 || true ;;
    esac
    sleep 0.1
  done
  start_fail "node localhost not ready after 30 s (state '${st:-?}')"
}

do_start() {
  local changed=0
  if ! ip -4 -o addr show 2>/dev/null | grep -v ' lo ' | grep -q inet; then
    note "warning: no non-loopback IPv4 address; slurmctld may fail to bind (add one, e.g. 'ip addr add 10.254.0.1/32 dev lo')"
  fi
  mkdir -p "$DIR/run" "$DIR/log" "$DIR/ctld" "$DIR/d" "$DIR/munge"
  # munged refuses a socket path others cannot traverse.
  chmod 0755 "$DIR" "$DIR/munge" "$DIR/log"
  if ! live_pid slurmctld >/dev/null && port_in_use "$ctld_port"; then
    die "port $ctld_port (slurmctld) is in use by another process; set SLURM_LOCAL_CTLD_PORT"
  fi
  if ! live_pid slurmd >/dev/null && port_in_use "$d_port"; then
    die "port $d_port (slurmd) is in use by another process; set SLURM_LOCAL_D_PORT"
  fi
  if write_configs; then changed=1; fi
  start_munged
  if [[ $changed == 1 ]]; then
    local name pid
    for name in slurmd slurmctld; do
      if pid="$(live_pid "$name")"; then
        note "configuration changed: restarting $name"; stop_pid "$name" "$pid"
      fi
    done
  fi
  start_slurmctld
  start_slurmd
  note "cluster up in $DIR (node localhost: $(node_state)); client environment:"
  print_env
}

case "$cmd" in
  start) do_start ;;
  stop) do_stop ;;
  status) do_status ;;
  env) print_env ;;
esac
