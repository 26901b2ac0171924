#!/bin/sh
# hpfc-plant's robot side against hostile and extreme controllers (issue 12), each a
# tests/tools/hpj_peer.c process on loopback, the CVODE plant:
#  - a controller commanding 1e300 rad/s: refused and counted, the robot side stops
#    (reason 4, a limit) and goes on sending states, flagged stopped; the plant lives;
#  - a configured controller (--controller): it alone gets states, before any command;
#    another process is counted as foreign and gets none;
#  - a controller restarted (a new process, a new port) is foreign until a session end
#    (SIGHUP), then served; the plant says so on stderr;
#  - a plant whose state turns NaN (--plant-nan-at): reported on stderr, the states go
#    on flagged stopped with every joint in fault, exit status 4.
# Real time: about 12 s. 30 free UDP ports on 127.0.0.1 only, picked at random.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"; kill $(jobs -p) 2>/dev/null' EXIT
ok() { echo "ok   $1"; pass=$((pass+1)); }
no() { echo "FAIL $1"; fail=$((fail+1)); }
. "$(dirname "$0")/udp_ports.sh"
B=$(free_udp_base 30) || { echo "FAIL no 30 free UDP ports"; exit 1; }
peer="$build/tests/hpj-peer"

field() { # file key: a flat JSON key's value
  tr ',{}' '\n\n\n' < "$1" | sed -n "s/^\"$2\":\"\{0,1\}\([^\"]*\)\"\{0,1\}\$/\1/p" | head -1
}
plant() { # name duration joint-port extra-args...: the plant in the background, $ppid
  n=$1 d=$2 jp=$3; shift 3
  "$build/hpfc-plant" --plant cvode --duration "$d" --sensor-port $((jp + 15)) --joint-port "$jp" "$@" \
      > "$tmp/$n.json" 2> "$tmp/$n.err" &
  ppid=$!
  sleep 0.3
}
finish() { # name: waits for the plant, its exit status into $tmp/name.rc
  wait $ppid; echo $? > "$tmp/$1.rc"
}

# 1e300 rad/s on joint 1 from the only controller
plant limit 2 $B
"$peer" --robot 127.0.0.1:$B --answer 1 --v 1e300 --duration 1.5 > "$tmp/limit.peer"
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

# a configured controller, from port B + 1; another process from any port
plant conf 2 $((B + 2)) --controller 127.0.0.1:$((B + 1)) --quiet
"$peer" --robot 127.0.0.1:$((B + 2)) --duration 1.2 --hello-ms 50 > "$tmp/conf.other" &
opid=$!
"$peer" --robot 127.0.0.1:$((B + 2)) --local-port $((B + 1)) --answer 1 --v 0.01 --duration 1.2 --hello-ms 1000000 \
    > "$tmp/conf.peer"
wait $opid
finish conf
[ "$(field "$tmp/conf.peer" states)" -gt 200 ] && [ "$(field "$tmp/conf.other" states)" = 0 ] \
  && [ "$(field "$tmp/conf.json" foreign)" -gt 10 ] && [ "$(field "$tmp/conf.json" controller)" = "127.0.0.1:$((B + 1))" ] \
  && ok "--controller: $(field "$tmp/conf.peer" states) states to it, 0 to the other process ($(field "$tmp/conf.json" foreign) foreign)" \
  || no "--controller: $(cat "$tmp/conf.peer" "$tmp/conf.other" "$tmp/conf.json")"

# the controller restarts: the new process is foreign until SIGHUP ends the session
plant restart 4 $((B + 3))
"$peer" --robot 127.0.0.1:$((B + 3)) --answer 1 --v 0.01 --duration 0.5 > "$tmp/restart.a"
"$peer" --robot 127.0.0.1:$((B + 3)) --answer 1 --v 0.01 --duration 0.5 > "$tmp/restart.b"
kill -HUP $ppid
"$peer" --robot 127.0.0.1:$((B + 3)) --answer 1 --v 0.01 --duration 0.5 > "$tmp/restart.c"
finish restart
[ "$(field "$tmp/restart.a" states)" -gt 50 ] && [ "$(field "$tmp/restart.b" states)" = 0 ] \
  && [ "$(field "$tmp/restart.c" states)" -gt 50 ] && [ "$(field "$tmp/restart.json" foreign)" -gt 0 ] \
  && ok "restarted controller: foreign ($(field "$tmp/restart.b" states) states), served after SIGHUP ($(field "$tmp/restart.c" states) states)" \
  || no "restarted controller: $(cat "$tmp/restart.a" "$tmp/restart.b" "$tmp/restart.c" "$tmp/restart.json")"
grep -q "dropping datagrams from 127.0.0.1:$(field "$tmp/restart.b" local_port), not the controller 127.0.0.1:$(field "$tmp/restart.a" local_port).*SIGHUP" "$tmp/restart.err" \
  && grep -q "session ended (SIGHUP)" "$tmp/restart.err" \
  && grep -q "controller 127.0.0.1:$(field "$tmp/restart.c" local_port) " "$tmp/restart.err" \
  && ok "restarted controller: the plant names the foreign sender, the session end and the new controller" \
  || no "restarted controller: stderr $(cat "$tmp/restart.err")"

# the plant's state turns NaN at 0.5 s
plant nan 1.5 $((B + 4)) --plant-nan-at 0.5 --quiet
"$peer" --robot 127.0.0.1:$((B + 4)) --answer 1 --v 0.01 --duration 1.2 > "$tmp/nan.peer"
finish nan
fs=$(field "$tmp/nan.peer" fault_states)
[ "$(cat "$tmp/nan.rc")" = 4 ] && [ "$(field "$tmp/nan.json" plant_failed)" = 1 ] && [ "${fs:-0}" -gt 100 ] \
  && [ "$(field "$tmp/nan.peer" stopped_states)" -ge "$fs" ] && [ "$(field "$tmp/nan.json" stop_reason)" = 3 ] \
  && grep -q "plant failed at 0.500 s: its state is not finite" "$tmp/nan.err" \
  && ok "NaN state: exit 4, said on stderr, $fs states after it flagged stopped with every joint in fault" \
  || no "NaN state: exit $(cat "$tmp/nan.rc"): $(cat "$tmp/nan.json" "$tmp/nan.err" "$tmp/nan.peer")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
