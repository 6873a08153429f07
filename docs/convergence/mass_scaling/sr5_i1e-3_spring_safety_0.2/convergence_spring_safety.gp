# agglo-study: sigma_p/sigma_c against run.spring_safety
# Data: convergence_spring_safety.dat beside this file. Redraw with `gnuplot convergence_spring_safety.gp` in this folder.
if (!exists("outfile")) outfile = "convergence_spring_safety.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 900,600 enhanced font "sans,12"
} else {
  set terminal png size 900,600
}
set output outfile
set grid
set xlabel "run.spring_safety" noenhanced
set ylabel "σ_p/σ_c (mean ± sd over samples)"
set key top left
set grid
set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05
plot "convergence_spring_safety.dat" index 0 using 1:2:3 with yerrorlines lw 2 pt 7 title "size ratio 5"
