#!/bin/sh
# tools/sweep/sweep (docs/sweep.md) on a real one-node Slurm (slurmctld, slurmd, munged)
# and through real sshd on 127.0.0.1, all configured in a scratch directory, started here
# and stopped by pid on exit:
#  - slurm: an output directory with a space, '%', a quote and '#' is accepted by sbatch,
#    --time, --partition, --mem and the %M limit reach the job, every task runs and the
#    results equal GNU parallel's local run; --rerun resubmits only the tasks whose jobs
#    are not ok and keeps %M (ArrayTaskThrottle); a '\' in the directory is refused;
#  - ssh, shared file system, an sshlogin with its own ssh command ('ssh -p PORT -F FILE
#    host'): the results equal the local run, and after a failed job the same command
#    resumes it (GNU parallel 20221122 alone refuses that joblog);
#  - ssh without a shared file system (--transfer to a second sshd whose view of the
#    output directory is a tmpfs of its own): the results come back equal to the local
#    run; during a run gather shows the started jobs as incomplete, after a Ctrl-C
#    (SIGINT to the run's process group) too, and the same command then completes them.
# Bounds: the results of a Slurm, ssh or --transfer run equal the local run's in every
# column but wall_seconds and realtime_factor (the wall clock); a wait (daemons up, an
# array finished, jobs started or gone) gives up after WAIT = 120 s. Jobs: 4 of 1 s
# (E1), 2 of 1 s (one stopped by safety.Fz_stop = 5), 2 of 60 s for the Ctrl-C.
# Needs root (slurmd runs the jobs as root: SlurmdUser=root; sshd's /run/sshd; the mount
# namespace of the second host) and tools/deps.sh test's packages; skips, saying which,
# without them. Real time: about 40 s. Four free TCP ports on 127.0.0.1, picked at random.
build=${BUILD:-build}
pass=0; fail=0
WAIT=120
PATH=$PATH:/usr/sbin:/sbin
sw=tools/sweep/sweep
py=/usr/bin/python3
sim=$(cd "$build" 2>/dev/null && pwd)/hpfc-sim
scen=sim/scenarios/e1_circle_obstacle.ini
ok() { echo "ok   $1"; pass=$((pass+1)); }
ko() { echo "FAIL $1"; fail=$((fail+1)); }
check() { if eval "$2"; then ok "$1"; else ko "$1"; fi; }
skip() { echo "SKIP $1"; echo "0 passed, 0 failed"; exit 0; }

missing=""
for b in slurmctld slurmd sbatch squeue scontrol scancel sinfo munged sshd ssh ssh-keygen rsync parallel unshare; do
  command -v "$b" > /dev/null 2>&1 || missing="$missing $b"
done
[ -z "$missing" ] || skip "not installed:$missing (tools/deps.sh test installs slurmctld slurmd slurm-client munge openssh-server rsync as root)"
[ "$(id -u)" = 0 ] || skip "needs root: slurmd runs the jobs as root (SlurmdUser=root), sshd needs /run/sshd, the second ssh host a mount namespace"
[ -x "$sim" ] || { echo "FAIL $build/hpfc-sim not built (make $build/hpfc-sim)"; echo "0 passed, 1 failed"; exit 1; }

# --- the scratch directory and the daemons' pids (munged's socket directory needs o+x)
tmp=$(mktemp -d); chmod 755 "$tmp"
pids=""
made_run_sshd=""
cleanup() {
  if [ -n "${SLURM_CONF:-}" ]; then
    # no job left on the node: the batch steps (slurmstepd) would outlive slurmd
    ids=$(squeue -h -o %A 2>/dev/null); [ -n "$ids" ] && scancel $ids 2>/dev/null
    w=0; while [ -n "$(squeue -h -o %A 2>/dev/null)" ] && [ "$w" -lt 30 ]; do sleep 1; w=$((w + 1)); done
  fi
  for p in $pids; do kill "$p" 2>/dev/null; done
  for p in $pids; do
    w=0; while kill -0 "$p" 2>/dev/null && [ "$w" -lt 50 ]; do sleep 0.2; w=$((w + 1)); done
    kill -9 "$p" 2>/dev/null; wait "$p" 2>/dev/null
  done
  [ -n "$made_run_sshd" ] && rmdir /run/sshd 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP
until_true() { # CONDITION: polls every 0.2 s for WAIT s
  _w=0
  while ! eval "$1"; do
    [ "$_w" -ge $((WAIT * 5)) ] && return 1
    sleep 0.2; _w=$((_w + 1))
  done
}
. "$(dirname "$0")/udp_ports.sh"
base=$(free_tcp_base 4) || { echo "FAIL no four free TCP ports"; echo "0 passed, 1 failed"; exit 1; }
ctld_port=$base slurmd_port=$((base + 1)) ssh_port=$((base + 2)) ssh2_port=$((base + 3))

# The results of two runs of the same jobs: the same rows, all ok, equal but for the
# wall clock.
same() { # CSV CSV
  $py - "$1" "$2" <<'EOF'
import csv, sys
a, b = (list(csv.DictReader(open(p, encoding="utf-8"))) for p in sys.argv[1:3])
assert len(a) == len(b) and a, (len(a), len(b))
for x, y in zip(a, b):
    assert x["job_status"] == "ok" and y["job_status"] == "ok", (x["job"], x["job_status"], y["job_status"])
    for k in ("wall_seconds", "realtime_factor"):
        x.pop(k); y.pop(k)
    assert x == y, [(k, x[k], y.get(k)) for k in x if x[k] != y.get(k)]
print("ok")
EOF
}
spec() { # FILE OUT DURATION GRID-LINES...
  f=$1 o=$2 d=$3; shift 3
  printf '[sweep]\nscenario = %s\nhpfc_sim = %s\nout = %s\n[fixed]\nrun.duration = %s\n[grid]\n' "$scen" "$sim" "$o" "$d" > "$f"
  for g; do printf '%s\n' "$g" >> "$f"; done
}
g4="run.plant = ode cvode
controller.eq = tanh super-twisting"

# --- the reference: GNU parallel here
spec "$tmp/local.spec" "$tmp/local" 1 "$g4"
$sw run "$tmp/local.spec" --jobs 2 > "$tmp/out" 2>&1; rc=$?
check "local run: 4 jobs ok" '[ "$rc" = 0 ] && [ "$(grep -c ",ok,0," "$tmp/local/results.csv")" = 4 ]'

# --- Slurm: munged with its own key and socket, slurmctld and slurmd on free ports
mkdir -p "$tmp/munge" "$tmp/slurm/state" "$tmp/slurm/spool" "$tmp/slurm/log"
chmod 755 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/key" bs=1024 count=1 2> /dev/null; chmod 600 "$tmp/munge/key"
munged -F --socket="$tmp/munge/socket" --key-file="$tmp/munge/key" --pid-file="$tmp/munge/pid" \
  --log-file="$tmp/munge/log" --seed-file="$tmp/munge/seed" > "$tmp/munge/out" 2>&1 &
pids="$pids $!"
# the node as slurmd sees this machine (CPUs, sockets, cores, memory)
node=$(slurmd -C 2> /dev/null | head -1 | sed 's/^NodeName=[^ ]*/NodeName=hpfcnode NodeHostname=localhost NodeAddr=127.0.0.1/')
cat > "$tmp/slurm/slurm.conf" <<EOF
ClusterName=hpfctest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/socket
StateSaveLocation=$tmp/slurm/state
SlurmdSpoolDir=$tmp/slurm/spool
SlurmctldPidFile=$tmp/slurm/slurmctld.pid
SlurmdPidFile=$tmp/slurm/slurmd.pid
SlurmctldLogFile=$tmp/slurm/log/slurmctld.log
SlurmdLogFile=$tmp/slurm/log/slurmd.log
# no cgroups needed: processes tracked by their parent, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MailProg=/bin/true
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
$node State=UNKNOWN
PartitionName=hpfcpart Nodes=hpfcnode Default=YES MaxTime=INFINITE State=UP
EOF
if until_true '[ -S "$tmp/munge/socket" ]'; then
  export SLURM_CONF="$tmp/slurm/slurm.conf"
  slurmctld -D -f "$SLURM_CONF" > "$tmp/slurm/log/ctld.out" 2>&1 &
  pids="$pids $!"
  slurmd -D -N hpfcnode -f "$SLURM_CONF" > "$tmp/slurm/log/slurmd.out" 2>&1 &
  pids="$pids $!"
fi
if until_true '[ "$(sinfo -h -n hpfcnode -o %t 2> /dev/null)" = idle ]'; then
  ok "slurm: slurmctld and slurmd up, node hpfcnode idle ($(echo "$node" | grep -o 'CPUs=[0-9]*') $(echo "$node" | grep -o 'RealMemory=[0-9]*'))"
  up=1
else
  ko "slurm: the node did not come up: $(tail -3 "$tmp/munge/out" "$tmp/slurm/log/"*.out | tr '\n' ' ')"
  up=""
fi
job_gone() { [ -z "$(squeue -h -j "$1" -o %A 2> /dev/null)" ]; }

# (given with --out: a spec's '#' starts a comment)
sd="$tmp/slurm out %x 'q' #1"
spec "$tmp/slurm.spec" "$tmp/unused" 1 "$g4"
if [ -n "$up" ]; then
  $sw slurm "$tmp/slurm.spec" --out "$sd" --max-parallel 2 --time 00:05:00 --partition hpfcpart --mem 100M > "$tmp/s.sbatch" 2> "$tmp/err"
  # held while scontrol reads it: the pending array's record has the limit
  jid=$(sbatch --parsable --hold "$tmp/s.sbatch" 2> "$tmp/sberr"); rc=$?
  scontrol show job "$jid" > "$tmp/show" 2>&1
  scontrol release "$jid" > /dev/null 2>&1
  check "slurm: sbatch takes the script of an output dir with a space, '%', a quote and '#' (--output=\"...%%x...\")" \
    '[ "$rc" = 0 ] && [ -n "$jid" ] && grep -q -- "--output=\".*%%x .*/%A_%a.out\"" "$tmp/s.sbatch"' 
  check "slurm: --time, --partition, --mem and --array's %2 reach the job" \
    'grep -q "TimeLimit=00:05:00" "$tmp/show" && grep -q "Partition=hpfcpart" "$tmp/show" && grep -q "MinMemoryNode=100M" "$tmp/show" && grep -q "ArrayTaskThrottle=2" "$tmp/show"'
  until_true 'job_gone "$jid"'
  $sw gather "$sd" > "$tmp/slurm.csv" 2> "$tmp/err"
  check "slurm: 4 tasks ran, results equal parallel's local run" '[ "$(same "$tmp/local/results.csv" "$tmp/slurm.csv" 2>&1)" = ok ]'
  check "slurm: the task logs at OUT/slurm/${jid}_0..3.out (the directory's '%x' kept)" \
    '[ "$(ls "$sd/slurm" | tr "\n" " ")" = "${jid}_0.out ${jid}_1.out ${jid}_2.out ${jid}_3.out " ]'
  # jobs 1 and 3 lost: the rerun script has their tasks only, and the limit
  rm -rf "$sd/0001" "$sd/0003"
  $sw slurm "$tmp/slurm.spec" --out "$sd" --max-parallel 2 --rerun > "$tmp/r.sbatch" 2> "$tmp/err"; rc=$?
  jid2=$(sbatch --parsable --hold "$tmp/r.sbatch" 2> "$tmp/sberr")
  scontrol show job "$jid2" > "$tmp/show" 2>&1
  scontrol release "$jid2" > /dev/null 2>&1
  check "slurm --rerun: #SBATCH --array=1,3%2, Slurm's job: ArrayTaskId=1,3%2, ArrayTaskThrottle=2" \
    '[ "$rc" = 0 ] && grep -qx "#SBATCH --array=1,3%2" "$tmp/r.sbatch" && grep -q "ArrayTaskId=1,3%2" "$tmp/show" && grep -q "ArrayTaskThrottle=2" "$tmp/show"'
  until_true 'job_gone "$jid2"'
  $sw gather "$sd" > "$tmp/slurm.csv" 2> "$tmp/err"
  check "slurm --rerun: the two jobs ran again, results equal the local run" \
    '[ "$(same "$tmp/local/results.csv" "$tmp/slurm.csv" 2>&1)" = ok ] && [ -f "$sd/slurm/${jid2}_1.out" ] && [ -f "$sd/slurm/${jid2}_3.out" ] && [ ! -f "$sd/slurm/${jid2}_0.out" ]'
  $sw slurm "$tmp/slurm.spec" --out "$sd" --rerun > "$tmp/r2.sbatch" 2> "$tmp/err"; rc=$?
  check "slurm --rerun with every job ok: exit 1, nothing to rerun" '[ "$rc" = 1 ] && grep -q "nothing to rerun" "$tmp/err" && [ ! -s "$tmp/r2.sbatch" ]'
fi
$sw slurm "$tmp/slurm.spec" --out "$tmp/back\\slash" > /dev/null 2> "$tmp/err"; rc=$?
check "slurm: an output dir with a backslash is refused (exit 2), nothing written" \
  '[ "$rc" = 2 ] && grep -q "cannot name" "$tmp/err" && [ ! -e "$tmp/back\\slash" ]'

# --- ssh: a host key, the user's key, sshd on 127.0.0.1 only
mkdir -p "$tmp/ssh"
ssh-keygen -q -t ed25519 -N '' -f "$tmp/ssh/host_key" && ssh-keygen -q -t ed25519 -N '' -f "$tmp/ssh/user_key" &&
  cp "$tmp/ssh/user_key.pub" "$tmp/ssh/authorized_keys"
# StrictModes no: the keys are under /tmp (mode 1777), which sshd's strict modes refuse
sshd_conf() { # PORT
  printf 'Port %s\nListenAddress 127.0.0.1\nHostKey %s\nPidFile none\nAuthorizedKeysFile %s\nPasswordAuthentication no\nKbdInteractiveAuthentication no\nUsePAM no\nPermitRootLogin prohibit-password\nStrictModes no\n' \
    "$1" "$tmp/ssh/host_key" "$tmp/ssh/authorized_keys"
}
sshd_conf "$ssh_port" > "$tmp/ssh/sshd_config"
sshd_conf "$ssh2_port" > "$tmp/ssh/sshd2_config"
printf 'Host *\n  IdentityFile %s\n  IdentitiesOnly yes\n  UserKnownHostsFile %s\n  StrictHostKeyChecking accept-new\n  BatchMode yes\n  LogLevel ERROR\n' \
  "$tmp/ssh/user_key" "$tmp/ssh/known_hosts" > "$tmp/ssh/config"
# sshd's privilege separation directory (the Debian service makes it at start)
[ -d /run/sshd ] || { mkdir -m 755 /run/sshd && made_run_sshd=1; }
/usr/sbin/sshd -D -e -f "$tmp/ssh/sshd_config" > "$tmp/ssh/sshd.log" 2>&1 &
pids="$pids $!"
# the sshlogin form with an ssh command of its own, options between -p and the host
login="ssh -p $ssh_port -F $tmp/ssh/config 127.0.0.1"
if until_true 'ssh -p $ssh_port -F "$tmp/ssh/config" 127.0.0.1 true 2> /dev/null'; then
  ok "sshd up on 127.0.0.1:$ssh_port, key login"
  echo "2/$login" > "$tmp/slf"
  spec "$tmp/ssh.spec" "$tmp/ssh-out" 1 "$g4"
  $sw run "$tmp/ssh.spec" --sshloginfile "$tmp/slf" > "$tmp/out" 2>&1; rc=$?
  check "ssh '$login': 4 jobs on it, results equal the local run" \
    '[ "$rc" = 0 ] && [ "$(awk -F"\t" "NR > 1 && \$2 == \"$login\"" "$tmp/ssh-out/joblog" | wc -l)" = 4 ] && [ "$(same "$tmp/local/results.csv" "$tmp/ssh-out/results.csv" 2>&1)" = ok ]'
  spec "$tmp/fail.spec" "$tmp/fail" 1 "safety.Fz_stop = 100 5"
  $sw run "$tmp/fail.spec" --sshloginfile "$tmp/slf" > "$tmp/out" 2>&1; rc1=$?
  cp "$tmp/fail/joblog" "$tmp/raw-joblog"; cp "$tmp/fail/0000/metrics.json" "$tmp/m0"
  $sw run "$tmp/fail.spec" --sshloginfile "$tmp/slf" > "$tmp/out2" 2>&1; rc=$?
  check "ssh resume after a failed job: the same command reruns it alone (exit 1: stopped again), no 'Format of joblog'" \
    '[ "$rc1" = 1 ] && [ "$rc" = 1 ] && ! grep -q "Format of" "$tmp/out2" && [ "$(cut -f1,7 "$tmp/fail/joblog" | tail -n +2 | sort | tr "\t\n" ": ")" = "1:0 2:1 2:1 " ] && cmp -s "$tmp/m0" "$tmp/fail/0000/metrics.json" && grep -q "1 ok, 1 stopped" "$tmp/out2"'
  check "ssh resume: the joblog's Host written with %20 for its spaces" \
    '[ "$(cut -f2 "$tmp/fail/joblog" | sed -n 2p)" = "$(echo "$login" | sed "s/ /%20/g")" ]'
  # what the normalising is for (not counted: a later GNU parallel may accept it)
  parallel --will-cite --resume-failed --joblog "$tmp/raw-joblog" --sshlogin "$login" true ::: 1 2 > "$tmp/praw" 2>&1
  grep -q "Format of" "$tmp/praw" && echo "note GNU parallel $(parallel --version | head -1 | cut -d" " -f3) alone: $(grep -o "Format of.*is wrong" "$tmp/praw" | sed "s|$tmp/||")"
else
  ko "sshd did not come up: $(tail -3 "$tmp/ssh/sshd.log" | tr '\n' ' ')"
fi

# --- a second ssh host without a shared file system: sshd in a mount namespace in which
# $tmp/remote is a tmpfs of its own (the same absolute paths, other files: a second host)
mkdir -p "$tmp/remote"
if unshare -m --propagation private true 2> /dev/null; then
  unshare -m --propagation private sh -c 'mount -t tmpfs -o mode=755 hpfc-sweep-host "$1" && exec /usr/sbin/sshd -D -e -f "$2"' \
    sh "$tmp/remote" "$tmp/ssh/sshd2_config" > "$tmp/ssh/sshd2.log" 2>&1 &
  pids="$pids $!"
  login2="ssh -p $ssh2_port -F $tmp/ssh/config 127.0.0.1"
  touch "$tmp/remote/here"
  if until_true 'ssh -p $ssh2_port -F "$tmp/ssh/config" 127.0.0.1 true 2> /dev/null'; then
    check "the second host does not see this one's $tmp/remote" \
      '$login2 "test -d $tmp/remote && ! test -e $tmp/remote/here" 2> /dev/null'
    echo "2/$login2" > "$tmp/slf2"
    spec "$tmp/xfer.spec" "$tmp/remote/xfer" 1 "$g4"
    $sw run "$tmp/xfer.spec" --sshloginfile "$tmp/slf2" --transfer > "$tmp/out" 2>&1; rc=$?
    check "--transfer: 4 jobs there, their directories back here, results equal the local run" \
      '[ "$rc" = 0 ] && [ "$(same "$tmp/local/results.csv" "$tmp/remote/xfer/results.csv" 2>&1)" = ok ] && ! $login2 "test -e $tmp/remote/xfer/jobs.txt"'
    # Ctrl-C: SIGINT to the run's process group, as a terminal sends it
    spec "$tmp/long.spec" "$tmp/remote/long" 60 "controller.eq = tanh super-twisting"
    # (a shell starts a background job with SIGINT ignored; a terminal's job has it)
    setsid $py -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execv(sys.argv[1], sys.argv[1:])' \
      $sw run "$tmp/long.spec" --sshloginfile "$tmp/slf2" --transfer > "$tmp/out" 2>&1 &
    runpid=$!
    started() { [ "$($sw gather "$tmp/remote/long" 2> /dev/null | grep -c ",incomplete,")" = 2 ]; }
    until_true 'started || ! kill -0 $runpid 2> /dev/null'
    check "--transfer: gather during the run shows the 2 started jobs incomplete" 'started && kill -0 $runpid'
    # the run's own process group (setsid), not this shell's
    pg=$(ps -o pgid= -p "$runpid" | tr -d ' ')
    [ -n "$pg" ] && [ "$pg" != "$(ps -o pgid= -p $$ | tr -d ' ')" ] && kill -INT "-$pg"
    wait "$runpid"; rc=$?
    $sw gather "$tmp/remote/long" > "$tmp/long.csv" 2> /dev/null
    # no job's shell (its command line names its directory) and no hpfc-sim of 60 s
    gone() { ! ps -eo args | grep -v grep | grep -qF -e "$tmp/remote/long/" -e "$sim $PWD/$scen --set run.duration=60"; }
    until_true gone
    check "--transfer, Ctrl-C: exit 1, '2 incomplete', gather shows both incomplete, no hpfc-sim left there" \
      '[ "$rc" = 1 ] && grep -q "sweep: 2 incomplete;" "$tmp/out" && [ "$(cut -d, -f3 "$tmp/long.csv" | tail -n +2 | tr "\n" " ")" = "incomplete incomplete " ] && gone'
    $sw run "$tmp/long.spec" --sshloginfile "$tmp/slf2" --transfer > "$tmp/out" 2>&1; rc=$?
    check "--transfer: the same command again completes both" \
      '[ "$rc" = 0 ] && grep -q "sweep: 2 ok;" "$tmp/out" && [ "$(grep -c ",ok,0," "$tmp/remote/long/results.csv")" = 2 ]'
  else
    ko "the second sshd did not come up: $(tail -3 "$tmp/ssh/sshd2.log" | tr '\n' ' ')"
  fi
else
  echo "SKIP --transfer checks: no mount namespace here (unshare -m) to stand in for a host without shared storage"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
