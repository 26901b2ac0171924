# Plots of one hpfc-sim log (columns by name). Call:
#   gnuplot -e "log='run.csv'; outdir='results/e1'; Fzref=15; Fxymax=20" tools/plot/run_plots.gp
set datafile separator ","
set terminal pngcairo size 1100,800 font ",10" noenhanced
set grid
set key top right

# Fig. 3 of the paper: the constraint functions over time
set output outdir."/constraints.png"
set multiplot layout 4,1 title "Constraint functions (phi) over time"
set ylabel "phi_z (N)"
plot log using (column("t")):(column("phi_z")) with lines lw 1 title "phi eq z"
set ylabel "phi_a (N mm)"
plot log using (column("t")):(column("phi_a")) with lines lw 1 title "phi eq a"
set ylabel "phi_b (N mm)"
plot log using (column("t")):(column("phi_b")) with lines lw 1 title "phi eq b"
set ylabel "phi_in (N)"
set xlabel "t (s)"
plot log using (column("t")):(column("phi_in")) with lines lw 1 title "phi in", 0 with lines dt 2 lc rgb "red" title "limit"
unset multiplot
unset xlabel

# Fig. 5/8: the tool path against the reference, seen from above
set output outdir."/path.png"
set terminal pngcairo size 800,800 font ",10" noenhanced
set size ratio -1
set title "Tool path (TCP) and reference, top view"
set xlabel "x (mm, base)"
set ylabel "y (mm, base)"
plot log using (1000*column("ref_x")):(1000*column("ref_y")) with lines lw 2 lc rgb "gray" title "reference", \
     log using (1000*column("tcp_x")):(1000*column("tcp_y")) with lines lw 1 lc rgb "blue" title "TCP"
set size noratio
unset title

# force and tracking error over time
set terminal pngcairo size 1100,800 font ",10" noenhanced
set output outdir."/force.png"
set multiplot layout 3,1 title "Forces and tracking error"
set xlabel ""
set ylabel "Fz (N)"
plot log using (column("t")):(column("fFz")) with lines title "Fz (filtered, TCP)", Fzref with lines dt 2 lc rgb "red" title "Fz_ref"
set ylabel "|Fxy| (N)"
set yrange [0:1.4*Fxymax]
plot log using (column("t")):(sqrt(column("fFx")**2+column("fFy")**2)) with lines title "|Fxy|", Fxymax with lines dt 2 lc rgb "red" title "Fxy_max"
set autoscale y
set ylabel "error (mm)"
set xlabel "t (s)"
plot log using (column("t")):(1000*sqrt((column("ref_x")-column("tcp_x"))**2+(column("ref_y")-column("tcp_y"))**2)) with lines title "xy tracking error"
unset multiplot
