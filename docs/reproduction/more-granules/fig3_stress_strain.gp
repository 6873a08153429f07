# agglo-study: Fig. 3: σ_zz/σ_c against the strain for each friction, one panel per size ratio (one sample each: the lowest-numbered finished one)
# Data: fig3_stress_strain.dat beside this file. Redraw with `gnuplot fig3_stress_strain.gp` in this folder.
if (!exists("outfile")) outfile = "fig3_stress_strain.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1500,600 enhanced font "sans,12"
} else {
  set terminal png size 1500,600
}
set output outfile
set grid
set xlabel "vertical strain ε"
set ylabel "σ_{zz} / σ_c"
set key outside right title "μ"
set autoscale xfix
set palette defined (0 "#2166ac", 1 "#b2182b")
unset colorbox
set multiplot layout 1,2
set title "size ratio 2"
plot "fig3_stress_strain.dat" index 0 using 1:2 with lines lw 2 lc palette frac 0.000 title "1"
set title "size ratio 5"
plot "fig3_stress_strain.dat" index 1 using 1:2 with lines lw 2 lc palette frac 0.000 title "1"
unset multiplot
