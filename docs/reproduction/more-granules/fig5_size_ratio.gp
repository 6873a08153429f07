# agglo-study: Fig. 5: σ_p/σ_c (a; under both mean radii where the runs report both), packing fraction Φ (b) and wet coordination Z (c) against the size ratio at friction 1 (mean over the samples, error bars one standard error of the mean)
# Data: fig5_size_ratio.dat beside this file. Redraw with `gnuplot fig5_size_ratio.gp` in this folder.
if (!exists("outfile")) outfile = "fig5_size_ratio.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1500,520 enhanced font "sans,12"
} else {
  set terminal png size 1500,520
}
set output outfile
set grid
set xlabel "size ratio α = d_{max} / d_{min}"
set offsets 0.2, 0.2, 0, 0
set multiplot layout 1,3 title "friction μ = 1"
set ylabel "σ_p / σ_c"
set title "(a)"
set key top left
plot "fig5_size_ratio.dat" using 1:9:10 with yerrorlines lw 2 pt 7 title "σ_c = γ_s / <R>, <R> = Σr / N", \
     "fig5_size_ratio.dat" using 1:11:12 with yerrorlines lw 2 pt 5 title "<R> = Σr^4 / Σr^3"
set ylabel "packing fraction Φ"
set title "(b)"
plot "fig5_size_ratio.dat" using 1:4:5 with yerrorlines lw 2 pt 7 notitle
set ylabel "wet coordination Z"
set title "(c)"
plot "fig5_size_ratio.dat" using 1:6:7 with yerrorlines lw 2 pt 7 notitle
unset multiplot
