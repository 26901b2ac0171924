# Plots of a curved-part run of hpfc-sim (sim/scenarios/cylinder_raster.ini): the path
# on the part in 3D over the cylinder's surface, and the tool's angle to the true normal,
# the error along the surface and the normal force over time. Call:
#   gnuplot -e "log='run.csv'; outdir='results/x'; cx=0; cy=0.065; cz=-0.112583; R=0.1; Fzref=15" tools/plot/part_plots.gp
# cx cy cz: the cylinder's centre in the scenario's work frame (origin at the TCP at q0,
# the first row of the log), m; its axis is along base x. Columns by name.
set datafile separator ","
set terminal pngcairo size 1000,800 font ",10" noenhanced
set grid

# the work frame's origin: the TCP in the log's first row, which is at q0 (biased at rest)
stats log using (column("tcp_x")) every ::0::0 name "X0" nooutput
stats log using (column("tcp_y")) every ::0::0 name "Y0" nooutput
stats log using (column("tcp_z")) every ::0::0 name "Z0" nooutput
ax = 1000 * (X0_min + cx); ay = 1000 * (Y0_min + cy); az = 1000 * (Z0_min + cz); r = 1000 * R
stats log using (1000 * column("ref_x")) name "RX" nooutput

set output outdir."/part.png"
set title "The path on the part: reference and TCP over the cylinder (R ".sprintf("%.0f", r)." mm), base frame"
set xlabel "x (mm)"; set ylabel "y (mm)"; set zlabel "z (mm)" rotate
set view 55, 25
set view equal xyz
set parametric
set isosamples 9, 13
set ztics 20

set urange [RX_min - 15 : RX_max + 15]
set vrange [-0.75 : 0.75]
splot u, ay + r * sin(v), az + r * cos(v) with lines lc rgb "#c8c8c8" title "part", \
      log using (1000 * column("ref_x")):(1000 * column("ref_y")):(1000 * column("ref_z")) with lines lw 2 lc rgb "gray40" title "reference", \
      log using (1000 * column("tcp_x")):(1000 * column("tcp_y")):(1000 * column("tcp_z")) with lines lw 1 lc rgb "blue" title "TCP"
unset parametric

unset title

set output outdir."/normal.png"
set multiplot layout 3,1 title "On the curved part: perpendicularity, tracking along the surface, force"
set xlabel ""
set ylabel "angle to normal (deg)"
plot log using (column("t")):((column("normal_angle") >= 0 && column("target_contact") > 0) ? column("normal_angle") : 1/0) with lines title "tool axis vs true surface normal (touching)"
set ylabel "error (mm)"
plot log using (column("t")):(column("mode") == 2 ? 1000 * column("track_err") : 1/0) with lines title "tracking error along the surface (in contact)"
set ylabel "Fz (N)"
set xlabel "t (s)"
plot log using (column("t")):(column("fFz")) with lines title "Fz (filtered, TCP)", Fzref with lines dt 2 lc rgb "red" title "Fz_ref"
unset multiplot
