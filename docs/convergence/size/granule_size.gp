# sigma_p/sigma_c against the granule size at size ratios 1 and 5 (mean ± sd over samples).
# Data: granule_size.dat beside this file. Redraw with `gnuplot granule_size.gp` in this folder.
if (!exists("outfile")) outfile = "granule_size.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 900,600 enhanced font "sans,12"
} else {
  set terminal png size 900,600
}
set output outfile
set grid
set xlabel "particles in the granule"
set ylabel "σ_p/σ_c (mean ± sd over samples)"
set title "μ = 0.4, I = 5·10^{-3}"
set key top left
set logscale x
set xrange [700:7000]
set yrange [0.8:1.45]
plot "granule_size.dat" index 0 using 1:2:3 with yerrorlines lw 2 pt 7 title "size ratio 1", \
     "" index 1 using 1:2:3 with yerrorlines lw 2 pt 5 title "size ratio 5"
