#!/bin/sh
# make demo: the whole polishing job (sim/scenarios/demo_patch.ini: free air, approach,
# spiral patch with a 1 kg tool, retract) on both plants, the paper's E1 with
# tanh/tanhp on the ODE plant, and a raster over a curved part (a 100 mm cylinder,
# sim/scenarios/cylinder_raster.ini) on the CVODE plant. Each run gets a results folder
# with the log, the metrics and the plots (the curved run also the path on the part and
# its angle to the normal), and E1 on a stiffer part with the contact supervisor; a summary table of the runs' metrics ends the output.
# Usage: tools/demo.sh BUILD_DIR [RESULTS_ROOT]
set -eu
build=${1:-build}
root=${2:-results}
rc=0
# name scenario plant
runs="demo_patch_ode:sim/scenarios/demo_patch.ini:ode
demo_patch_cvode:sim/scenarios/demo_patch.ini:cvode
e1_ode_tanh_tanhp:sim/scenarios/e1_circle_obstacle.ini:ode
cylinder_raster_cvode:sim/scenarios/cylinder_raster.ini:cvode"
for r in $runs; do
  name=${r%%:*}; rest=${r#*:}; scen=${rest%%:*}; plant=${rest#*:}
  out=$root/$name
  mkdir -p "$out"
  echo "hpfc demo: $scen, plant $plant -> $out/"
  "$build/hpfc-sim" "$scen" --plant "$plant" --quiet --log "$out/log.csv" \
    > "$out/metrics.json" || rc=$?
  gnuplot -e "log='$out/log.csv'; outdir='$out'; Fzref=15; Fxymax=20" tools/plot/run_plots.gp
  if [ "$name" = cylinder_raster_cvode ]; then
    # the cylinder of the scenario's [target]: centre (work frame) and radius
    gnuplot -e "log='$out/log.csv'; outdir='$out'; cx=0; cy=0.065; cz=-0.112583; R=0.1; Fzref=15" \
      tools/plot/part_plots.gp
    echo "  log $out/log.csv, metrics $out/metrics.json, plots $out/{constraints,path,force,part,normal}.png"
  else
    echo "  log $out/log.csv, metrics $out/metrics.json, plots $out/{constraints,path,force}.png"
  fi
done
# The contact supervisor on E1 with a part ten times stiffer than the scenario's, where
# the defaults chatter (docs/supervisor.md): it lowers u_plus and the contact settles.
out=$root/e1_stiff_supervisor_ode
mkdir -p "$out"
echo "hpfc demo: sim/scenarios/e1_circle_obstacle.ini, 100 kN/m part, supervisor on, plant ode -> $out/"
"$build/hpfc-sim" sim/scenarios/e1_circle_obstacle.ini --plant ode --quiet --log "$out/log.csv" \
  --set target.k=100000 --set controller.sup_enable=1 > "$out/metrics.json" || rc=$?
gnuplot -e "log='$out/log.csv'; outdir='$out'; Fzref=15; Fxymax=20" tools/plot/run_plots.gp
gnuplot -e "log='$out/log.csv'; outdir='$out'; Fzref=15; thr=1.0; calm=0.5" tools/plot/supervisor_plots.gp
echo "  log $out/log.csv, metrics $out/metrics.json, plots $out/{constraints,path,force,supervisor}.png"
echo
# One JSON object per run: the metrics a user looks at first, one column per run.
keys="status contacts losses_detected retracted t_first_contact max_Fz_touch TEC CCA E_eq_z E_eq_ab ERT max_F_xy_true max_F_lat_true normal_angle_mean normal_angle_max max_dFz_after final_mode"
printf '  %-18s' metric; for r in $runs; do printf ' %-18s' "${r%%:*}"; done; echo
for k in $keys; do
  printf '  %-18s' "$k"
  for r in $runs; do
    v=$(tr -d '{}\n' < "$root/${r%%:*}/metrics.json" | tr ',' '\n' | sed -n "s/^\"$k\":\"\{0,1\}\([^\"]*\)\"\{0,1\}$/\1/p")
    printf ' %-18s' "${v:--}"
  done
  echo
done
if [ "$rc" -ne 0 ]; then echo "hpfc-sim exited with status $rc" >&2; exit "$rc"; fi
