#!/bin/sh
# Plant and controller as two processes on loopback UDP (hpfc-plant serving the CVODE
# plant over RDT and HPJ, hpfc-run in the real-time loop), E1 shortened to 12 s:
#  - the metrics match the in-process hpfc-sim run within stated tolerances;
#  - with 5% sensor records lost, 2% duplicated and 2% reordered the run completes and
#    still matches;
#  - a 200 ms sensor dropout (twice the 100 ms age limit) ends in a controlled stop with
#    the reason "sensor data stale";
#  - killing the plant mid-run ends in a controlled stop (stale data);
#  - no run sends a non-finite command;
#  - hpfc-run's output is strict JSON, and a run whose output cannot be written
#    (/dev/full) ends with exit 2 and a message.
# Real time: about a minute. Two free UDP ports on 127.0.0.1 only, picked at random.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"; kill $(jobs -p) 2>/dev/null' EXIT
scen=sim/scenarios/e1_circle_obstacle.ini
ok() { echo "ok   $1"; pass=$((pass+1)); }
no() { echo "FAIL $1"; fail=$((fail+1)); }
. "$(dirname "$0")/udp_ports.sh"
base=$(free_udp_base 2) || { echo "FAIL no two free UDP ports"; exit 1; }
SP=$base JP=$((base + 1))
P="--sensor-port $SP --joint-port $JP"
R="--sensor 127.0.0.1:$SP --robot 127.0.0.1:$JP"

field() { # file path.to.key  (JSON read with a tiny awk: flat keys are unique here)
  tr ',{}' '\n\n\n' < "$1" | sed -n "s/^\"$2\":\"\{0,1\}\([^\"]*\)\"\{0,1\}\$/\1/p" | head -1
}
near() { # a b abs_tol rel_tol
  awk -v a="$1" -v b="$2" -v at="$3" -v rt="$4" 'BEGIN { d = a - b; if (d < 0) d = -d;
    m = (b < 0 ? -b : b); exit !(d <= at + rt * m) }'
}

"$build/hpfc-sim" "$scen" --plant cvode --duration 12 --quiet > "$tmp/ref.json" || no "in-process reference run"

run_pair() { # name plant-extra-args run-extra-args
  "$build/hpfc-plant" "$scen" --plant cvode --duration 16 --quiet $P $2 > "$tmp/$1.plant" 2>&1 &
  ppid=$!
  sleep 0.3
  "$build/hpfc-run" "$scen" --duration 12 $R $3 > "$tmp/$1.json" 2> "$tmp/$1.err"
  echo $? > "$tmp/$1.rc"
  kill $ppid 2>/dev/null; wait $ppid 2>/dev/null
}

compare() { # name
  for k in E_eq_z:0.15:0.3 E_eq_ab:1.0:0.3 max_F_xy:2.0:0.1 TEC:0:0.25 MCA:0:0.15 ERT:1.5:0.5; do
    key=${k%%:*}; rest=${k#*:}; at=${rest%%:*}; rt=${rest#*:}
    a=$(field "$tmp/$1.json" "$key"); b=$(field "$tmp/ref.json" "$key")
    if [ -n "$a" ] && [ -n "$b" ] && near "$a" "$b" "$at" "$rt"; then ok "$1: $key $a vs in-process $b (tol $at + $rt rel)"
    else no "$1: $key $a vs in-process $b (tol $at + $rt rel)"; fi
  done
}

run_pair nominal "" ""
[ "$(cat "$tmp/nominal.rc")" = 0 ] && ok "nominal: completed" || no "nominal: exit $(cat "$tmp/nominal.rc"): $(cat "$tmp/nominal.err")"
compare nominal
[ "$(field "$tmp/nominal.json" nonfinite_cmds)" = 0 ] && ok "nominal: no non-finite command" || no "nominal: non-finite commands"
/usr/bin/python3 -c 'import json, sys
def no_constant(c): raise ValueError(c)
json.load(open(sys.argv[1], encoding="utf-8"), parse_constant=no_constant)' "$tmp/nominal.json" 2> "$tmp/py.err" \
  && ok "nominal: strict JSON" || no "nominal: not JSON: $(tail -1 "$tmp/py.err")"
echo "     nominal wake-up latency: $(tr ',' ' ' < "$tmp/nominal.json" | grep -o '"wake_latency":{[^}]*}')"

run_pair lossy "--sensor-drop 50 --sensor-dup 20 --sensor-reorder 20" ""
[ "$(cat "$tmp/lossy.rc")" = 0 ] && ok "lossy: completed" || no "lossy: exit $(cat "$tmp/lossy.rc"): $(cat "$tmp/lossy.err")"
lost=$(field "$tmp/lossy.json" wrench_lost); dupold=$(field "$tmp/lossy.json" wrench_dup_or_old)
[ "${lost:-0}" -gt 100 ] && [ "${dupold:-0}" -gt 50 ] && ok "lossy: the port counted $lost lost and $dupold duplicate/old records" || no "lossy: loss not counted ($lost, $dupold)"
compare lossy

run_pair dropout "--sensor-dropout 5,0.2" ""
[ "$(cat "$tmp/dropout.rc")" = 1 ] && grep -q "sensor data stale" "$tmp/dropout.err" && ok "dropout: controlled stop, $(cat "$tmp/dropout.err")" || no "dropout: $(cat "$tmp/dropout.err")"
[ "$(field "$tmp/dropout.json" nonfinite_cmds)" = 0 ] && ok "dropout: no non-finite command" || no "dropout: non-finite commands"
tsb=$(field "$tmp/dropout.json" t_stop_begin); te=$(field "$tmp/dropout.json" t_end)
awk -v a="$tsb" -v b="$te" 'BEGIN { exit !(a > 4.4 && a < 5.4 && b - a <= 0.35) }' && ok "dropout: stop at $tsb s, at rest at $te s (ramp <= 0.3 s + a period)" || no "dropout: stop at $tsb, rest at $te"

# (the plant started about 0.3 s before the loop: its 5 s is the loop's 4.7 s, then 0.1 s of age)
# pull the plug: kill the plant at 5 s
"$build/hpfc-plant" "$scen" --plant cvode --duration 30 --quiet $P > /dev/null 2>&1 &
ppid=$!
sleep 0.3
( sleep 5; kill -9 $ppid ) &
"$build/hpfc-run" "$scen" --duration 12 $R > "$tmp/kill.json" 2> "$tmp/kill.err"; rc=$?
[ "$rc" = 1 ] && grep -qE "data stale" "$tmp/kill.err" && ok "plant killed: controlled stop, $(cat "$tmp/kill.err")" || no "plant killed: exit $rc: $(cat "$tmp/kill.err")"
[ "$(field "$tmp/kill.json" nonfinite_cmds)" = 0 ] && ok "plant killed: no non-finite command" || no "plant killed: non-finite commands"

"$build/hpfc-plant" "$scen" --plant cvode --duration 4 --quiet $P > /dev/null 2>&1 &
ppid=$!
sleep 0.3
"$build/hpfc-run" "$scen" --duration 1 $R > /dev/full 2> "$tmp/full.err"; rc=$?
kill $ppid 2>/dev/null; wait $ppid 2>/dev/null
[ "$rc" = 2 ] && grep -q "standard output: write error" "$tmp/full.err" \
  && ok "stdout on a full disk: exit 2, $(grep 'write error' "$tmp/full.err")" || no "stdout to /dev/full: exit $rc: $(cat "$tmp/full.err")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
