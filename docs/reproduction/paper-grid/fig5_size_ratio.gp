# agglo-study: Fig. 5: σ_p/σ_c (a), packing fraction Φ (b) and wet coordination Z (c) against the size ratio at friction 1 (mean over the samples, error bars one standard deviation)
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
