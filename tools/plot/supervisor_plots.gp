# The contact supervisor's state in one hpfc-sim log (docs/supervisor.md): the normal
# force, the online index against its threshold, and the gain scale it set. Call:
#   gnuplot -e "log='run.csv'; outdir='results/x'; Fzref=15; thr=1.0; calm=0.5" tools/plot/supervisor_plots.gp
set datafile separator ","
set terminal pngcairo size 1100,800 font ",10" noenhanced
set grid
set key top right
set output outdir."/supervisor.png"
set multiplot layout 3,1 title "Contact supervisor"
set ylabel "Fz (N)"
plot log using (column("t")):(column("fFz")) with lines title "Fz (filtered, TCP)", Fzref with lines dt 2 lc rgb "red" title "Fz_ref"
set ylabel "index (N)"
plot log using (column("t")):(column("sup_index")) with lines title "index of phi_z, 5-25 Hz", \
     thr with lines dt 2 lc rgb "red" title "threshold", calm with lines dt 3 lc rgb "dark-green" title "calm"
set ylabel "u_plus scale"
set xlabel "t (s)"
set yrange [0:1.1]
plot log using (column("t")):(column("sup_scale")) with steps lw 2 title "scale", \
     log using (column("t")):(column("sup_events") > 0 ? column("sup_scale") : 1/0) with points pt 7 title "decision"
unset multiplot
