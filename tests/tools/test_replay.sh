#!/bin/sh
# End-to-end checks of hpfc-replay on tests/data/replay_small.csv: output shape and
# header, determinism, column-order independence, every option, the exit codes 0/1/2
# and the file:line messages for bad input. Last line: "N passed, M failed".
# Run from the repository root; BUILD (default build) holds hpfc-replay.

BUILD=${BUILD:-build}
R=$BUILD/hpfc-replay
DATA=tests/data/replay_small.csv
NROWS=20

pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok   $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }
finish() {
  echo "$pass passed, $fail failed"
  [ "$fail" -eq 0 ]
  exit $?
}

if [ ! -x "$R" ] || [ ! -f "$DATA" ]; then
  bad "setup: $R or $DATA missing (make $R)"
  finish
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/test_replay.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' INT TERM

# run ARGS...: stdout in $tmp/out, stderr in $tmp/err, exit status in $rc.
run() {
  "$R" "$@" >"$tmp/out" 2>"$tmp/err"
  rc=$?
}

# expect_rc NAME RC: the last run's exit status.
expect_rc() {
  if [ "$rc" -eq "$2" ]; then ok "$1"; else bad "$1 (exit $rc, want $2; stderr: $(head -c 300 "$tmp/err"))"; fi
}

# input_error NAME TEXT ARGS...: exit 2 and TEXT (fixed string) in the messages.
input_error() {
  name=$1; text=$2; shift 2
  run "$@"
  if [ "$rc" -eq 2 ] && grep -F -q -e "$text" "$tmp/err"; then
    ok "$name"
  else
    bad "$name (exit $rc, want 2 and '$text'; stderr: $(head -c 300 "$tmp/err"))"
  fi
}

# same NAME FILE1 FILE2: byte-identical outputs.
same() {
  if cmp -s "$2" "$3"; then ok "$1"; else bad "$1 ($2 and $3 differ)"; fi
}

# rows FILE: number of data lines after the header.
rows() { awk 'END { print NR - 1 }' "$1"; }

# drop_col NAME < in > out: the CSV without the column NAME.
drop_col() {
  awk -F, -v name="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) k = i }
    { s = ""; sep = ""; for (i = 1; i <= NF; i++) if (i != k) { s = s sep $i; sep = "," }; print s }'
}

# set_cell LINE NAME VALUE < in > out: one cell replaced (LINE counts the header as 1).
set_cell() {
  awk -F, -v ln="$1" -v name="$2" -v val="$3" 'BEGIN { OFS = "," }
    NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) k = i }
    NR == ln { $k = val } { print }'
}

# ------------------------------------------------------------ the good log
run "$DATA"
expect_rc "good log: exit 0" 0
cp "$tmp/out" "$tmp/base.csv"
cp "$tmp/err" "$tmp/base.err"

want_header="t,status,status_name,qdd0,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,sigma_z,sigma_a,sigma_b,dsigma_z,dsigma_a,dsigma_b,phi_z,phi_a,phi_b,sigma_in,phi_in,in_active,s_z,s_a,s_b,s_in,rows1,rank1,sv1_0,sv1_1,sv1_2,sv1_3,rank2,sv2_0,sv2_1,sv2_2,sv2_3,sv2_4,sv2_5,rank3,res1,res2,res3,err_x,err_y,err_z,err_rx,err_ry,err_rz,Fx_f,Fy_f,Fz_f,Ta_f,Tb_f,Tc_f,tcp_x,tcp_y,tcp_z,tcp_rx,tcp_ry,tcp_rz"
if [ "$(head -n 1 "$tmp/base.csv")" = "$want_header" ]; then ok "header: documented columns"; else bad "header: got $(head -n 1 "$tmp/base.csv")"; fi

n=$(rows "$tmp/base.csv")
if [ "$n" -eq "$NROWS" ]; then ok "one output row per input row ($n)"; else bad "row count $n, want $NROWS"; fi

if awk -F, 'NR == 1 { nf = NF } NF != nf { exit 1 }' "$tmp/base.csv"; then
  ok "every row has the header's $(echo "$want_header" | awk -F, '{ print NF }') cells"
else
  bad "rows with a cell count other than the header's"
fi

if awk -F, 'NR > 1 { for (i = 1; i <= NF; i++) if (i != 3 && $i !~ /^-?[0-9]+(\.[0-9]+)?(e[-+][0-9]+)?$/) exit 1 }' "$tmp/base.csv"; then
  ok "every cell but status_name is a finite number"
else
  bad "a non-numeric or non-finite output cell"
fi

if awk -F, 'NR > 1 && ($2 != 0 || $3 != "HPFC_OK") { exit 1 }' "$tmp/base.csv"; then ok "every row HPFC_OK"; else bad "a row not HPFC_OK"; fi

# t echoed exactly: the input's t (parsed) equals the output's t (parsed) row by row.
if awk -F, 'NR == FNR { if (FNR > 1) t[FNR] = $1 + 0; next } FNR > 1 && ($1 + 0) != t[FNR] { exit 1 }' "$DATA" "$tmp/base.csv"; then
  ok "t column echoes the input time"
else
  bad "t column differs from the input"
fi

# qdd is not trivially zero on a good log.
if awk -F, 'NR > 1 { for (i = 4; i <= 10; i++) if ($i != 0) nz = 1 } END { exit !nz }' "$tmp/base.csv"; then ok "qdd non-zero"; else bad "qdd all zero"; fi

if grep -q "rows=$NROWS ok=$NROWS errors=0" "$tmp/base.err"; then ok "summary on stderr"; else bad "summary: $(cat "$tmp/base.err")"; fi

run "$DATA"
same "deterministic: a second run is identical" "$tmp/out" "$tmp/base.csv"

run -o "$tmp/o1.csv" "$DATA"
same "-o FILE writes the same CSV" "$tmp/o1.csv" "$tmp/base.csv"
run --output="$tmp/o2.csv" "$DATA"
same "--output=FILE writes the same CSV" "$tmp/o2.csv" "$tmp/base.csv"
"$R" - <"$DATA" >"$tmp/o3.csv" 2>/dev/null
same "'-' reads standard input" "$tmp/o3.csv" "$tmp/base.csv"

# Columns by name: reversed order plus an ignored text column give the same output.
awk -F, '{ s = ""; for (i = NF; i >= 1; i--) s = s $i ","; print s (NR == 1 ? "note" : "free text") }' "$DATA" >"$tmp/rev.csv"
run "$tmp/rev.csv"
same "column order free, extra columns ignored" "$tmp/out" "$tmp/base.csv"

# CRLF line ends give the same output.
awk '{ printf "%s\r\n", $0 }' "$DATA" >"$tmp/crlf.csv"
run "$tmp/crlf.csv"
same "CRLF log" "$tmp/out" "$tmp/base.csv"

# The orientation as a quaternion instead of a rotation vector: same result to round-off.
awk -F, 'BEGIN { OFS = "," }
  NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "ref_rx") a = i; if ($i == "ref_ry") b = i; if ($i == "ref_rz") c = i }
            $a = "ref_qw"; $b = "ref_qx"; $c = "ref_qy"; print $0 ",ref_qz"; next }
  { x = $a; y = $b; z = $c; th = sqrt(x * x + y * y + z * z); s = sin(th / 2) / th
    $a = sprintf("%.17g", cos(th / 2)); $b = sprintf("%.17g", x * s); $c = sprintf("%.17g", y * s)
    print $0 "," sprintf("%.17g", z * s) }' "$DATA" >"$tmp/quat.csv"
run "$tmp/quat.csv"
if [ "$rc" -eq 0 ] && awk -F, 'NR == FNR { for (i = 4; i <= 10; i++) v[FNR, i] = $i; next }
    FNR > 1 { for (i = 4; i <= 10; i++) { d = $i - v[FNR, i]; if (d < 0) d = -d; if (d > 1e-9) exit 1 } }' "$tmp/base.csv" "$tmp/out"; then
  ok "quaternion reference = rotation-vector reference (1e-9)"
else
  bad "quaternion reference differs (exit $rc)"
fi

# Given reference twist and acceleration replace the backward differences: accepted,
# and they change the result (the reference of the log moves).
awk -F, 'NR == 1 { print $0 ",ref_vx,ref_vy,ref_vz,ref_wx,ref_wy,ref_wz,ref_ax,ref_ay,ref_az,ref_dwx,ref_dwy,ref_dwz"; next }
  { print $0 ",0,0,0,0,0,0,0,0,0,0,0,0" }' "$DATA" >"$tmp/tw.csv"
run "$tmp/tw.csv"
if [ "$rc" -eq 0 ] && [ "$(rows "$tmp/out")" -eq "$NROWS" ] && ! cmp -s "$tmp/out" "$tmp/base.csv"; then
  ok "optional twist/accel columns used"
else
  bad "twist/accel columns (exit $rc)"
fi

# ------------------------------------------------------------ options
all_ran=1
for eq in sign tanh quasi-continuous twisting super-twisting; do
  for in in pos tanhp; do
    run --eq "$eq" --in "$in" "$DATA"
    if [ "$rc" -eq 2 ] || [ "$(rows "$tmp/out")" -ne "$NROWS" ]; then all_ran=0; echo "  --eq $eq --in $in: exit $rc"; fi
    cp "$tmp/out" "$tmp/m_${eq}_${in}.csv"
  done
done
if [ "$all_ran" -eq 1 ]; then ok "all 10 commutation combinations run"; else bad "a commutation combination failed"; fi
same "defaults are --eq tanh --in tanhp" "$tmp/m_tanh_tanhp.csv" "$tmp/base.csv"
if ! cmp -s "$tmp/m_sign_pos.csv" "$tmp/m_tanh_pos.csv" && ! cmp -s "$tmp/m_twisting_pos.csv" "$tmp/m_super-twisting_pos.csv"; then
  ok "--eq changes the result"
else
  bad "--eq has no effect"
fi

printf '# test\neq_mode = sign   # standard SMC\n\nin_mode = pos\n' >"$tmp/p.params"
run --params "$tmp/p.params" "$DATA"
same "--params file = --eq sign --in pos" "$tmp/out" "$tmp/m_sign_pos.csv"
printf '\357\273\277# saved by an editor that writes a BOM\neq_mode = sign\nin_mode = pos\n' >"$tmp/bom.params"
run --params "$tmp/bom.params" "$DATA"
same "--params file with a UTF-8 BOM = --eq sign --in pos" "$tmp/out" "$tmp/m_sign_pos.csv"
run --set eq_mode=sign --set "in_mode = pos" "$DATA"
same "--set = --eq sign --in pos" "$tmp/out" "$tmp/m_sign_pos.csv"
run --eq sign --in pos --params "$tmp/p.params" --eq tanh --set in_mode=tanhp "$DATA"
same "command-line order: the later source wins" "$tmp/out" "$tmp/base.csv"
run --set Fz_ref=10 "$DATA"
if [ "$rc" -eq 0 ] && awk -F, 'NR == 2 { exit !($11 > 4.9) }' "$tmp/out"; then
  ok "--set Fz_ref=10 moves sigma_z"
else
  bad "--set Fz_ref had no effect"
fi

run --robot iiwa14 "$DATA"
if [ "$rc" -ne 2 ] && [ "$(rows "$tmp/out")" -eq "$NROWS" ]; then ok "--robot iiwa14 runs"; else bad "--robot iiwa14 (exit $rc)"; fi

run --help
if [ "$rc" -eq 0 ] && grep -q '^usage:' "$tmp/out"; then ok "--help: usage, exit 0"; else bad "--help (exit $rc)"; fi

# ------------------------------------------------------------ controller errors: exit 1
# Row 11 (line 12) has q3 beyond its limit plus q_margin: HPFC_E_RANGE for that row only;
# it is written with zero qdd and the run goes on.
set_cell 12 q3 4.0 <"$DATA" >"$tmp/range.csv"
run "$tmp/range.csv"
expect_rc "a controller error in one row: exit 1" 1
if [ "$(rows "$tmp/out")" -eq "$NROWS" ] &&
   awk -F, 'NR == 12 { if ($2 != 4 || $3 != "HPFC_E_RANGE") exit 1; for (i = 4; i <= 10; i++) if ($i != 0) exit 1; next }
            NR > 1 && $2 != 0 { exit 1 }' "$tmp/out"; then
  ok "the error row is written (HPFC_E_RANGE, zero qdd), the others are HPFC_OK"
else
  bad "error row handling"
fi
if grep -q "rows=$NROWS ok=$((NROWS - 1)) errors=1 HPFC_E_RANGE=1" "$tmp/err"; then ok "summary counts errors by status"; else bad "summary: $(cat "$tmp/err")"; fi

# Row 11 at q = 0 (the Sawyer stretched out: a singular wrist) loses level-1 rank: the
# row is written with its diagnostics (rank1 < rows1) and the replay continues.
awk -F, 'BEGIN { OFS = "," } NR == 12 { for (i = 2; i <= 8; i++) $i = 0 } { print }' "$DATA" >"$tmp/rank.csv"
run "$tmp/rank.csv"
expect_rc "rank loss in one row: exit 1" 1
if [ "$(rows "$tmp/out")" -eq "$NROWS" ] &&
   awk -F, 'NR == 12 { if ($3 != "HPFC_E_RANK_LOSS" || !($28 < $27)) exit 1; next } NR > 1 && $2 != 0 { exit 1 }' "$tmp/out"; then
  ok "rank-loss row written with rank1 < rows1, the run goes on"
else
  bad "rank-loss row handling"
fi

# ------------------------------------------------------------ input errors: exit 2
B=$tmp/bad.csv
drop_col Fz <"$DATA" >"$B"
input_error "missing column" "bad.csv:1: missing column 'Fz'" "$B"
drop_col ref_ry <"$DATA" >"$B"
input_error "incomplete rotation vector" "missing column 'ref_ry'" "$B"
drop_col ref_rx <"$DATA" | drop_col ref_ry | drop_col ref_rz >"$B"
input_error "no reference orientation" "missing reference orientation" "$B"
set_cell 5 Fz abc <"$DATA" >"$B"
input_error "non-numeric cell: file, line, column" "bad.csv:5: column 18 (Fz): 'abc': not a decimal number" "$B"
set_cell 6 qd2 nan <"$DATA" >"$B"
input_error "nan cell" "bad.csv:6: column 11 (qd2): 'nan': non-finite" "$B"
set_cell 3 Tb -inf <"$DATA" >"$B"
input_error "inf cell" "bad.csv:3: column 20 (Tb)" "$B"
set_cell 4 ref_x 1e999 <"$DATA" >"$B"
input_error "overflowing cell" "out of the range" "$B"
set_cell 4 ref_x "" <"$DATA" >"$B"
input_error "empty cell" "bad.csv:4: column 22 (ref_x): '': empty cell" "$B"
set_cell 4 q1 "0.5 0.6" <"$DATA" >"$B"
input_error "two numbers in a cell" "bad.csv:4: column 3 (q1)" "$B"
awk 'NR == 7 { sub(/,[^,]*$/, "") } { print }' "$DATA" >"$B"
input_error "too few cells" "bad.csv:7: 26 cells, the header has 27" "$B"
awk 'NR == 7 { $0 = $0 ",1" } { print }' "$DATA" >"$B"
input_error "too many cells" "bad.csv:7: 28 cells, the header has 27" "$B"
set_cell 4 t 0.02 <"$DATA" >"$B"
input_error "repeated time" "bad.csv:4: column 1 (t): time 0.02 is not after" "$B"
set_cell 4 t 0.01 <"$DATA" >"$B"
input_error "decreasing time" "bad.csv:4: column 1 (t)" "$B"
awk 'NR == 9 { s = $0; while (length(s) < 20000) s = s "0"; $0 = s } { print }' "$DATA" >"$B"
input_error "line longer than the buffer" "bad.csv:9: line too long" "$B"
awk 'NR == 9 { print "" } { print }' "$DATA" >"$B"
input_error "empty line" "bad.csv:9: empty line" "$B"
tail -n +2 "$DATA" >"$B"
input_error "header line required" "bad.csv:1: a header line naming the columns is required" "$B"
: >"$B"
input_error "empty file" "empty file" "$B"
awk -F, 'NR == 1 { print $0 ",Fz"; next } { print $0 ",1" }' "$DATA" >"$B"
input_error "duplicated column" "column 'Fz' appears twice" "$B"
awk -F, 'NR == 1 { print $0 ",ref_qw,ref_qx,ref_qy,ref_qz"; next } { print $0 ",1,0,0,0" }' "$DATA" >"$B"
input_error "two reference orientations" "both ref_qw..ref_qz and ref_rx..ref_rz" "$B"
awk -F, 'NR == 1 { print $0 ",ref_vx,ref_vy"; next } { print $0 ",0,0" }' "$DATA" >"$B"
input_error "incomplete twist" "missing column 'ref_vz' (reference twist: all or none)" "$B"
awk -F, 'BEGIN { OFS = "," } NR == 1 { for (i = 1; i <= NF; i++) if ($i == "ref_qw") k = i } NR == 5 { $k = 2 } { print }' "$tmp/quat.csv" >"$B"
input_error "non-unit quaternion" "bad.csv:5: columns ref_qw..ref_qz: not a unit quaternion" "$B"
{ head -n 2 "$DATA"; printf '0.04'; printf '\000'; printf ',1\n'; } >"$B"
input_error "NUL byte" "bad.csv:3: NUL byte" "$B"
input_error "nonexistent input" "$tmp/nope.csv" "$tmp/nope.csv"

# A bad row stops the run; the rows before it stay written and the exit status says 2.
set_cell 5 Fz abc <"$DATA" >"$B"
run "$B"
if [ "$rc" -eq 2 ] && [ "$(rows "$tmp/out")" -eq 3 ]; then ok "rows before an input error are written, then exit 2"; else bad "partial output (exit $rc, $(rows "$tmp/out") rows)"; fi

# A bad header never truncates an existing output file, and the log is never overwritten.
echo keep >"$tmp/keep.csv"
drop_col t <"$DATA" >"$B"
run -o "$tmp/keep.csv" "$B"
if [ "$rc" -eq 2 ] && [ "$(cat "$tmp/keep.csv")" = keep ]; then ok "bad header leaves -o FILE untouched"; else bad "-o FILE clobbered on a bad header"; fi
cp "$DATA" "$tmp/log.csv"
input_error "output = input refused" "is the input file" -o "$tmp/log.csv" "$tmp/log.csv"
same "the log survives -o onto itself" "$tmp/log.csv" "$DATA"

# ------------------------------------------------------------ usage errors: exit 2
input_error "unknown option" "unknown option '--frobnicate'" --frobnicate "$DATA"
if grep -q '^usage:' "$tmp/err"; then ok "usage printed on a usage error"; else bad "no usage on stderr"; fi
input_error "missing option value" "option -o needs a value" "$DATA" -o
input_error "empty option value" "option --robot: empty value" --robot= "$DATA"
input_error "no input file" "no input file"
input_error "two input files" "more than one input file" "$DATA" "$DATA"
input_error "unknown robot" "unknown arm 'ur5'" --robot ur5 "$DATA"
input_error "unknown --eq" "--eq: unknown mode 'smc'" --eq smc "$DATA"
input_error "unknown --in" "--in: unknown mode 'tanh'" --in tanh "$DATA"
input_error "--help takes no value" "takes no value" --help=1
input_error "--set unknown key" "unknown key 'Kx'" --set Kx=1 "$DATA"
input_error "--set without =" "expected key=value" --set Ts "$DATA"
input_error "--set bad number" "Ts: '0.02s': not a decimal number" --set Ts=0.02s "$DATA"
input_error "--set wrong count" "K_eq: expected 3 numbers, got 2" --set K_eq=1,2 "$DATA"
input_error "--set empty item: the whole list and the place" "K_eq: empty item 2 in the list '1,,2,3'" --set K_eq=1,,2,3 "$DATA"
input_error "validation names the field" "invalid parameter Ts = -1" --set Ts=-1 "$DATA"
input_error "validation of a vector field" "invalid parameter K_eq" --set K_eq.b=0 "$DATA"
printf 'Ts = 0.02\n# ok\nK_sp = 1\nFz_ref: 12\n' >"$tmp/bad.params"
input_error "params file: file and line" "bad.params:4: expected 'key = value'" --params "$tmp/bad.params" "$DATA"
printf 'Ts = 0.02\nTs = 0.03\n' >"$tmp/bad.params"
input_error "params file: repeated key" "bad.params:2: 'Ts' already set at line 1" --params "$tmp/bad.params" "$DATA"
printf 'q0 = 0 0 0 0 0 0\n' >"$tmp/bad.params"
input_error "params file: q0 count follows --robot" "q0: expected 7 numbers, got 6" --params "$tmp/bad.params" "$DATA"
input_error "params file missing" "nope.params" --params "$tmp/nope.params" "$DATA"

finish
