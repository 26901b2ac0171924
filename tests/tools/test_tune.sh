#!/bin/sh
# hpfc-tune on logs of E1 (CVODE plant, 20 s): the gain it fits for the normal-force
# constraint is the contact stiffness (10 kN/m given: within 30%; measured 8.9 kN/m), it
# follows the stiffness (20 kN/m fits at least 1.3 times more; measured 12.8 kN/m: the
# fit underestimates stiff contacts, where one 20 ms period is a larger part of the
# contact's response), and the bound it prints is finite and positive; a log without the
# needed columns is refused with exit 2; it gives no verdict from nothing: a log without
# data rows is refused (exit 2), one with too few samples is "undetermined" (exit 1).
# Its "tracking" fit finds the plant's drive lag (servo_tau 10 ms given: within 1%, no
# transport delay, net delay under 0.1 ms: the ceiling wn_max = 5 rad/s binds, K_Tv 10 and
# K_Tp 25, with bias_accel 1 since they are stiffer than Table 2's) and a sluggish one (40 ms: within 1%, net delay 30 ms, so the 45-deg phase rule
# allows 0.547 / (2.058 x 0.040 s) = 6.65 rad/s, which --wn-max 20 lets through); a log
# without the qd_cmd columns has "tracking":null (docs/tracking.md). --drive gives the
# same fit from the columns t, qd and qd_cmd (or hpfc-run's v) alone, refuses a log
# without them (exit 2) and says null with exit 1 for a log too short to fit.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { echo "ok   $1"; pass=$((pass+1)); }
no() { echo "FAIL $1"; fail=$((fail+1)); }
scen=sim/scenarios/e1_circle_obstacle.ini
gz() { tr ',' '\n' < "$1" | sed -n '/"z":{/,/}/p' | sed -n 's/.*"gain_G":\(.*\)/\1/p' | head -1; }
"$build/hpfc-sim" "$scen" --plant cvode --duration 20 --quiet --log "$tmp/a.csv" > /dev/null
"$build/hpfc-sim" "$scen" --plant cvode --duration 20 --quiet --set target.k=20000 --log "$tmp/b.csv" > /dev/null
"$build/hpfc-tune" "$tmp/a.csv" > "$tmp/a.json" && "$build/hpfc-tune" "$tmp/b.csv" > "$tmp/b.json"
ga=$(gz "$tmp/a.json"); gb=$(gz "$tmp/b.json")
if awk -v a="$ga" 'BEGIN { exit !(a > 7000 && a < 13000) }'; then echo "ok   fitted normal stiffness $ga N/m (given 10000)"; pass=$((pass+1)); else echo "FAIL fitted $ga (given 10000)"; fail=$((fail+1)); fi
if awk -v a="$ga" -v b="$gb" 'BEGIN { r = b / a; exit !(r > 1.3 && r < 2.5) }'; then echo "ok   doubling the stiffness: $gb N/m"; pass=$((pass+1)); else echo "FAIL doubled stiffness fitted $gb (was $ga)"; fail=$((fail+1)); fi
um=$(tr ',' '\n' < "$tmp/a.json" | sed -n 's/^"u_plus_min":\(.*\)/\1/p')
if awk -v u="$um" 'BEGIN { exit !(u > 0 && u < 1e3) }'; then echo "ok   u_plus_min $um"; pass=$((pass+1)); else echo "FAIL u_plus_min '$um'"; fail=$((fail+1)); fi
printf 't,x\n0,1\n' > "$tmp/bad.csv"
"$build/hpfc-tune" "$tmp/bad.csv" > /dev/null 2>&1; rc=$?
[ "$rc" = 2 ] && { echo "ok   a foreign log is refused"; pass=$((pass+1)); } || { echo "FAIL foreign log: exit $rc"; fail=$((fail+1)); }
head -n 1 "$tmp/a.csv" > "$tmp/head.csv"
"$build/hpfc-tune" "$tmp/head.csv" > "$tmp/head.json" 2> "$tmp/head.err"; rc=$?
[ "$rc" = 2 ] && grep -q "no data rows" "$tmp/head.err" && [ ! -s "$tmp/head.json" ] \
  && ok "a header-only log: exit 2, $(cat "$tmp/head.err")" || no "header-only log: exit $rc, $(cat "$tmp/head.json" "$tmp/head.err")"
head -n 4 "$tmp/a.csv" > "$tmp/few.csv"
"$build/hpfc-tune" "$tmp/few.csv" > "$tmp/few.json" 2> /dev/null; rc=$?
[ "$rc" = 1 ] && grep -q '"verdict":"undetermined"' "$tmp/few.json" && grep -q '"u_plus_min":null' "$tmp/few.json" \
  && grep -q '"undetermined":\["z","a","b"\]' "$tmp/few.json" \
  && ok "three data rows: undetermined, exit 1" || no "three data rows: exit $rc, $(cat "$tmp/few.json")"
grep -q '"undetermined":\[\]' "$tmp/a.json" && ok "the 20 s log decides every constraint" || no "20 s log: $(cat "$tmp/a.json")"
jv() { tr ',' '\n' < "$1" | sed -n "s/^\"$2\":\(.*\)/\1/p" | head -1; }
"$build/hpfc-sim" "$scen" --plant ode --duration 10 --quiet --set plant.servo_tau=0.04 --log "$tmp/c.csv" > /dev/null
"$build/hpfc-tune" --wn-max 20 "$tmp/c.csv" > "$tmp/c.json" 2> /dev/null
ta=$(jv "$tmp/a.json" servo_tau); na=$(jv "$tmp/a.json" net_delay); ma=$(jv "$tmp/a.json" transport_periods)
kv=$(jv "$tmp/a.json" K_Tv); kp=$(jv "$tmp/a.json" K_Tp); ba=$(jv "$tmp/a.json" bias_accel)
awk -v t="$ta" -v d="$na" -v m="$ma" -v v="$kv" -v p="$kp" 'BEGIN { exit !(t > 0.0099 && t < 0.0101 && m == 0 && d > -1e-4 && d < 1e-4 && v > 9.99 && v < 10.01 && p > 24.9 && p < 25.1) }' \
  && [ "$ba" = 1 ] && ok "drive lag of the plant: tau $ta s, $ma periods, net delay $na s: K_Tv $kv, K_Tp $kp, bias_accel $ba" \
  || no "drive lag: tau '$ta', periods '$ma', net delay '$na', K_Tv '$kv', K_Tp '$kp', bias_accel '$ba'"
tc=$(jv "$tmp/c.json" servo_tau); nc=$(jv "$tmp/c.json" net_delay); wc=$(jv "$tmp/c.json" wn)
lc=$(jv "$tmp/c.json" limited_by)
awk -v t="$tc" -v d="$nc" -v w="$wc" 'BEGIN { exit !(t > 0.0396 && t < 0.0404 && d > 0.0296 && d < 0.0304 && w > 6.6 && w < 6.7) }' \
  && [ "$lc" = '"delay"' ] && ok "a 40 ms drive: tau $tc s, net delay $nc s, wn $wc rad/s limited by the delay" \
  || no "40 ms drive: tau '$tc', net '$nc', wn '$wc', limited by $lc"
head -n 200 "$tmp/a.csv" | sed "1s/qd_cmd/qdc/g" > "$tmp/nocmd.csv"
"$build/hpfc-tune" "$tmp/nocmd.csv" > "$tmp/nocmd.json" 2> /dev/null
grep -q '"tracking":null' "$tmp/nocmd.json" && ok "no qd_cmd columns: tracking null" || no "no qd_cmd columns: $(cat "$tmp/nocmd.json")"
"$build/hpfc-tune" --drive "$tmp/a.csv" > "$tmp/d.json"; rc=$?
td=$(jv "$tmp/d.json" servo_tau); kd=$(jv "$tmp/d.json" K_Tp)
[ "$rc" = 0 ] && [ "$td" = "$ta" ] && [ "$kd" = "$kp" ] && ok "--drive: the same fit (tau $td s, K_Tp $kd)" \
  || no "--drive: exit $rc, tau '$td' (full run '$ta'), K_Tp '$kd'"
awk -F, 'BEGIN { OFS = "," } { for (i = 1; i <= NF; ++i) if ($i ~ /^qd_cmd/) sub(/^qd_cmd/, "v", $i); print }' \
  "$tmp/a.csv" | head -n 1 > "$tmp/v.csv"; sed -n '2,$p' "$tmp/a.csv" >> "$tmp/v.csv"
"$build/hpfc-tune" --drive "$tmp/v.csv" > "$tmp/v.json"; rc=$?
[ "$rc" = 0 ] && [ "$(jv "$tmp/v.json" servo_tau)" = "$ta" ] && ok "--drive reads hpfc-run's v columns" || no "--drive with v columns: exit $rc, $(cat "$tmp/v.json")"
printf 't,x\n0,1\n' > "$tmp/bad.csv"
"$build/hpfc-tune" --drive "$tmp/bad.csv" > /dev/null 2> "$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q "needs the columns" "$tmp/err" && ok "--drive: a log without the columns, exit 2" || no "--drive without columns: exit $rc"
head -n 10 "$tmp/a.csv" > "$tmp/short.csv"
"$build/hpfc-tune" --drive "$tmp/short.csv" > "$tmp/s.json" 2> /dev/null; rc=$?
[ "$rc" = 1 ] && grep -q '"tracking":null' "$tmp/s.json" && ok "--drive: 9 rows, tracking null, exit 1" || no "--drive short: exit $rc, $(cat "$tmp/s.json")"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
