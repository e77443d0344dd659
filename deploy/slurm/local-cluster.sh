#!/usr/bin/env bash
# End-to-end check of the Slurm path on this machine: starts a single-node Slurm cluster
# (munged, slurmctld, slurmd; every file under one temporary directory), runs the same
# certificate sweep once as a single process and once as a job array of shards plus the
# merge job (submit.sh), and checks that the merged certificate equals the single-process
# one field by field (compare.py). Prints PASS or FAIL; exits non-zero on a mismatch, a
# failed or timed-out job, or a daemon left running. Stops every daemon it started.
#
#   deploy/slurm/local-cluster.sh
#
# Installs Debian's slurm-wlm and munge when they are missing (apt-get; needs root).
# Environment (all optional):
#   FXT_SAMPLES (64), FXT_SHARDS (4), FXT_SEED (1), FXT_MODEL (paper_robot),
#   FXT_GAINS (verify/gains/synthesized_3s.toml), FXT_VERIFY (default: cargo build
#   --release --bin verify, then $CARGO_TARGET_DIR/release/verify), FXT_TIMEOUT (s for
#   the jobs, 300), FXT_KEEP=1 (keep the temporary directory), FXT_SLURMCTLD_PORT (16817),
#   FXT_SLURMD_PORT (16818).
set -euo pipefail
t_start=$SECONDS
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
samples=${FXT_SAMPLES:-64}
shards=${FXT_SHARDS:-4}
seed=${FXT_SEED:-1}
model=${FXT_MODEL:-paper_robot}
gains=$(realpath "${FXT_GAINS:-$repo/verify/gains/synthesized_3s.toml}")
timeout=${FXT_TIMEOUT:-300}
ctld_port=${FXT_SLURMCTLD_PORT:-16817}
slurmd_port=${FXT_SLURMD_PORT:-16818}

say() { echo "local-cluster: $*"; }
error=""
fail() {
  error=$*
  echo "local-cluster: error: $*" >&2
  exit 1
}
# True while process $1 exists and is not a zombie.
running() {
  local s
  s=$(ps -o stat= -p "$1" 2>/dev/null) || return 1
  [[ $s != Z* ]]
}
# wait_for WHAT SECONDS PID COMMAND...: until COMMAND succeeds; fails if PID dies.
wait_for() {
  local what=$1 end=$((SECONDS + $2)) pid=$3
  shift 3
  until "$@" >/dev/null 2>&1; do
    running "$pid" || fail "$what: the daemon (pid $pid) exited"
    ((SECONDS < end)) || fail "timed out waiting for $what"
    sleep 0.5
  done
}

tmp=""
munged_pid="" ctld_pid="" slurmd_pid="" array="" merge="" result=""
stepd_before=" $(pgrep -d ' ' -x slurmstepd || true) "

# Stops daemon $2 (pid $1): SIGTERM, up to 15 s, then SIGKILL; reaps it.
stop() {
  local pid=$1 name=$2 i
  [[ -n $pid ]] || return 0
  if running "$pid"; then
    kill -TERM "$pid" 2>/dev/null
    for ((i = 0; i < 30; i++)); do
      running "$pid" || break
      sleep 0.5
    done
    if running "$pid"; then
      echo "local-cluster: $name (pid $pid) ignored SIGTERM; killing it" >&2
      kill -KILL "$pid" 2>/dev/null
    fi
  fi
  wait "$pid" 2>/dev/null
  return 0
}

job_states() { # the JobState of every record of jobs "$@", one a line
  local j
  for j in "$@"; do
    scontrol -o show job "$j" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2
  done
}
terminal() { [[ $1 =~ ^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$ ]]; }

# The running slurmstepd processes that were not there before this script started
# (with "all": zombies too).
new_stepds() {
  local p
  for p in $(pgrep -x slurmstepd); do
    [[ $stepd_before == *" $p "* ]] || { [[ ${1:-} != all ]] && ! running "$p"; } || echo "$p"
  done
}

cleanup() {
  local rc=$? left=() p s i
  trap - EXIT
  set +e
  # Jobs first (a job still running at a failure), then the daemons.
  if [[ -n $array$merge ]] && running "${ctld_pid:-0}"; then
    scancel $array $merge 2>/dev/null
    for ((i = 0; i < 40; i++)); do
      s=$(job_states $array $merge | grep -cvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$')
      [[ $s == 0 ]] && break
      sleep 0.5
    done
  fi
  # The job steps (slurmstepd) end a moment after their jobs do; let them, while
  # slurmd is still there to hear from them.
  for ((i = 0; i < 30; i++)); do
    [[ -z $(new_stepds) ]] && break
    sleep 0.5
  done
  stop "$slurmd_pid" slurmd
  stop "$ctld_pid" slurmctld
  stop "$munged_pid" munged
  # A job step of ours still there (slurmstepd outlives slurmd when a job is stuck).
  for p in $(new_stepds); do
    left+=("slurmstepd $p")
    kill -KILL "$p" 2>/dev/null
  done
  # Ended job steps are reparented to init, which reaps them: give it a moment, so that
  # pgrep finds no slurmstepd of ours afterwards, not even a zombie.
  for ((i = 0; i < 20; i++)); do
    [[ -z $(new_stepds all) ]] && break
    sleep 0.5
  done
  for p in $munged_pid $ctld_pid $slurmd_pid; do
    running "$p" && left+=("$(ps -o comm= -p "$p") $p")
  done
  if [[ -n $tmp ]]; then
    for p in $(pgrep -f "$tmp"); do
      running "$p" && left+=("$(ps -o comm= -p "$p") $p")
    done
  fi
  if ((${#left[@]})); then
    echo "local-cluster: error: left running: ${left[*]}" >&2
    rc=1
  else
    say "daemons stopped; nothing left running (pgrep: no munged/slurmctld/slurmd/slurmstepd of this run)"
  fi
  if [[ $rc == 0 && $result == pass ]]; then
    say "PASS: merged certificate == single-process certificate ($verdict_note), $((SECONDS - t_start)) s in all"
    [[ ${FXT_KEEP:-0} == 1 ]] && say "kept $tmp" || rm -rf "$tmp"
  else
    [[ $rc == 0 ]] && rc=1
    if [[ -n $tmp && -d $tmp/log ]]; then
      for f in "$tmp"/log/{munged.out,slurmctld.log,slurmd.log,single.out,submit.err} "$tmp"/out/logs/*; do
        [[ -s $f ]] || continue
        echo "--- $f (last lines)" >&2
        tail -n 6 "$f" >&2
      done
      echo "local-cluster: files kept in $tmp" >&2
    fi
    # The reason again, last, where a trimmed log (tail) keeps it.
    [[ -n $error ]] && echo "local-cluster: error: $error" >&2
    echo "local-cluster: FAIL (exit $rc) after $((SECONDS - t_start)) s" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'error="interrupted (SIGINT)"; exit 130' INT
trap 'error="interrupted (SIGTERM)"; exit 143' TERM

# 1. Packages.
# tool:Debian package
tools=(munged:munge munge:munge unmunge:munge slurmctld:slurm-wlm slurmd:slurm-wlm
  sbatch:slurm-wlm squeue:slurm-wlm scontrol:slurm-wlm sinfo:slurm-wlm scancel:slurm-wlm
  ps:procps pgrep:procps python3:python3)
missing=() packages=()
for t in "${tools[@]}"; do
  if ! command -v "${t%%:*}" >/dev/null; then
    missing+=("${t%%:*}")
    [[ " ${packages[*]} " == *" ${t#*:} "* ]] || packages+=("${t#*:}")
  fi
done
if ((${#missing[@]})); then
  [[ $EUID == 0 ]] || fail "missing ${missing[*]}; run as root to apt-get install ${packages[*]}"
  say "installing ${packages[*]} (missing: ${missing[*]})"
  t0=$SECONDS
  aptlog=/tmp/fxt-slurm-apt.log
  # No daemon is started by the packages' maintainer scripts (no systemd here; we start
  # our own): policy-rc.d forbids it for the duration of the install.
  policy=/usr/sbin/policy-rc.d made_policy=0
  if [[ ! -e $policy ]]; then
    printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod +x "$policy" && made_policy=1
  fi
  rc=0
  {
    DEBIAN_FRONTEND=noninteractive apt-get update -q &&
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${packages[@]}"
  } >"$aptlog" 2>&1 || rc=$?
  ((made_policy)) && rm -f "$policy"
  if ((rc)); then
    tail -n 15 "$aptlog" >&2
    fail "apt-get failed (exit $rc; log $aptlog)"
  fi
  for t in "${tools[@]}"; do
    command -v "${t%%:*}" >/dev/null || fail "${t%%:*} still missing after installing ${t#*:}"
  done
  say "installed in $((SECONDS - t0)) s (log $aptlog)"
fi
say "$(slurmctld -V), $(munged --version 2>&1 | head -n 1)"

# 2. The verify binary.
if [[ -n ${FXT_VERIFY:-} ]]; then
  verify=$(realpath "$FXT_VERIFY")
else
  t0=$SECONDS
  (cd "$repo" && cargo build --release -q --bin verify)
  verify=${CARGO_TARGET_DIR:-$repo/target}/release/verify
  verify=$(realpath "$verify")
  say "verify: $verify (cargo build --release: $((SECONDS - t0)) s)"
fi
[[ -x $verify ]] || fail "$verify is not executable"

# 3. The cluster: munged, slurmctld, slurmd, all files under $tmp.
tmp=$(mktemp -d /tmp/fxt-slurm.XXXXXX)
mkdir -p "$tmp"/{munge,state,spool,log,run,out}
chmod 700 "$tmp" "$tmp/munge"
t0=$SECONDS
key=$tmp/munge/munge.key
sock=$tmp/munge/munge.socket
dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
chmod 400 "$key"
munged -F --force --key-file="$key" --socket="$sock" --pid-file="$tmp/run/munged.pid" \
  --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed" \
  >"$tmp/log/munged.out" 2>&1 &
munged_pid=$!
wait_for munged 20 "$munged_pid" test -S "$sock"
munge -S "$sock" -n | unmunge -S "$sock" >/dev/null || fail "munge round trip failed on $sock"

host=$(hostname -s)
hw=$(slurmd -C 2>/dev/null | head -n 1 || true)
if [[ $hw == NodeName=*" CPUs="*" RealMemory="* ]]; then
  hw=${hw#NodeName=* }
else
  hw="CPUs=$(nproc) RealMemory=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024))"
fi
conf=$tmp/slurm.conf
cat >"$conf" <<EOF
# Single-node cluster of deploy/slurm/local-cluster.sh (no systemd, no cgroups, no accounting).
ClusterName=fxtlocal
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host $hw State=UNKNOWN
PartitionName=fxt Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$conf
slurmctld -D -f "$conf" >"$tmp/log/slurmctld.out" 2>&1 &
ctld_pid=$!
ctld_up() { scontrol ping | grep -q 'is UP'; }
wait_for slurmctld 30 "$ctld_pid" ctld_up
slurmd -D -f "$conf" -N "$host" >"$tmp/log/slurmd.out" 2>&1 &
slurmd_pid=$!
node_idle() { [[ $(sinfo -h -n "$host" -o %t) == idle ]]; }
wait_for "node $host to be idle" 60 "$slurmd_pid" node_idle
say "cluster up in $((SECONDS - t0)) s: node $host ($hw), partition fxt, files in $tmp"

# 4. The sweep as one process.
t0=$SECONDS
rc=0
"$verify" certify --model "$model" --gains "$gains" --samples "$samples" --seed "$seed" \
  --out "$tmp/single.json" >"$tmp/log/single.out" 2>&1 || rc=$?
if [[ $rc != 0 ]] && ! [[ $rc == 1 && -s $tmp/single.json ]]; then
  fail "single-process verify certify failed (exit $rc): $(tail -n 3 "$tmp/log/single.out")"
fi
say "single process: $samples samples, seed $seed, gains ${gains#"$repo"/}: $((SECONDS - t0)) s"

# 5. The same sweep as a job array of $shards shards plus the merge job.
t0=$SECONDS
ids=$(FXT_VERIFY=$verify FXT_GAINS=$gains FXT_OUT=$tmp/out FXT_SHARDS=$shards \
  FXT_SAMPLES=$samples FXT_SEED=$seed FXT_MODEL=$model "$here/submit.sh" 2>"$tmp/log/submit.err") ||
  fail "submit.sh failed: $(cat "$tmp/log/submit.err")"
read -r array merge <<<"$ids"
[[ $array =~ ^[0-9]+$ && $merge =~ ^[0-9]+$ ]] || fail "submit.sh printed \"$ids\", not two job ids"
end=$((SECONDS + timeout))
while :; do
  states=$(job_states "$array" "$merge")
  [[ -n $states ]] || fail "slurmctld knows neither job $array nor $merge"
  done_all=1
  while read -r s; do terminal "$s" || done_all=0; done <<<"$states"
  ((done_all)) && break
  ((SECONDS < end)) || fail "jobs not finished after $timeout s: $(squeue -h -j "$array,$merge" -o '%i %T %r' | tr '\n' ';')"
  running "$ctld_pid" && running "$slurmd_pid" || fail "a Slurm daemon exited while the jobs ran"
  sleep 1
done
tasks=$(scontrol -o show job "$array" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort | uniq -c | xargs)
ntasks=$(scontrol -o show job "$array" | grep -c 'JobState=COMPLETED' || true)
mstate=$(job_states "$merge")
[[ $ntasks == "$shards" ]] || fail "array job $array: $ntasks of $shards tasks COMPLETED ($tasks); merge job $merge $mstate"
[[ $mstate == COMPLETED ]] || fail "merge job $merge: $mstate"
say "job array $array ($shards shards) + merge job $merge (afterok): all COMPLETED in $((SECONDS - t0)) s"
merged=$tmp/out/certificate.json
[[ -s $merged ]] || fail "no merged certificate $merged"
grep -h '^verdict:' "$tmp"/out/logs/merge_*.out | sed 's/^/local-cluster: merge job: /' || true

# 6. Equality of the two certificates (every field; compare.py says which are excluded).
python3 "$here/compare.py" "$tmp/single.json" "$merged" | sed 's/^/local-cluster: /' ||
  fail "the merged certificate differs from the single-process one"
cmp -s "$tmp/single.json" "$merged" && say "(the two files are also byte-identical)"
verdict_note="certificate verdict $(python3 -c 'import json,sys; print("PASS" if json.load(open(sys.argv[1]))["ok"] else "FAIL")' "$merged")"
result=pass
