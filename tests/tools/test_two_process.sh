#!/bin/sh
# Plant and controller as two processes on loopback UDP (hpfc-plant serving the CVODE
# plant over RDT and HPJ, hpfc-run in the real-time loop), E1 shortened to 12 s:
#  - the metrics match the in-process hpfc-sim run within stated tolerances;
#  - with 5% sensor records lost, 2% duplicated and 2% reordered the run completes and
#    still matches;
#  - a 200 ms sensor dropout (twice the 100 ms age limit) ends in a controlled stop with
#    the reason "sensor data stale";
#  - killing the plant mid-run ends in a controlled stop (stale data);
#  - a second process on the host that sends the plant handshakes and answers any state
#    it gets with 1e300 rad/s (issue 12) gets no state, is counted as foreign, and the
#    run completes and still matches;
#  - a bias the controller did not ask for (--sensor-bias-at, as from a host spoofing
#    the controller's address) ends in a fast stop on a sensor fault;
#  - hpfc-run's two sockets are bound to 127.0.0.1;
#  - hpfc-run --log writes a header and one row per cycle, through the log ring;
#  - no run sends a non-finite command;
#  - hpfc-run's output is strict JSON, and a run whose output cannot be written
#    (/dev/full) ends with exit 2 and a message.
# Then hpfc-plant alone against tests/tools/hpj_peer.c processes (issue 12):
#  - a controller commanding 1e300 rad/s: refused and counted, the robot side stops
#    (reason 4, a limit) and goes on sending states, flagged stopped; the plant lives;
#  - a configured controller (--controller): it alone gets states, before any command;
#    another process is counted as foreign and gets none;
#  - a controller restarted (a new process, a new port) is foreign until a session end
#    (SIGHUP), then served; the plant says so on stderr;
#  - a plant whose state turns NaN (--plant-nan-at): reported on stderr, the states go
#    on flagged stopped with every joint in fault, exit status 4.
#  - hpfc-run given no counts per unit reads them from the plant's calibration page
#    (netftapi2.xml over HTTP) in every run above; with the plant at 2.5e6 counts per N
#    and 4e5 per N m stated per lbf and per lbf-in, hpfc-run says it took exactly that
#    scale from the page (a hard-coded 1e6 would read forces 2.5 times too small; E1's
#    figures alone would not show it: the controller closes its loop on the readings),
#    and E1 still matches;
#  - a peer written from published clients (tests/tools/netft_peer.py: ATI's demo's
#    netftapi2.xml and units, ros2_net_ft_driver's netftcalapi.xml) gets the same scale
#    from the page and forces that equal the counts over the plant's own scale.
# hpfc-tune --drive reads the nominal run's log (a lag between 5 ms and 0.2 s).
# Real time: about 80 s. Three free UDP ports and a TCP port on 127.0.0.1 only, picked at
# random.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"; kill $(jobs -p) 2>/dev/null' EXIT
scen=sim/scenarios/e1_circle_obstacle.ini
ok() { echo "ok   $1"; pass=$((pass+1)); }
no() { echo "FAIL $1"; fail=$((fail+1)); }
. "$(dirname "$0")/udp_ports.sh"
base=$(free_udp_base 4) || { echo "FAIL no four free UDP ports"; exit 1; }
SP=$base JP=$((base + 1)) CP=$((base + 2)) HP=$((base + 3))
P="--sensor-port $SP --joint-port $JP --http $HP"
R="--sensor 127.0.0.1:$SP --joints 127.0.0.1:$JP --sensor-http $HP"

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

run_pair nominal "" "--log $tmp/nominal.csv"
[ "$(cat "$tmp/nominal.rc")" = 0 ] && ok "nominal: completed" || no "nominal: exit $(cat "$tmp/nominal.rc"): $(cat "$tmp/nominal.err")"
# the log leaves the loop's thread through the ring: a header and a row per cycle
rows=$(($(wc -l < "$tmp/nominal.csv") - 1)); cyc=$(field "$tmp/nominal.json" cycles)
head -1 "$tmp/nominal.csv" | grep -q '^t,q0,q1,.*,status,reason,guard_flags,mode,sup_index,sup_scale,sup_events$' && [ "$rows" = "$cyc" ] \
  && [ "$(field "$tmp/nominal.json" log_dropped)" = 0 ] \
  && ok "nominal: --log has the header and $rows rows, one per cycle, none dropped" \
  || no "nominal: --log: $rows rows for $cyc cycles, dropped $(field "$tmp/nominal.json" log_dropped)"
compare nominal
# a robot's own log serves hpfc-tune --drive (docs/tracking.md): over real time and UDP the
# fitted lag is longer than the plant's 10 ms (2026-12-25: 43 ms), so only its range is
# held here, 5 ms to 0.2 s, with a proposal of positive gains
"$build/hpfc-tune" --drive "$tmp/nominal.csv" > "$tmp/drive.json" 2> "$tmp/drive.err"
dt=$(field "$tmp/drive.json" servo_tau); dk=$(field "$tmp/drive.json" K_Tp)
awk -v t="$dt" -v k="$dk" 'BEGIN { exit !(t > 0.005 && t < 0.2 && k > 0) }' \
  && ok "nominal: hpfc-tune --drive on hpfc-run's log: servo_tau $dt s, K_Tp $dk" \
  || no "nominal: hpfc-tune --drive: $(cat "$tmp/drive.json" "$tmp/drive.err")"

# Any arm from its URDF, end to end: the robot side serves the iiwa of the file, the
# controller runs it from the same file (the home it finds in front of the arm)
U=tests/data/urdf/iiwa14.urdf
"$build/hpfc-sim" "$scen" --robot $U --plant cvode --duration 12 --quiet > "$tmp/uref.json" 2>/dev/null ||
  no "iiwa14.urdf: in-process reference run"
cp "$tmp/ref.json" "$tmp/ref.sawyer.json"; cp "$tmp/uref.json" "$tmp/ref.json"
run_pair urdf "--robot $U" "--robot $U"
[ "$(cat "$tmp/urdf.rc")" = 0 ] && grep -q "arm iiwa14: home" "$tmp/urdf.err" &&
  ok "iiwa14.urdf on both sides: completed, the home it found said" ||
  no "iiwa14.urdf: exit $(cat "$tmp/urdf.rc"): $(cat "$tmp/urdf.err")"
compare urdf
cp "$tmp/ref.sawyer.json" "$tmp/ref.json"
[ "$(field "$tmp/nominal.json" nonfinite_cmds)" = 0 ] && ok "nominal: no non-finite command" || no "nominal: non-finite commands"
/usr/bin/python3 -c 'import json, sys
def no_constant(c): raise ValueError(c)
json.load(open(sys.argv[1], encoding="utf-8"), parse_constant=no_constant)' "$tmp/nominal.json" 2> "$tmp/py.err" \
  && ok "nominal: strict JSON" || no "nominal: not JSON: $(tail -1 "$tmp/py.err")"
echo "     nominal wake-up latency: $(tr ',' ' ' < "$tmp/nominal.json" | grep -o '"wake_latency":{[^}]*}')"

grep -q "sensor scale from the sensor's page http://127.0.0.1:$HP/netftapi2.xml: .* = 1000000 counts per N, 1000000 counts per N m" \
  "$tmp/nominal.err" && ok "nominal: hpfc-run took its scale from the plant's page and said so" \
  || no "nominal: scale line: $(grep 'sensor scale' "$tmp/nominal.err")"

# the page at a scale no constant would guess, in other units than N and N m
run_pair page "--cpf 2.5e6 --cpt 4e5 --sensor-units lbf,lbf-in" ""
[ "$(cat "$tmp/page.rc")" = 0 ] && grep -q "cfgcpf 11120554 per lbf, cfgcpt 45193.93[0-9]* per lbfin = 2500000 counts per N, 400000 counts per N m" "$tmp/page.err" \
  && ok "page at 2.5e6, 4e5 per lbf, lbf-in: completed, $(grep -o 'cfgcpf.*N m' "$tmp/page.err")" \
  || no "page: exit $(cat "$tmp/page.rc"): $(cat "$tmp/page.err")"
compare page
# a third-party client of the page and the stream (ATI's demo's reading, then
# ros2_net_ft_driver's), against the plant at rest
for style in ati ros2; do
  units=lbf,lbfin; [ $style = ros2 ] && units=N,Nm
  "$build/hpfc-plant" "$scen" --plant cvode --duration 3 --quiet $P --cpf 2.5e6 --cpt 4e5 --sensor-units $units \
    > /dev/null 2>&1 &
  ppid=$!
  sleep 0.3
  /usr/bin/python3 tests/tools/netft_peer.py 127.0.0.1 $HP $SP $style 200 > "$tmp/peer.$style" 2> "$tmp/peer.$style.err"
  prc=$?
  kill $ppid 2>/dev/null; wait $ppid 2>/dev/null
  # the peer's Fz against the counts over the plant's own 2.5e6
  bad=$(awk 'NR == 1 { cpf = $2; cpt = $3; next } { d = $5 - $9 / 2.5e6; if (d < 0) d = -d; if (d > 1e-9 || $2 != 0) b++ }
             END { if (cpf < 2.5e6 * (1 - 1e-12) || cpf > 2.5e6 * (1 + 1e-12) || cpt < 4e5 * (1 - 1e-12) || cpt > 4e5 * (1 + 1e-12)) b += 1000;
                   print b + 0 }' "$tmp/peer.$style")
  [ $prc = 0 ] && [ "$bad" = 0 ] && [ "$(wc -l < "$tmp/peer.$style")" = 201 ] \
    && ok "peer ($style): $(head -1 "$tmp/peer.$style"), 200 records whose Fz is the counts over 2.5e6 within 1e-9 N" \
    || no "peer ($style): exit $prc, $bad bad: $(head -2 "$tmp/peer.$style") $(cat "$tmp/peer.$style.err")"
done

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

# a bias nobody asked for (issue 12): at the plant's 4 s the sensor re-zeroes as if a host
# spoofing the controller's address had sent it 0x0042, in contact at about 15 N; the
# RDT client sees the zeroing it did not request and the loop takes its fast stop
run_pair bias "--sensor-bias-at 4" ""
tsb=$(field "$tmp/bias.json" t_stop_begin)
[ "$(cat "$tmp/bias.rc")" = 1 ] && grep -q "sensor reports a fault" "$tmp/bias.err" \
  && [ "$(field "$tmp/bias.json" unrequested_bias)" = 1 ] && [ "$(field "$tmp/bias.json" fast_stop)" = 1 ] \
  && awk -v a="$tsb" 'BEGIN { exit !(a > 3.4 && a < 4.0) }' \
  && ok "spoofed bias: fast stop on a sensor fault at $tsb s, unrequested_bias 1" \
  || no "spoofed bias: exit $(cat "$tmp/bias.rc"): $(cat "$tmp/bias.err") $(field "$tmp/bias.json" unrequested_bias)"
[ "$(field "$tmp/bias.plant" sensor_biases)" = 1 ] && [ "$(field "$tmp/bias.json" nonfinite_cmds)" = 0 ] \
  && ok "spoofed bias: the sensor biased once, no non-finite command" || no "spoofed bias: $(cat "$tmp/bias.plant")"

# hpfc-run's sockets: bound to 127.0.0.1 when both peers are on loopback (issue 12), as
# /proc/net/udp shows them (local address 0100007F)
udp_locals() { # pid: the local address:port (hex) of each of its UDP sockets
  for fd in /proc/$1/fd/*; do
    l=$(readlink "$fd" 2>/dev/null) || continue
    case $l in socket:*) ino=${l#socket:[}; ino=${ino%]}
      awk -v i="$ino" '$10 == i { print $2 }' /proc/net/udp;; esac
  done
}
"$build/hpfc-plant" "$scen" --plant cvode --duration 4 --quiet $P > /dev/null 2>&1 &
ppid=$!
sleep 0.3
"$build/hpfc-run" "$scen" --duration 2 $R > /dev/null 2>&1 &
rpid=$!
sleep 1
locs=$(udp_locals $rpid | tr '\n' ' ')
wait $rpid; kill $ppid 2>/dev/null; wait $ppid 2>/dev/null
n=$(echo $locs | wc -w); nl=$(echo $locs | tr ' ' '\n' | grep -c '^0100007F:')
[ "$n" = 2 ] && [ "$nl" = 2 ] && ok "hpfc-run: both sockets bound to 127.0.0.1 ($locs)" \
  || no "hpfc-run: sockets $locs"

# a hijack attempt: from 2 s to 7 s of the run a second controller (tests/tools/hpj_peer.c)
# makes itself known every 10 ms and would answer each state with 1e300 rad/s on joint 1
"$build/hpfc-plant" "$scen" --plant cvode --duration 16 --quiet $P > "$tmp/hijack.plant" 2> "$tmp/hijack.perr" &
ppid=$!
sleep 0.3
( sleep 2; "$build/tests/hpj-peer" --robot 127.0.0.1:$JP --answer 1 --v 1e300 --duration 5 --hello-ms 10 \
    > "$tmp/hijack.peer" ) &
"$build/hpfc-run" "$scen" --duration 12 $R > "$tmp/hijack.json" 2> "$tmp/hijack.err"; rc=$?
kill $ppid 2>/dev/null; wait $ppid 2>/dev/null
[ "$rc" = 0 ] && ok "hijack: completed" || no "hijack: exit $rc: $(cat "$tmp/hijack.err")"
compare hijack
fo=$(field "$tmp/hijack.plant" foreign); got=$(field "$tmp/hijack.peer" states)
[ "${fo:-0}" -gt 100 ] && [ "$got" = 0 ] && [ "$(field "$tmp/hijack.plant" over_limit)" = 0 ] \
  && ok "hijack: $fo datagrams of the second process dropped as foreign, $got states to it" \
  || no "hijack: foreign ${fo:-?}, states to the second process ${got:-?}: $(cat "$tmp/hijack.plant" "$tmp/hijack.peer")"
grep -q "dropping datagrams from 127.0.0.1:$(field "$tmp/hijack.peer" local_port), not the controller" "$tmp/hijack.perr" \
  && ok "hijack: the plant names the foreign sender on stderr" || no "hijack: plant stderr: $(cat "$tmp/hijack.perr")"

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

# hpfc-plant against a second controller and extreme commands (issue 12), without
# hpfc-run: tests/tools/hpj_peer.c processes on loopback
peer="$build/tests/hpj-peer"
plant() { # name duration extra-args...: the plant in the background, $ppid
  n=$1 d=$2; shift 2
  "$build/hpfc-plant" --plant cvode --duration "$d" $P "$@" > "$tmp/$n.json" 2> "$tmp/$n.err" &
  ppid=$!
  sleep 0.3
}
finish() { # name: waits for the plant, its exit status into $tmp/name.rc
  wait $ppid; echo $? > "$tmp/$1.rc"
}

# 1e300 rad/s on joint 1 from the only controller
plant limit 2
"$peer" --robot 127.0.0.1:$JP --answer 1 --v 1e300 --duration 1.5 > "$tmp/limit.peer"
finish limit
st=$(field "$tmp/limit.peer" states); sst=$(field "$tmp/limit.peer" stopped_states)
[ "$(cat "$tmp/limit.rc")" = 0 ] && [ "$(field "$tmp/limit.json" plant_failed)" = 0 ] \
  && [ "$(field "$tmp/limit.json" over_limit)" -gt 0 ] && [ "$(field "$tmp/limit.json" commands_accepted)" = 0 ] \
  && [ "$(field "$tmp/limit.json" stop_reason)" = 4 ] \
  && ok "1e300 rad/s: refused ($(field "$tmp/limit.json" over_limit) commands), the robot side stopped for a limit" \
  || no "1e300 rad/s: exit $(cat "$tmp/limit.rc"): $(cat "$tmp/limit.json" "$tmp/limit.err")"
# 1.5 s at 4 ms is 375 cycles: the states never stopped coming
[ "${st:-0}" -gt 300 ] && [ "$((st - sst))" -le 1 ] \
  && ok "1e300 rad/s: $st states to the controller, all but the first $((st - sst)) flagged stopped" \
  || no "1e300 rad/s: $st states, $sst stopped: $(cat "$tmp/limit.peer")"
grep -q "command refused, joint 1 at 1e+300 beyond the arm's limits" "$tmp/limit.err" \
  && ok "1e300 rad/s: said on stderr" || no "1e300 rad/s: stderr $(cat "$tmp/limit.err")"

# a configured controller, from port CP; another process from any port
plant conf 2 --controller 127.0.0.1:$CP --quiet
"$peer" --robot 127.0.0.1:$JP --duration 1.2 --hello-ms 50 > "$tmp/conf.other" &
opid=$!
"$peer" --robot 127.0.0.1:$JP --local-port $CP --answer 1 --v 0.01 --duration 1.2 --hello-ms 1000000 \
    > "$tmp/conf.peer"
wait $opid
finish conf
[ "$(field "$tmp/conf.peer" states)" -gt 200 ] && [ "$(field "$tmp/conf.other" states)" = 0 ] \
  && [ "$(field "$tmp/conf.json" foreign)" -gt 10 ] && [ "$(field "$tmp/conf.json" controller)" = "127.0.0.1:$CP" ] \
  && ok "--controller: $(field "$tmp/conf.peer" states) states to it, 0 to the other process ($(field "$tmp/conf.json" foreign) foreign)" \
  || no "--controller: $(cat "$tmp/conf.peer" "$tmp/conf.other" "$tmp/conf.json")"

# the controller restarts: the new process is foreign until SIGHUP ends the session
plant restart 4
"$peer" --robot 127.0.0.1:$JP --answer 1 --v 0.01 --duration 0.5 > "$tmp/restart.a"
"$peer" --robot 127.0.0.1:$JP --answer 1 --v 0.01 --duration 0.5 > "$tmp/restart.b"
kill -HUP $ppid
"$peer" --robot 127.0.0.1:$JP --answer 1 --v 0.01 --duration 0.5 > "$tmp/restart.c"
finish restart
[ "$(field "$tmp/restart.a" states)" -gt 50 ] && [ "$(field "$tmp/restart.b" states)" = 0 ] \
  && [ "$(field "$tmp/restart.c" states)" -gt 50 ] && [ "$(field "$tmp/restart.json" foreign)" -gt 0 ] \
  && ok "restarted controller: foreign ($(field "$tmp/restart.b" states) states), served after SIGHUP ($(field "$tmp/restart.c" states) states)" \
  || no "restarted controller: $(cat "$tmp/restart.a" "$tmp/restart.b" "$tmp/restart.c" "$tmp/restart.json")"
grep -q "dropping datagrams from 127.0.0.1:$(field "$tmp/restart.b" local_port), not the controller 127.0.0.1:$(field "$tmp/restart.a" local_port).*SIGHUP" "$tmp/restart.err" \
  && grep -q "session ended (SIGHUP)" "$tmp/restart.err" && [ "$(grep -c 'dropping datagrams' "$tmp/restart.err")" = 1 ] \
  && grep -q "controller 127.0.0.1:$(field "$tmp/restart.c" local_port) " "$tmp/restart.err" \
  && ok "restarted controller: the plant names the foreign sender, the session end and the new controller" \
  || no "restarted controller: stderr $(cat "$tmp/restart.err")"

# the plant's state turns NaN at 0.5 s
plant nan 1.5 --plant-nan-at 0.5 --quiet
"$peer" --robot 127.0.0.1:$JP --answer 1 --v 0.01 --duration 1.2 > "$tmp/nan.peer"
finish nan
fs=$(field "$tmp/nan.peer" fault_states)
[ "$(cat "$tmp/nan.rc")" = 4 ] && [ "$(field "$tmp/nan.json" plant_failed)" = 1 ] && [ "${fs:-0}" -gt 100 ] \
  && [ "$(field "$tmp/nan.peer" stopped_states)" -ge "$fs" ] && [ "$(field "$tmp/nan.json" stop_reason)" = 3 ] \
  && grep -q "plant failed at 0.500 s: its state is not finite" "$tmp/nan.err" \
  && ok "NaN state: exit 4, said on stderr, $fs states after it flagged stopped with every joint in fault" \
  || no "NaN state: exit $(cat "$tmp/nan.rc"): $(cat "$tmp/nan.json" "$tmp/nan.err" "$tmp/nan.peer")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
