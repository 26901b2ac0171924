#!/bin/sh
# make demo: E1 with tanh/tanhp on the ODE plant; writes the log, the metrics and the
# plots into one results folder and prints where they are and the metric table.
# Usage: tools/demo.sh BUILD_DIR [RESULTS_DIR]
set -eu
build=${1:-build}
out=${2:-results/e1_ode_tanh_tanhp}
mkdir -p "$out"
scen=sim/scenarios/e1_circle_obstacle.ini
echo "hpfc demo: $scen, plant ode, tanh/tanhp -> $out/"
rc=0
"$build/hpfc-sim" "$scen" --plant ode --eq tanh --in tanhp --quiet --log "$out/log.csv" \
  > "$out/metrics.json" || rc=$?
gnuplot -e "log='$out/log.csv'; outdir='$out'; Fzref=15; Fxymax=20" tools/plot/run_plots.gp
echo
echo "log:      $out/log.csv"
echo "metrics:  $out/metrics.json"
echo "plots:    $out/constraints.png $out/path.png $out/force.png"
echo
# One line of JSON: print it as a table, one metric per line.
tr -d '{}\n' < "$out/metrics.json" | tr ',' '\n' | sed 's/"//g; s/:/ = /' | \
  awk -F' = ' '{ printf "  %-18s %s\n", $1, $2 }'
if [ "$rc" -ne 0 ]; then echo "hpfc-sim exited with status $rc" >&2; exit "$rc"; fi
