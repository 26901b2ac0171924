#!/bin/sh
# hpfc-tune on logs of E1 (CVODE plant, 20 s): the gain it fits for the normal-force
# constraint is the contact stiffness (10 kN/m given: within 30%; measured 8.9 kN/m), it
# follows the stiffness (20 kN/m fits at least 1.3 times more; measured 12.8 kN/m: the
# fit underestimates stiff contacts, where one 20 ms period is a larger part of the
# contact's response), and the bound it prints is finite and positive; a log without the
# needed columns is refused with exit 2; it gives no verdict from nothing: a log without
# data rows is refused (exit 2), one with too few samples is "undetermined" (exit 1).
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
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
