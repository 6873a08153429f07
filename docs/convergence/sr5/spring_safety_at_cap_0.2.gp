# sigma_p/sigma_c against the spring safety at zeta_cap = 0.2 on two size-ratio-5 granules.
# Data: spring_safety_at_cap_0.2.dat beside this file. Redraw with
# `gnuplot spring_safety_at_cap_0.2.gp` in this folder.
if (!exists("outfile")) outfile = "spring_safety_at_cap_0.2.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 900,600 enhanced font "sans,12"
} else {
  set terminal png size 900,600
}
set output outfile
set grid
set xlabel "run.spring_safety (contact.damping_ratio = 0.2)" noenhanced
set ylabel "σ_p/σ_c"
set title "size ratio 5, μ = 0.4, two 2000-particle granules (paired); base (ζ_{cap} = 1): 1.084, 1.042"
set key bottom right
set xrange [0:0.35]
set yrange [0.95:1.25]
plot "spring_safety_at_cap_0.2.dat" using 1:3 with linespoints lw 1 pt 6 dt 2 title "s0", \
     "" using 1:4 with linespoints lw 1 pt 6 dt 2 title "s1", \
     "" using 1:5:6 with yerrorlines lw 3 pt 7 lc rgb "black" title "mean ± sd"
