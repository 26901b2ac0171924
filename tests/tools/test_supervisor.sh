#!/bin/sh
# The contact supervisor in closed loop (docs/supervisor.md): E1 on parts 10 and 100
# times stiffer than the scenario's 10 kN/m, both plants, supervisor on and off, and on
# the scenario's own part. Bounds (measured 2026-12-25 in brackets, ODE / CVODE):
#   100 kN/m, off: it chatters: E_eq_z >= 2 N [2.41 / 2.78], max_dFz_after >= 7 N
#     [8.74 / 8.17]; the supervisor as an observer only (its floor at 1, no stop) leaves
#     every figure as it was and reads its index above 1 N to the end (last >= 45 s
#     [49.98 / 49.98]).
#   100 kN/m, on: it settles: completed, no contact loss (losses_detected = 0,
#     contact_losses = 0), the index judged above 1 N for the last time by 5 s
#     [2.60 / 2.08], the gain never below its floor (scale >= 0.25 [0.25 / 0.25]),
#     E_eq_z at most half the run without it [1.09 / 0.88], max_dFz_after <= 6 N
#     [4.27 / 2.21].
#   1 MN/m, off: the force stop ends it (safety_stop [at 2.52 / 1.70 s]); on: the
#     supervisor stops first, controller_fault with HPFC_E_OSCILLATION's text, by 1.0 s
#     [0.40 / 0.80].
#   10 kN/m (the scenario), on: no decision, the largest judged index <= 0.8 N
#     [0.61 / 0.62], and every other figure identical to the run without it.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sim=$build/hpfc-sim
py=/usr/bin/python3
ok() { echo "ok   $1"; pass=$((pass+1)); }
ko() { echo "FAIL $1"; fail=$((fail+1)); }
e1=sim/scenarios/e1_circle_obstacle.ini
on="--set controller.sup_enable=1"
observer="$on --set controller.sup_scale_min=1 --set controller.sup_t_stop=1e9 --set controller.sup_stop_index=0"

# check NAME JSON PYTHON-EXPRESSION [JSON2]: the expression over d (and e) must hold
check() {
  name=$1; a=$2; expr=$3; b=${4:-$2}
  if $py - "$a" "$b" "$expr" > "$tmp/why" 2>&1 <<'PYEOF'
import json, sys
d = json.loads(open(sys.argv[1]).readline())
e = json.loads(open(sys.argv[2]).readline())
same = lambda: [k for k in d if not k.startswith("sup_") and k not in ("wall_seconds", "realtime_factor") and d[k] != e.get(k)]
ok = eval(sys.argv[3])
if not ok:
    print({k: d.get(k) for k in ("why", "E_eq_z", "max_dFz_after", "losses_detected", "contact_losses", "sim_seconds", "sup_lowered", "sup_raised", "sup_min_scale", "sup_max_index", "sup_t_last_over")}, same())
sys.exit(0 if ok else 1)
PYEOF
  then ok "$name"; else ko "$name: $(cat "$tmp/why")"; fi
}

for p in ode cvode; do
  "$sim" $e1 --plant $p --quiet --set target.k=100000 > "$tmp/off_$p.json" &
  "$sim" $e1 --plant $p --quiet --set target.k=100000 $on > "$tmp/on_$p.json"
  wait
  "$sim" $e1 --plant $p --quiet --set target.k=100000 $observer > "$tmp/obs_$p.json" &
  "$sim" $e1 --plant $p --quiet --set target.k=1000000 > "$tmp/moff_$p.json" 2>/dev/null
  "$sim" $e1 --plant $p --quiet --set target.k=1000000 $on > "$tmp/mon_$p.json" 2>/dev/null
  wait
  "$sim" $e1 --plant $p --quiet > "$tmp/soff_$p.json" &
  "$sim" $e1 --plant $p --quiet $on > "$tmp/son_$p.json"
  wait
  check "$p 100 kN/m off chatters" "$tmp/off_$p.json" \
    'd["why"] == "completed" and d["E_eq_z"] >= 2.0 and d["max_dFz_after"] >= 7.0'
  check "$p 100 kN/m observer: same run, index above 1 N to the end" "$tmp/obs_$p.json" \
    'not same() and d["sup_lowered"] == 0 and d["sup_t_last_over"] >= 45.0' "$tmp/off_$p.json"
  check "$p 100 kN/m on settles" "$tmp/on_$p.json" \
    'd["why"] == "completed" and d["losses_detected"] == 0 and d["contact_losses"] == 0 and 0 <= d["sup_t_last_over"] <= 5.0 and d["sup_lowered"] >= 1 and d["sup_min_scale"] >= 0.25 and d["max_dFz_after"] <= 6.0 and d["E_eq_z"] <= 0.5 * e["E_eq_z"]' "$tmp/off_$p.json"
  check "$p 1 MN/m off: the force stop" "$tmp/moff_$p.json" 'd["status"] == "safety_stop"'
  check "$p 1 MN/m on: HPFC_E_OSCILLATION by 1 s" "$tmp/mon_$p.json" \
    'd["status"] == "controller_fault" and d["controller_status"].startswith("contact oscillation the supervisor cannot settle") and d["sim_seconds"] <= 1.0'
  check "$p 10 kN/m on: no decision, nothing moved" "$tmp/son_$p.json" \
    'not same() and d["sup_lowered"] == 0 and d["sup_raised"] == 0 and 0 < d["sup_max_index"] <= 0.8' "$tmp/soff_$p.json"
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
