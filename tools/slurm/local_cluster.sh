#!/usr/bin/env bash
# A private single-node Slurm cluster on localhost for tests (Debian's slurm-wlm and munge):
# its own munge key and socket, slurm.conf, state, spool, pid and log files, all under DIR, on
# free TCP ports; nothing of /etc/slurm or /etc/munge is used or touched.
#
#   tools/slurm/local_cluster.sh start DIR   start munged, slurmctld and slurmd; wait until the node is idle
#   tools/slurm/local_cluster.sh stop DIR    stop them, by the process ids recorded under DIR
#   tools/slurm/local_cluster.sh env DIR     print the environment a client needs (SLURM_CONF=...)
#
# Runs as root (SlurmUser=root) in containers without systemd or cgroups: proctrack/linuxproc,
# task/none, no accounting. Exit 0 ok, 1 a daemon did not come up (its log is printed).
set -euo pipefail

cmd=${1:-}
dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop|env DIR" >&2; exit 2; }
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf=$dir/etc/slurm.conf

stop_pid() {  # stop_pid NAME PIDFILE: TERM, wait up to 10 s, then KILL
  local name=$1 file=$2 pid
  [ -f "$file" ] || return 0
  pid=$(cat "$file")
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "local_cluster: $name ($pid) did not stop on TERM; KILL" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
  fi
  rm -f "$file"
}

case "$cmd" in
  env)
    echo "SLURM_CONF=$conf"
    exit 0
    ;;
  stop)
    stop_pid slurmd "$dir/run/slurmd.pid"
    stop_pid slurmctld "$dir/run/slurmctld.pid"
    stop_pid munged "$dir/run/munged.pid"
    exit 0
    ;;
  start) ;;
  *) echo "usage: $0 start|stop|env DIR" >&2; exit 2 ;;
esac

for b in munged mungekey slurmctld slurmd sinfo; do
  command -v "$b" >/dev/null 2>&1 || [ -x "/usr/sbin/$b" ] || { echo "local_cluster: $b not found (install slurm-wlm and munge: tools/bootstrap.sh)" >&2; exit 1; }
done
export PATH="$PATH:/usr/sbin"

# A second start in the same folder first stops what the last one left.
"$0" stop "$dir"
rm -rf "$dir/etc" "$dir/state" "$dir/spool" "$dir/log" "$dir/run" "$dir/munge"
mkdir -p "$dir/etc" "$dir/state" "$dir/spool" "$dir/log" "$dir/run" "$dir/munge"
chmod 700 "$dir/munge"

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done

host=$(hostname -s)
cpus=$(nproc)
mungekey --create --keyfile="$dir/munge/munge.key" --force >/dev/null 2>&1 ||
  { dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none; }
chmod 400 "$dir/munge/munge.key"
socket=$dir/munge/munge.socket
munged --key-file="$dir/munge/munge.key" --socket="$socket" --pid-file="$dir/run/munged.pid" \
  --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" --force
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || { echo "local_cluster: munged did not start" >&2; cat "$dir/log/munged.log" >&2 || true; exit 1; }

cat > "$conf" <<EOF
# Written by tools/slurm/local_cluster.sh: a private test cluster, one node ($host).
ClusterName=overcast-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/slurmd-%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MinJobAge=600
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
export SLURM_CONF=$conf

# -D: in the foreground, so $! is the daemon; the pid files are ours as well.
slurmctld -D -i -f "$conf" >"$dir/log/slurmctld.stdout" 2>&1 &
echo $! > "$dir/run/slurmctld.pid"
for _ in $(seq 100); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
if ! scontrol ping 2>/dev/null | grep -q UP; then
  echo "local_cluster: slurmctld did not come up" >&2; tail -n 30 "$dir/log/slurmctld.log" "$dir/log/slurmctld.stdout" >&2 || true
  "$0" stop "$dir"; exit 1
fi
slurmd -D -f "$conf" -N "$host" >"$dir/log/slurmd.stdout" 2>&1 &
echo $! > "$dir/run/slurmd.pid"
for _ in $(seq 200); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.1
done
if [ "${state:-}" != idle ]; then
  echo "local_cluster: node $host is '${state:-unknown}', not idle" >&2
  tail -n 30 "$dir/log/slurmd.log" "$dir/log/slurmd.stdout" "$dir/log/slurmctld.log" >&2 || true
  "$0" stop "$dir"; exit 1
fi
echo "local_cluster: up in $dir (slurmctld port $ctld_port, slurmd port $slurmd_port; SLURM_CONF=$conf)"
