#!/bin/sh
# tools/sweep/sweep (docs/sweep.md): expand gives the grid's product, a random sample of the
# asked size within its bounds, the same for the same seed; a 4-job sweep of 1 s runs with
# GNU parallel here and through --sshloginfile (':', and a host reached by a stand-in ssh),
# gathers into a CSV whose rows, columns and values are those of the jobs' JSON, resumes
# only what failed (also through an sshlogin with its own ssh command); the Slurm script
# runs the job of its task, quotes its #SBATCH values ('%' as %%), and --rerun names the
# tasks of the jobs not ok; bad specs fail with file:line and exit 2. Real daemons (Slurm,
# sshd): tests/tools/test_sweep_cluster.sh.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sw=tools/sweep/sweep
sim=$(cd "$build" 2>/dev/null && pwd)/hpfc-sim
py=/usr/bin/python3
ok() { echo "ok   $1"; pass=$((pass+1)); }
ko() { echo "FAIL $1"; fail=$((fail+1)); }
check() { if eval "$2"; then ok "$1"; else ko "$1"; fi; }
scen=sim/scenarios/e1_circle_obstacle.ini

# --- expand: a grid
cat > "$tmp/grid.spec" <<EOF
[sweep]
scenario = $scen
plant = ode cvode
hpfc_sim = $sim
out = $tmp/grid
[grid]
controller.eq = sign tanh super-twisting   # 3
controller.in = pos tanhp                  # 2
target.center = 0.08 0 -0.02 | 0.08 0 -0.021
EOF
$sw expand "$tmp/grid.spec" > "$tmp/g1" 2> "$tmp/err"; rc=$?
check "grid expands to 2 x 3 x 2 x 2 = 24 jobs" '[ "$rc" = 0 ] && [ "$(wc -l < "$tmp/g1")" = 24 ]'
check "job ids 0000..0023, unique, one output dir each" \
  '[ "$(cut -f1 "$tmp/g1" | sort -u | wc -l)" = 24 ] && [ "$(head -1 "$tmp/g1" | cut -f1)" = 0000 ] && [ "$(tail -1 "$tmp/g1" | cut -f1)" = 0023 ] && [ "$(grep -o "cd $tmp/grid/[0-9]*" "$tmp/g1" | sort -u | wc -l)" = 24 ]'
$sw expand "$tmp/grid.spec" > "$tmp/g2" 2>&1
check "expand is deterministic" 'cmp -s "$tmp/g1" "$tmp/g2"'
check "every combination once, vector values kept whole" \
  '[ "$(grep -c -- "--plant cvode --set controller.eq=super-twisting --set controller.in=pos --set '"'"'target.center=0.08 0 -0.021'"'"'" "$tmp/g1")" = 1 ]'

# --- expand: a random sample
cat > "$tmp/rand.spec" <<EOF
[sweep]
scenario = $scen
hpfc_sim = $sim
out = $tmp/rand
samples = 25
seed = 7
[grid]
controller.eq = tanh super-twisting
[random]
target.k = loguniform 3000 30000
controller.Fz_ref = uniform 10 20
run.seed = int 1 50
reference.period = choice 8 10 12
EOF
$sw expand "$tmp/rand.spec" > "$tmp/r1" 2> "$tmp/err"; rc=$?
check "25 samples x 2 grid values = 50 jobs" '[ "$rc" = 0 ] && [ "$(wc -l < "$tmp/r1")" = 50 ]'
vals() { sed 's/.*--set controller.eq=\([^ ]*\) --set target.k=\([^ ]*\) --set controller.Fz_ref=\([^ ]*\) --set run.seed=\([^ ]*\) --set reference.period=\([^ ]*\) --quiet.*/\1 \2 \3 \4 \5/' "$1"; }
vals "$tmp/r1" > "$tmp/r1.v"
check "every draw within its bounds" 'awk "NF != 5 || \$2 < 3000 || \$2 > 30000 || \$3 < 10 || \$3 > 20 || \$4 < 1 || \$4 > 50 || \$4 != int(\$4) || (\$5 != 8 && \$5 != 10 && \$5 != 12) { bad = 1 } END { exit bad }" "$tmp/r1.v"'
check "the sample varies (25 distinct stiffnesses)" '[ "$(head -25 "$tmp/r1.v" | cut -d" " -f2 | sort -u | wc -l)" = 25 ]'
check "the same 25 draws for both grid values" \
  '[ "$(head -25 "$tmp/r1.v" | cut -d" " -f2-)" = "$(tail -25 "$tmp/r1.v" | cut -d" " -f2-)" ] && [ "$(head -25 "$tmp/r1.v" | cut -d" " -f1 | sort -u)" = tanh ]'
$sw expand "$tmp/rand.spec" > "$tmp/r2" 2>&1
sed 's/^seed = 7/seed = 8/' "$tmp/rand.spec" > "$tmp/rand8.spec"; $sw expand "$tmp/rand8.spec" > "$tmp/r3" 2>&1
check "same seed, same sample; another seed, another sample" 'cmp -s "$tmp/r1" "$tmp/r2" && ! cmp -s "$tmp/r1" "$tmp/r3" && [ "$(wc -l < "$tmp/r3")" = 50 ]'
sed 's/^samples = 25/samples = 30/' "$tmp/rand.spec" > "$tmp/rand30.spec"; $sw expand "$tmp/rand30.spec" | vals /dev/stdin > "$tmp/r4.v"
check "more samples keep the first draws" '[ "$(head -25 "$tmp/r4.v")" = "$(head -25 "$tmp/r1.v")" ]'

# --- run a 4-job sweep (1 s each) here with GNU parallel, gather
cat > "$tmp/run.spec" <<EOF
[sweep]
scenario = $scen
plant = ode cvode
hpfc_sim = $sim
out = $tmp/local
[fixed]
run.duration = 1
[grid]
controller.eq = tanh super-twisting
EOF
# The gathered CSV against the jobs' JSON: one row per job, the varied parameters, every
# JSON key in order, the values as the JSON has them.
csvcheck() { # DIR CSV NJOBS
  $py - "$1" "$2" "$3" <<'EOF'
import csv, json, os, sys
d, path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
rows = list(csv.reader(open(path)))
head, rows = rows[0], rows[1:]
assert len(rows) == n, "%d rows" % len(rows)
keys = list(json.load(open(os.path.join(d, rows[0][0], "metrics.json"))))
assert head == ["job", "run.plant", "controller.eq", "job_status", "exit_code"] + keys, head
for r in rows:
    m = json.load(open(os.path.join(d, r[0], "metrics.json")))
    assert r[3] == "ok" and r[4] == "0", r[:5]
    assert (r[1], r[2]) == (m["plant"], m["eq"]), r[:3]
    for k, v in zip(head[5:], r[5:]):
        assert (float(v) == m[k]) if isinstance(m[k], (int, float)) else v == m[k], (r[0], k, v, m[k])
print("ok")
EOF
}
$sw run "$tmp/run.spec" --jobs 2 > "$tmp/out" 2>&1; rc=$?
check "run: exit 0, 4 jobs in the joblog, all exit 0" \
  '[ "$rc" = 0 ] && [ "$(awk -F"\t" "NR > 1 && \$7 == 0" "$tmp/local/joblog" | wc -l)" = 4 ]'
check "run: each job dir has metrics.json, exit_status 0" \
  '[ "$(cat "$tmp"/local/00*/exit_status | tr -d "\n")" = 0000 ] && grep -q "\"status\":\"ok\"" "$tmp/local/0003/metrics.json"'
$sw gather "$tmp/local" > "$tmp/local.csv" 2> "$tmp/err"
check "gather: 4 rows, the varied parameters, every metric equal to the JSON's" \
  '[ "$(csvcheck "$tmp/local" "$tmp/local.csv" 4 2>&1)" = ok ] && cmp -s "$tmp/local.csv" "$tmp/local/results.csv"'

# the same through --sshloginfile ':' (this machine)
echo ':' > "$tmp/slf"
sed "s|^out = .*|out = $tmp/slf-out|" "$tmp/run.spec" > "$tmp/slf.spec"
$sw run "$tmp/slf.spec" --sshloginfile "$tmp/slf" > "$tmp/out" 2>&1; rc=$?
$sw gather "$tmp/slf-out" > "$tmp/slf.csv" 2>&1
check "sshloginfile ':': 4 jobs on ':', same CSV" \
  '[ "$rc" = 0 ] && [ "$(awk -F"\t" "NR > 1 && \$2 == \":\" && \$7 == 0" "$tmp/slf-out/joblog" | wc -l)" = 4 ] && [ "$(csvcheck "$tmp/slf-out" "$tmp/slf.csv" 4 2>&1)" = ok ]'
# and through a host parallel must reach by "ssh" (a stand-in that runs the command here,
# as ssh's remote shell would: the job lines survive parallel's remote quoting)
cat > "$tmp/fakessh" <<EOF
#!/bin/sh
while [ \$# -gt 0 ]; do case "\$1" in -l|-p|-o) shift 2 ;; -*) shift ;; *) break ;; esac; done
echo "\$1" >> "$tmp/fakessh.log"; shift; [ "\$1" = "--" ] && shift
exec sh -c "\$*"
EOF
chmod +x "$tmp/fakessh"
echo "1/$tmp/fakessh node1" > "$tmp/slf2"
sed "s|^out = .*|out = $tmp/ssh-out|" "$tmp/run.spec" > "$tmp/ssh.spec"
$sw run "$tmp/ssh.spec" --sshloginfile "$tmp/slf2" > "$tmp/out" 2>&1; rc=$?
$sw gather "$tmp/ssh-out" > "$tmp/ssh.csv" 2>&1
check "sshloginfile with a remote host: 4 jobs through ssh, same CSV" \
  '[ "$rc" = 0 ] && [ "$(grep -c node1 "$tmp/fakessh.log")" -ge 4 ] && [ "$(csvcheck "$tmp/ssh-out" "$tmp/ssh.csv" 4 2>&1)" = ok ]'
$sw run "$tmp/ssh.spec" --sshloginfile "$tmp/slf2" --transfer --print > "$tmp/cmd" 2>&1
check "--transfer sends hpfc-sim and the scenario, returns each job dir, each job says when it starts" \
  'grep -q -- "--basefile $sim --basefile $PWD/$scen --return '"'"'$tmp/ssh-out/{1}'"'"' --line-buffer '"'"'echo hpfc-sweep-started {1}; {=2 uq=}'"'"'" "$tmp/cmd"'
# a failed job through an sshlogin with its own ssh command (spaces in the joblog's Host,
# which GNU parallel 20221122 refuses on --resume-failed): the same command resumes
echo "1/$tmp/fakessh -o Port=2 -o User=me node1" > "$tmp/slf3"
printf '[sweep]\nscenario = %s\nhpfc_sim = %s\nout = %s\n[fixed]\nrun.duration = 1\n[grid]\nsafety.Fz_stop = 100 5\n' \
  "$scen" "$sim" "$tmp/ssh-fail" > "$tmp/sshfail.spec"
$sw run "$tmp/sshfail.spec" --sshloginfile "$tmp/slf3" > "$tmp/out" 2>&1; rc1=$?
$sw run "$tmp/sshfail.spec" --sshloginfile "$tmp/slf3" > "$tmp/out" 2>&1; rc=$?
check "an sshlogin with an ssh command: after a failed job the same command reruns it alone, Host spaces as %20" \
  '[ "$rc1" = 1 ] && [ "$rc" = 1 ] && ! grep -q "Format of" "$tmp/out" && [ "$(tail -n +2 "$tmp/ssh-fail/joblog" | cut -f1,7 | sort | tr "\t\n" ": ")" = "1:0 2:1 2:1 " ] && [ "$(sed -n 2p "$tmp/ssh-fail/joblog" | cut -f2)" = "$tmp/fakessh%20-o%20Port=2%20-o%20User=me%20node1" ]'

# resume: a job that failed (in the joblog) reruns, the others do not
cp "$tmp/local/0000/metrics.json" "$tmp/m0"
awk -F'\t' 'BEGIN { OFS = "\t" } NR > 1 && $1 == 3 { $7 = 1 } { print }' "$tmp/local/joblog" > "$tmp/jl" && cp "$tmp/jl" "$tmp/local/joblog"
rm -rf "$tmp/local/0002"
$sw run "$tmp/run.spec" --jobs 2 > "$tmp/out" 2>&1; rc=$?
check "resume: only the failed job reruns" \
  '[ "$rc" = 0 ] && [ -f "$tmp/local/0002/metrics.json" ] && cmp -s "$tmp/m0" "$tmp/local/0000/metrics.json" && [ "$(wc -l < "$tmp/local/joblog")" = 6 ]'
sed 's/^controller.eq = .*/controller.eq = sign/' "$tmp/run.spec" > "$tmp/other.spec"
$sw run "$tmp/other.spec" > "$tmp/out" 2>&1; rc=$?
check "another sweep into the same out dir is refused" '[ "$rc" = 2 ] && grep -q "different job list" "$tmp/out"'

# failed jobs are marked: one refused by hpfc-sim (run without the preflight), one stopped
cat > "$tmp/bad.spec" <<EOF
[sweep]
scenario = $scen
hpfc_sim = $sim
out = $tmp/bad
[fixed]
run.duration = 1
[grid]
safety.Fz_stop = 100 5
target.k = 10000 -5
EOF
$sw run "$tmp/bad.spec" --no-check > "$tmp/out" 2>&1; rc=$?
$sw gather "$tmp/bad" > "$tmp/bad.csv"
check "failed jobs: run exits 1, CSV marks ok / bad_input (blank metrics) / stopped" \
  '[ "$rc" = 1 ] && [ "$(cut -d, -f1-6 "$tmp/bad.csv" | tr "\n" " ")" = "job,safety.Fz_stop,target.k,job_status,exit_code,scenario 0000,100,10000,ok,0,e1_circle_obstacle 0001,100,-5,bad_input,2, 0002,5,10000,stopped,1,e1_circle_obstacle 0003,5,-5,bad_input,2, " ]'
rm -rf "$tmp/bad/0003"
$sw gather "$tmp/bad" | sed -n 5p | cut -d, -f1-5 > "$tmp/nr"
check "a job not run is marked not_run" '[ "$(cat "$tmp/nr")" = "0003,5,-5,not_run," ]'

# every job's metrics are kept: a run name with quotes, a backslash and a comma, and a
# metric that is not a finite number (hpfc-sim's null)
oddname="it's \"odd\" \\ a, b"
printf '[sweep]\nscenario = %s\nhpfc_sim = %s\nout = %s\n[fixed]\nrun.duration = 0.5\nrun.name = %s\n[grid]\ncontroller.Fz_ref = 15 1e308\n' \
  "$scen" "$sim" "$tmp/odd" "$oddname" > "$tmp/odd.spec"
$sw run "$tmp/odd.spec" > "$tmp/out" 2>&1; rc=$?
$sw gather "$tmp/odd" > "$tmp/odd.csv" 2>&1
cat > "$tmp/odd.py" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], encoding="utf-8")))
assert [r["job_status"] for r in rows] == ["ok", "ok"], rows
assert all(r["scenario"] == sys.argv[2] for r in rows), [r["scenario"] for r in rows]
float(rows[0]["CCF"])
assert rows[1]["CCF"] == "null", rows[1]["CCF"]
print("ok")
EOF
check "odd names and null metrics: both jobs ok, the name whole, CCF a number, then null" \
  '[ "$rc" = 0 ] && [ "$($py "$tmp/odd.py" "$tmp/odd.csv" "$oddname" 2>&1)" = ok ]'

# --- slurm: the script runs task k's job
$sw slurm "$tmp/run.spec" --out "$tmp/slurm" --max-parallel 2 --time 00:05:00 > "$tmp/s.sbatch" 2> "$tmp/err"; rc=$?
check "slurm: #SBATCH --array=0-3%2, --time quoted, the job list stored" \
  '[ "$rc" = 0 ] && grep -qx "#SBATCH --array=0-3%2" "$tmp/s.sbatch" && grep -qx "#SBATCH --time=\"00:05:00\"" "$tmp/s.sbatch" && [ "$(wc -l < "$tmp/slurm/jobs.txt")" = 4 ]'
# the #SBATCH values in double quotes ('\' and '"' escaped), a '%' of the directory as %%
qd="$tmp/a b%c \"q\" #"
$sw slurm "$tmp/run.spec" --out "$qd" --partition 'p "x"' > "$tmp/q.sbatch" 2> "$tmp/err"; rc=$?
check "slurm: an output dir with a space, %, quotes, #: --output=\"...%%c \\\"q\\\" #/slurm/%A_%a.out\"" \
  '[ "$rc" = 0 ] && grep -qxF "#SBATCH --output=\"$tmp/a b%%c \\\"q\\\" #/slurm/%A_%a.out\"" "$tmp/q.sbatch" && grep -qxF "#SBATCH --partition=\"p \\\"x\\\"\"" "$tmp/q.sbatch" && grep -qxF "#SBATCH --job-name=\"hpfc-sweep-run\"" "$tmp/q.sbatch"'
$sw slurm "$tmp/run.spec" --out "$tmp/b\\s" > /dev/null 2> "$tmp/err"; rc=$?
check "slurm: an output dir with a backslash is refused" '[ "$rc" = 2 ] && grep -q "cannot name" "$tmp/err"'
SLURM_ARRAY_TASK_ID=2 bash "$tmp/s.sbatch" > "$tmp/s.out" 2>&1; rc=$?
# same scenario, same seed: the same metrics but for the wall-clock ones
strip() { sed 's/,"wall_seconds".*//' "$1"; }
check "slurm task 2 runs job 0002 (cvode, tanh) and only it, same metrics as parallel's" \
  '[ "$rc" = 0 ] && [ "$(ls "$tmp/slurm" | tr "\n" " ")" = "0002 jobs.txt slurm " ] && [ "$(strip "$tmp/slurm/0002/metrics.json")" = "$(strip "$tmp/local/0002/metrics.json")" ] && grep -q "\"plant\":\"cvode\",\"eq\":\"tanh\"" "$tmp/slurm/0002/metrics.json"'
$sw slurm "$tmp/slurm/jobs.txt" --per-task 3 > "$tmp/s3.sbatch" 2> "$tmp/err"
SLURM_ARRAY_TASK_ID=1 bash "$tmp/s3.sbatch" > "$tmp/s.out" 2>&1; rc=$?
check "slurm from a job list, 3 per task: array 0-1, task 1 runs job 0003 alone" \
  '[ "$rc" = 0 ] && grep -qx "#SBATCH --array=0-1%64" "$tmp/s3.sbatch" && [ -f "$tmp/slurm/0003/metrics.json" ] && [ ! -d "$tmp/slurm/0001" ]'
SLURM_ARRAY_TASK_ID=2 bash "$tmp/s3.sbatch" > "$tmp/s.out" 2>&1; rc=$?
check "slurm: a task beyond the list exits 2" '[ "$rc" = 2 ] && grep -q "no such job" "$tmp/s.out"'
$sw gather "$tmp/slurm" | cut -d, -f1,4 | tr '\n' ' ' > "$tmp/sg"
check "gather after slurm tasks: ok, not_run" '[ "$(cat "$tmp/sg")" = "job,job_status 0000,not_run 0001,not_run 0002,ok 0003,ok " ]'
$sw slurm "$tmp/slurm/jobs.txt" --rerun --max-parallel 3 > "$tmp/r1.sbatch" 2> "$tmp/err"; rc1=$?
$sw slurm "$tmp/slurm/jobs.txt" --rerun --per-task 3 > "$tmp/r3.sbatch" 2> "$tmp/err"; rc=$?
check "slurm --rerun: the tasks of the jobs not ok, with %M: 0-1%3; 3 per task: 0%64" \
  '[ "$rc1" = 0 ] && [ "$rc" = 0 ] && grep -qx "#SBATCH --array=0-1%3" "$tmp/r1.sbatch" && grep -qx "#SBATCH --array=0%64" "$tmp/r3.sbatch" && SLURM_ARRAY_TASK_ID=1 bash "$tmp/r1.sbatch" > /dev/null 2>&1 && [ -f "$tmp/slurm/0001/metrics.json" ]'

# --- errors name file:line and exit 2
err() { # NAME EXPECTED-REGEX SPEC-BODY [sweep args]
  name=$1; want=$2; body=$3; shift 3
  printf '%s\n' "$body" > "$tmp/e.spec"
  $sw expand "$tmp/e.spec" "$@" > /dev/null 2> "$tmp/err"; rc=$?
  if [ "$rc" = 2 ] && grep -Eq "$want" "$tmp/err"; then ok "error: $name: $(head -1 "$tmp/err")"; else ko "error: $name: exit $rc, '$(cat "$tmp/err")'"; fi
}
hd="[sweep]
scenario = $scen
hpfc_sim = $sim"
err "unknown [sweep] key" "e.spec:4: unknown key 'smaples'" "$hd
smaples = 3"
err "unknown section" "e.spec:4: unknown section \[grdi\]" "$hd
[grdi]"
err "not a scenario key" "e.spec:5: unknown key 'Fz_ref' in \[grid\]" "$hd
[grid]
Fz_ref = 10 15"
err "empty grid" "e.spec:5: grid axis controller.eq has no values" "$hd
[grid]
controller.eq ="
err "bad number" "e.spec:6: target.k uniform HI: 'abc' is not a finite number" "$hd
samples = 3
[random]
target.k = uniform 1000 abc"
err "bounds reversed" "e.spec:6: target.k: LO 9 above HI 1" "$hd
samples = 3
[random]
target.k = int 9 1"
err "random without samples" "e.spec: \[random\] has 1 axes but \[sweep\] has no 'samples" "$hd
[random]
target.k = uniform 1 2"
err "duplicate key" "e.spec:6: controller.eq given twice \(first at line 5\)" "$hd
[grid]
controller.eq = tanh
controller.eq = sign"
err "key hpfc-sim refuses, found by the preflight" "e.spec:5: target.kk = 1: refused by hpfc-sim: .*unknown key 'kk'" "$hd
[grid]
target.kk = 1 2"
err "value hpfc-sim refuses" "e.spec:6: target.k = -5: refused by hpfc-sim: .*outside" "$hd
samples = 2
[random]
target.k = uniform -5 10000"
err "missing scenario file" "e.spec:2: scenario file not found: nope.ini" "[sweep]
scenario = nope.ini
hpfc_sim = $sim"
err "missing hpfc-sim" "hpfc-sim not found or not executable: $tmp/none/hpfc-sim \\(from .*e.spec:3: hpfc_sim\)" "[sweep]
scenario = $scen
hpfc_sim = $tmp/none/hpfc-sim"
printf '[sweep]\nscenario = %s\n' "$scen" > "$tmp/e.spec"
BUILD="$tmp/nobuild" $sw expand "$tmp/e.spec" > /dev/null 2> "$tmp/err"; rc=$?
check "error: missing hpfc-sim (the default \$BUILD/hpfc-sim): $(head -1 "$tmp/err")" \
  '[ "$rc" = 2 ] && grep -q "hpfc-sim not found or not executable: $tmp/nobuild/hpfc-sim (from the default" "$tmp/err"'
printf '0000\tls\n' > "$tmp/bad.jobs"
$sw run "$tmp/bad.jobs" > /dev/null 2> "$tmp/err"; rc=$?
check "a foreign job list is refused" '[ "$rc" = 2 ] && grep -q "bad.jobs:1: not a sweep job line" "$tmp/err"'
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
