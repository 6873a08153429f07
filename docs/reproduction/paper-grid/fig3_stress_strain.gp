# agglo-study: Fig. 3: σ_zz/σ_c against the strain for each friction, one panel per size ratio (one sample each: the lowest-numbered finished one)
# Data: fig3_stress_strain.dat beside this file. Redraw with `gnuplot fig3_stress_strain.gp` in this folder.
if (!exists("outfile")) outfile = "fig3_stress_strain.png"
set encoding utf8
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 2100,600 enhanced font "sans,12"
} else {
  set terminal png size 2100,600
}
set output outfile
set grid
set xlabel "vertical strain ε"
set ylabel "σ_{zz} / σ_c"
set key outside right title "μ"
set autoscale xfix
set palette defined (0 "#2166ac", 1 "#b2182b")
unset colorbox
set multiplot layout 1,3
set title "size ratio 1"
plot "fig3_stress_strain.dat" index 0 using 1:2 with lines lw 2 lc palette frac 0.000 title "0", \
     "fig3_stress_strain.dat" index 1 using 1:2 with lines lw 2 lc palette frac 0.100 title "0.1", \
     "fig3_stress_strain.dat" index 2 using 1:2 with lines lw 2 lc palette frac 0.200 title "0.2", \
     "fig3_stress_strain.dat" index 3 using 1:2 with lines lw 2 lc palette frac 0.400 title "0.4", \
     "fig3_stress_strain.dat" index 4 using 1:2 with lines lw 2 lc palette frac 0.600 title "0.6", \
     "fig3_stress_strain.dat" index 5 using 1:2 with lines lw 2 lc palette frac 0.800 title "0.8", \
     "fig3_stress_strain.dat" index 6 using 1:2 with lines lw 2 lc palette frac 1.000 title "1"
set title "size ratio 2"
plot "fig3_stress_strain.dat" index 7 using 1:2 with lines lw 2 lc palette frac 0.000 title "0", \
     "fig3_stress_strain.dat" index 8 using 1:2 with lines lw 2 lc palette frac 0.100 title "0.1", \
     "fig3_stress_strain.dat" index 9 using 1:2 with lines lw 2 lc palette frac 0.200 title "0.2", \
     "fig3_stress_strain.dat" index 10 using 1:2 with lines lw 2 lc palette frac 0.400 title "0.4", \
     "fig3_stress_strain.dat" index 11 using 1:2 with lines lw 2 lc palette frac 0.600 title "0.6", \
     "fig3_stress_strain.dat" index 12 using 1:2 with lines lw 2 lc palette frac 0.800 title "0.8", \
     "fig3_stress_strain.dat" index 13 using 1:2 with lines lw 2 lc palette frac 1.000 title "1"
set title "size ratio 5"
plot "fig3_stress_strain.dat" index 14 using 1:2 with lines lw 2 lc palette frac 0.000 title "0", \
     "fig3_stress_strain.dat" index 15 using 1:2 with lines lw 2 lc palette frac 0.200 title "0.2", \
     "fig3_stress_strain.dat" index 16 using 1:2 with lines lw 2 lc palette frac 0.400 title "0.4", \
     "fig3_stress_strain.dat" index 17 using 1:2 with lines lw 2 lc palette frac 0.600 title "0.6", \
     "fig3_stress_strain.dat" index 18 using 1:2 with lines lw 2 lc palette frac 0.800 title "0.8", \
     "fig3_stress_strain.dat" index 19 using 1:2 with lines lw 2 lc palette frac 1.000 title "1"
unset multiplot
