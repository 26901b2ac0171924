#!/bin/sh
# The level-2 gains hpfc-tune proposes for the simulated loop meet issue 17's tracking
# target on E1 at the paper's Ts with every commutation variant on both plants
# (docs/tracking.md): the proposal is read from hpfc-tune on a 20 s log, then a grid of
# tools/sweep runs E1 with it (10 variants x 2 plants, GNU parallel, 2 jobs).
#
# Bounds (the worst of the 20 runs, 2026-12-25, in brackets):
#   the proposal: K_Tv 10, K_Tp 25 (wn 5 rad/s, the ceiling; the delay allows 26.6) and
#   bias_accel 1
#   E1, every variant: ERT <= 0.4 mm [0.109, quasi-continuous/pos, ODE], max_F_xy and
#       max_F_xy_true <= Fxy_max + 2 = 22 N [19.2, twisting/tanhp, ODE], no contact loss;
#       E_eq_z <= 0.3 N for tanh/tanhp [0.111, ODE] and <= 0.6 N for the other variants,
#       the bound test_variants_complete.sh sets with Table 2's gains [0.41, twisting/pos]
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sim=$(cd "$build" 2>/dev/null && pwd)/hpfc-sim
py=/usr/bin/python3
ok() { echo "ok   $1"; pass=$((pass+1)); }
ko() { echo "FAIL $1"; fail=$((fail+1)); }
scen=sim/scenarios/e1_circle_obstacle.ini

"$build/hpfc-sim" "$scen" --plant cvode --duration 20 --quiet --log "$tmp/t.csv" > /dev/null
"$build/hpfc-tune" --drive "$tmp/t.csv" > "$tmp/t.json"
jv() { tr ',' '\n' < "$tmp/t.json" | sed -n "s/^\"$1\":\(.*\)/\1/p" | head -1; }
kv=$(jv K_Tv); kp=$(jv K_Tp); ba=$(jv bias_accel)
[ "$kv" = 10 ] && [ "$kp" = 25 ] && [ "$ba" = 1 ] && ok "hpfc-tune --drive proposes K_Tv $kv, K_Tp $kp, bias_accel $ba" \
  || ko "hpfc-tune --drive proposes K_Tv '$kv', K_Tp '$kp', bias_accel '$ba': $(cat "$tmp/t.json")"

cat > "$tmp/tuned.spec" <<SPEC
[sweep]
name = tracking
scenario = $scen
plant = ode cvode
hpfc_sim = $sim
[fixed]
controller.K_Tv = ${kv:-10}
controller.K_Tp = ${kp:-25}
controller.bias_accel = ${ba:-1}
[grid]
controller.eq = sign tanh quasi-continuous twisting super-twisting
controller.in = pos tanhp
SPEC
if tools/sweep/sweep run "$tmp/tuned.spec" --out "$tmp/grid" --jobs 2 > "$tmp/log" 2>&1; then
  ok "sweep of E1 x 2 plants x 10 variants with the proposed gains ran"
else
  ko "sweep of E1 with the proposed gains ($(tail -1 "$tmp/log"))"
fi
"$py" - > "$tmp/bounds.json" <<'PYEOF'
import json
b = {}
for eq in ("sign", "tanh", "quasi-continuous", "twisting", "super-twisting"):
    for law in ("pos", "tanhp"):
        ez = 0.3 if (eq, law) == ("tanh", "tanhp") else 0.6
        b[eq + " " + law] = {"ERT": 0.4, "E_eq_z": ez, "max_F_xy": 22.0, "max_F_xy_true": 22.0}
print(json.dumps({"group": ["eq", "in"], "tag": ["scenario", "plant", "eq", "in"],
                  "require": {"contact_losses": "0"}, "bounds": b}))
PYEOF
"$py" tests/tools/grid_check.py "$tmp/grid/results.csv" "$tmp/bounds.json" > "$tmp/verdict" 2>&1
if [ "$(tail -1 "$tmp/verdict")" = "rows 20" ] && [ "$(wc -l < "$tmp/verdict")" = 1 ]; then
  ok "all 20 runs within ERT 0.4 mm, lateral 22 N, E_eq_z 0.3 N (tanh/tanhp) or 0.6 N, no contact loss"
else
  ko "all 20 runs within the target:"; sed 's/^/     /' "$tmp/verdict"
fi
"$py" - "$tmp/grid/results.csv" <<'PYEOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for k in ("ERT", "E_eq_z", "max_F_xy", "max_F_xy_true"):
    v = [float(r[k]) for r in rows if r[k] not in ("", "null")]
    if v: print("     worst %s %.3g (%s)" % (k, max(v), " ".join(r["plant"] + "/" + r["eq"] + "/" + r["in"] for r in rows if r[k] != "" and float(r[k]) == max(v))))
PYEOF
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
