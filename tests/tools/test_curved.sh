#!/bin/sh
# The four curved parts of docs/scenarios.md ("Curved parts"): a raster over a 100 mm
# cylinder, a spiral on a 150 mm ball, a raster inside a 60 mm concave fillet and one
# over a freeform height-field saddle, each on both plants at the paper's period (20 ms)
# and at 4 ms (tools/sweep/examples/curved.spec, 16 jobs), held to the bounds below;
# and the approach's alignment (controller.approach_align) shown to be what keeps the
# tool off its rim at the touch.
#
# Bounds per part and period, both plants (the worse of the two, 2026-12-25, in
# brackets). ez E_eq,z N; eab E_eq,ab N mm; ang, angmax: the tool axis against the true
# normal while touching, mean and max, deg; ert: ERT along the surface, mm; loss:
# contact losses; fxy: max measured lateral force, N; touch: max Fz within 3 s of a
# touch, N. With the defaults (ff_tilt 0.25) and each scenario's approach_align = 1.
#              ez           eab         ang         angmax     ert         loss  fxy         touch
#   cylinder   0.30 [.234]  11.5 [8.99] 1.1 [.842]  5.5 [4.22] 2.1 [1.64]  0 [0] 4.4 [3.41]  16 [15.1]
#   sphere     0.56 [.434]  5.0 [3.85]  .52 [.402]  5.9 [4.53] 2.2 [1.73]  0 [0] 4.0 [3.12]  16 [14.7]
#   fillet     0.27 [.208]  11.7 [9.00] 1.15 [.879] 6.1 [4.69] 2.2 [1.72]  0 [0] 5.7 [4.36]  16 [15.1]
#   freeform   0.27 [.204]  7.8 [5.99]  .70 [.537]  4.0 [3.06] 1.85 [1.43] 0 [0] 4.4 [3.35]  16 [15.1]
#   at 4 ms:
#   cylinder   0.28 [.211]  16.8 [12.9] 1.43 [1.10] 5.3 [4.07] 1.95 [1.51] 0 [0] 4.5 [3.44]  16 [15.0]
#   sphere     0.85 [.655]  10.6 [8.14] .97 [.743]  5.9 [4.53] 2.5 [1.91]  0 [0] 4.2 [3.21]  16 [14.7]
#   fillet     0.33 [.253]  18.1 [13.9] 1.7 [1.30]  7.4 [5.72] 2.3 [1.75]  0 [0] 6.0 [4.60]  16 [15.0]
#   freeform   0.18 [.139]  13.3 [10.2] 1.08 [.833] 4.3 [3.27] 1.7 [1.29]  0 [0] 4.4 [3.37]  16 [15.1]
# Without the alignment (approach_align = 0) the cylinder's tool touches 30 deg off the
# normal, on its rim: angmax >= 20 [30.5 CVODE, 30.3 ODE]. Last, the angle and the
# along-surface error of the log against the cylinder's geometry, computed here.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sim=$(cd "$build" 2>/dev/null && pwd)/hpfc-sim
py=/usr/bin/python3
ok() { echo "ok   $1"; pass=$((pass+1)); }
ko() { echo "FAIL $1"; fail=$((fail+1)); }

if tools/sweep/sweep run tools/sweep/examples/curved.spec --hpfc-sim "$sim" --out "$tmp/grid" \
     --jobs 2 > "$tmp/log" 2>&1; then
  ok "sweep of 4 curved parts x 2 plants x 2 periods ran"
else
  ko "sweep of 4 curved parts x 2 plants x 2 periods ran ($(tail -1 "$tmp/log"))"
fi
# One line per bound broken; "rows N" last (tests/tools/grid_check.py).
cat > "$tmp/bounds.json" <<'EOF'
{"group": ["scenario", "run.Ts"], "tag": ["scenario", "plant", "run.Ts"],
 "require": {"nonfinite": "0"},
 "bounds": {
  "cylinder_raster 0.02": {"E_eq_z": 0.30, "E_eq_ab": 11.5, "normal_angle_mean": 1.1, "normal_angle_max": 5.5, "ERT": 2.1, "contact_losses": 0, "max_F_xy": 4.4, "max_Fz_touch": 16},
  "sphere_spiral 0.02": {"E_eq_z": 0.56, "E_eq_ab": 5.0, "normal_angle_mean": 0.52, "normal_angle_max": 5.9, "ERT": 2.2, "contact_losses": 0, "max_F_xy": 4.0, "max_Fz_touch": 16},
  "fillet_raster 0.02": {"E_eq_z": 0.27, "E_eq_ab": 11.7, "normal_angle_mean": 1.15, "normal_angle_max": 6.1, "ERT": 2.2, "contact_losses": 0, "max_F_xy": 5.7, "max_Fz_touch": 16},
  "freeform_raster 0.02": {"E_eq_z": 0.27, "E_eq_ab": 7.8, "normal_angle_mean": 0.70, "normal_angle_max": 4.0, "ERT": 1.85, "contact_losses": 0, "max_F_xy": 4.4, "max_Fz_touch": 16},
  "cylinder_raster 0.004": {"E_eq_z": 0.28, "E_eq_ab": 16.8, "normal_angle_mean": 1.43, "normal_angle_max": 5.3, "ERT": 1.95, "contact_losses": 0, "max_F_xy": 4.5, "max_Fz_touch": 16},
  "sphere_spiral 0.004": {"E_eq_z": 0.85, "E_eq_ab": 10.6, "normal_angle_mean": 0.97, "normal_angle_max": 5.9, "ERT": 2.5, "contact_losses": 0, "max_F_xy": 4.2, "max_Fz_touch": 16},
  "fillet_raster 0.004": {"E_eq_z": 0.33, "E_eq_ab": 18.1, "normal_angle_mean": 1.7, "normal_angle_max": 7.4, "ERT": 2.3, "contact_losses": 0, "max_F_xy": 6.0, "max_Fz_touch": 16},
  "freeform_raster 0.004": {"E_eq_z": 0.18, "E_eq_ab": 13.3, "normal_angle_mean": 1.08, "normal_angle_max": 4.3, "ERT": 1.7, "contact_losses": 0, "max_F_xy": 4.4, "max_Fz_touch": 16}}}
EOF
"$py" tests/tools/grid_check.py "$tmp/grid/results.csv" "$tmp/bounds.json" > "$tmp/verdict" 2>&1
if [ "$(tail -1 "$tmp/verdict")" = "rows 16" ] && [ "$(wc -l < "$tmp/verdict")" = 1 ]; then
  ok "all 16 runs completed within the bounds"
else
  ko "all 16 runs completed within the bounds:"; sed 's/^/     /' "$tmp/verdict"
fi

for plant in cvode ode; do
  if "$build/hpfc-sim" sim/scenarios/cylinder_raster.ini --plant "$plant" --duration 8 \
       --set controller.approach_align=0 --quiet > "$tmp/r.json" 2> "$tmp/r.err"; then
    v=$("$py" -c 'import json, sys; m = json.load(open(sys.argv[1])); print("%.1f" % m["normal_angle_max"])' "$tmp/r.json")
    if "$py" -c "import sys; sys.exit(0 if $v >= 20 else 1)"; then
      ok "without the alignment the tool touches on its rim, $plant: $v deg"
    else
      ko "without the alignment the tool touches on its rim, $plant: $v deg, want >= 20"
    fi
  else
    ko "cylinder without the alignment, $plant: hpfc-sim failed ($(tail -1 "$tmp/r.err"))"
  fi
done
# The metric itself against the geometry, from the log alone: the tool axis (the TCP's
# rotation vector) against the cylinder's normal through the TCP (axis along base x
# through tcp0 + (0, 0.065, -0.112583), tcp0 the first row's TCP, at q0), every 10th
# period of 8 s, to 1e-6 deg; and track_err the reference-minus-TCP error less its part
# along the reference's tool axis, to 1e-9 m.
if "$build/hpfc-sim" sim/scenarios/cylinder_raster.ini --plant cvode --duration 8 --quiet \
     --log "$tmp/c.csv" > /dev/null 2> "$tmp/c.err"; then
  v=$("$py" - "$tmp/c.csv" <<'EOF'
import csv, math, sys
def rot(w):
    th = math.sqrt(sum(x * x for x in w))
    if th < 1e-15:
        return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    k = [x / th for x in w]; c, s = math.cos(th), math.sin(th)
    K = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]
    return [[(1 if i == j else 0) + s * K[i][j] + (1 - c) * sum(K[i][m] * K[m][j] for m in range(3))
             for j in range(3)] for i in range(3)]
rows = list(csv.DictReader(open(sys.argv[1])))
c0 = [float(rows[0][k]) for k in ("tcp_x", "tcp_y", "tcp_z")]
axis_y, axis_z = c0[1] + 0.065, c0[2] - 0.112583
worst_a = worst_e = 0.0; n = 0
for r in rows[::10]:
    p = [float(r[k]) for k in ("tcp_x", "tcp_y", "tcp_z")]
    z = [row[2] for row in rot([float(r[k]) for k in ("tcp_rx", "tcp_ry", "tcp_rz")])]
    ny, nz = p[1] - axis_y, p[2] - axis_z; m = math.hypot(ny, nz)
    a = math.degrees(math.acos(max(-1.0, min(1.0, -(z[1] * ny + z[2] * nz) / m))))
    worst_a = max(worst_a, abs(a - float(r["normal_angle"])))
    q = [float(r[k]) for k in ("ref_x", "ref_y", "ref_z")]
    zr = [row[2] for row in rot([float(r[k]) for k in ("ref_rx", "ref_ry", "ref_rz")])]
    e = [q[i] - p[i] for i in range(3)]; en = sum(e[i] * zr[i] for i in range(3))
    et = math.sqrt(sum((e[i] - en * zr[i]) ** 2 for i in range(3)))
    worst_e = max(worst_e, abs(et - float(r["track_err"])))
    n += 1
print("%d %.3g %.3g %s" % (n, worst_a, worst_e, "good" if worst_a < 1e-6 and worst_e < 1e-9 else "bad"))
EOF
)
  case "$v" in
    *good) ok "normal_angle and track_err against the cylinder's geometry (rows, deg, m: $v)" ;;
    *) ko "normal_angle and track_err against the cylinder's geometry (rows, deg, m: $v)" ;;
  esac
else
  ko "cylinder log for the metric check: hpfc-sim failed ($(tail -1 "$tmp/c.err"))"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
