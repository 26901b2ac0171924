#!/bin/sh
# Every one of the ten commutation variants (5 equality x 2 inequality laws) completes
# the paper's three experiments on both plants, within the bounds below, and meets the
# touch bounds of docs/contact.md; a grid of tools/sweep (GNU parallel, 2 jobs).
#
# Bounds (the worst of the 60 runs, 2026-12-24, in brackets):
#   E1 (50 s):  ERT <= 1.6 mm [1.47], E_eq_z <= 0.6 N [0.43], max_F_xy_true <= 21 N [19.2]
#   E2 (250 s): ERT <= 0.8 mm [0.68], E_eq_z <= 0.6 N [0.43], max_F_xy_true <= 21 N [18.9]
#   E3 (40 s):  ERT <= 1.0 mm [0.92], E_eq_z <= 0.8 N [0.58], max_F_xy_true <= 7 N [6.2]
#   the touch (sim/scenarios/approach.ini, each equality law, both plants): one contact,
#   peak filtered Fz in the 3 s after it <= 16.1 N [16.02, twisting], and the largest
#   joint acceleration in the 0.5 s after it at most 1.15 x the largest in contact
#   after that [0.88 / 0.77 = 1.14, tanh on CVODE]: a touch is no acceleration spike.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sim=$(cd "$build" 2>/dev/null && pwd)/hpfc-sim
py=/usr/bin/python3
ok() { echo "ok   $1"; pass=$((pass+1)); }
ko() { echo "FAIL $1"; fail=$((fail+1)); }

cat > "$tmp/paper.spec" <<EOF
[sweep]
name = paper_variants
scenario = sim/scenarios/e1_circle_obstacle.ini sim/scenarios/e2_dynamic.ini sim/scenarios/e3_fast_target.ini
plant = ode cvode
hpfc_sim = $sim
[grid]
controller.eq = sign tanh quasi-continuous twisting super-twisting
controller.in = pos tanhp
EOF
if tools/sweep/sweep run "$tmp/paper.spec" --out "$tmp/grid" --jobs 2 > "$tmp/log" 2>&1; then
  ok "sweep of 3 experiments x 2 plants x 10 variants ran"
else
  ko "sweep of 3 experiments x 2 plants x 10 variants ran ($(tail -1 "$tmp/log"))"
fi
# One line per bound broken; "rows N" last (tests/tools/grid_check.py).
cat > "$tmp/bounds.json" <<'EOF'
{"group": ["scenario"], "tag": ["scenario", "plant", "eq", "in"],
 "bounds": {"e1_circle_obstacle": {"ERT": 1.6, "E_eq_z": 0.6, "max_F_xy_true": 21.0},
            "e2_dynamic": {"ERT": 0.8, "E_eq_z": 0.6, "max_F_xy_true": 21.0},
            "e3_fast_target": {"ERT": 1.0, "E_eq_z": 0.8, "max_F_xy_true": 7.0}}}
EOF
"$py" tests/tools/grid_check.py "$tmp/grid/results.csv" "$tmp/bounds.json" > "$tmp/verdict" 2>&1
if [ "$(tail -1 "$tmp/verdict")" = "rows 60" ] && [ "$(wc -l < "$tmp/verdict")" = 1 ]; then
  ok "all 60 runs completed within the bounds"
else
  ko "all 60 runs completed within the bounds:"; sed 's/^/     /' "$tmp/verdict"
fi

# The touch: the log's qdd columns, the mode (2 = contact) and Fz.
for eq in sign tanh quasi-continuous twisting super-twisting; do
  for plant in ode cvode; do
    if ! "$build/hpfc-sim" sim/scenarios/approach.ini --plant "$plant" --eq "$eq" --quiet \
         --log "$tmp/a.csv" > "$tmp/a.json" 2> "$tmp/a.err"; then
      ko "touch $eq $plant: hpfc-sim failed ($(tail -1 "$tmp/a.err"))"; continue
    fi
    v=$("$py" - "$tmp/a.csv" "$tmp/a.json" <<'EOF'
import csv, json, sys
m = json.load(open(sys.argv[2]))
t0 = None; peak = chat = 0.0
for r in csv.DictReader(open(sys.argv[1])):
    t = float(r["t"])
    if t0 is None and r["mode"] == "2": t0 = t
    if t0 is None: continue
    q = max(abs(float(r["qdd%d" % j])) for j in range(7))
    if t <= t0 + 0.5: peak = max(peak, q)
    else: chat = max(chat, q)
good = (m["contacts"] == 1 and m["max_Fz_touch"] <= 16.1 and chat > 0
        and peak <= 1.15 * chat and m["why"] == "completed")
print("%s contacts %d, peak Fz %.2f N, touch qdd %.2f, in contact %.2f rad/s^2"
      % ("ok" if good else "bad", m["contacts"], m["max_Fz_touch"], peak, chat))
EOF
)
    case $v in ok*) ok "touch $eq $plant: ${v#ok }" ;; *) ko "touch $eq $plant: ${v#bad }" ;; esac
  done
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
