# sigma_p/sigma_c against the loading speed on four size-ratio-5 granules, each granule a line.
# Data: loading_speed_four_granules.dat beside this file. Redraw with
# `gnuplot loading_speed_four_granules.gp` in this folder.
if (!exists("outfile")) outfile = "loading_speed_four_granules.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 900,600 enhanced font "sans,12"
} else {
  set terminal png size 900,600
}
set output outfile
set grid
set xlabel "compress.inertial_number" noenhanced
set ylabel "σ_p/σ_c"
set title "size ratio 5, μ = 0.4, four 2000-particle granules (paired)"
set key top right
set logscale x
set xrange [3.5e-4:7e-3]
set yrange [0.95:1.4]
plot "loading_speed_four_granules.dat" using 1:2 with linespoints lw 1 pt 6 dt 2 title "s0", \
     "" using 1:3 with linespoints lw 1 pt 6 dt 2 title "s1", \
     "" using 1:4 with linespoints lw 1 pt 6 dt 2 title "s2", \
     "" using 1:5 with linespoints lw 1 pt 6 dt 2 title "s3", \
     "" using 1:6:7 with yerrorlines lw 3 pt 7 lc rgb "black" title "mean ± sd"
