# agglo-study: Fig. 4: σ_p/σ_c against the friction, one curve per size ratio (mean over the samples, error bars one standard error of the mean)
# Data: fig4_peak_vs_friction.dat beside this file. Redraw with `gnuplot fig4_peak_vs_friction.gp` in this folder.
if (!exists("outfile")) outfile = "fig4_peak_vs_friction.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 900,650 enhanced font "sans,12"
} else {
  set terminal png size 900,650
}
set output outfile
set grid
set xlabel "friction coefficient μ"
set ylabel "σ_p / σ_c"
set key top left
set yrange [0:*]
set offsets 0.05, 0.05, 0, 0
plot "fig4_peak_vs_friction.dat" index 0 using 1:2:5 with yerrorlines lw 2 pt 7 title "α = 2", \
     "fig4_peak_vs_friction.dat" index 1 using 1:2:5 with yerrorlines lw 2 pt 7 title "α = 5"
