# gnuplot docs/images/paper_scale_strength_vs_friction.gp (from the repository's top folder); scripts/readme-figure writes the .dat and runs it
set terminal pngcairo size 900,560 font "DejaVu Sans,12"
set output "docs/images/paper_scale_strength_vs_friction.png"
set xlabel "friction coefficient μ"
set ylabel "σ_p / σ_c (number-mean radius)"
set xrange [-0.05:1.05]
set yrange [0:1.6]
set grid
set key bottom right
set title "Peak strength at the paper's scale: 5000-particle granules, three a point, ± s.e." font ",11"
plot "docs/images/paper_scale_strength_vs_friction.dat" index 0 using 1:2:3 with yerrorlines lw 2 pt 7 title "size ratio 1", \
     "" index 1 using 1:2:3 with yerrorlines lw 2 pt 7 title "size ratio 2", \
     "" index 2 using 1:2:3 with yerrorlines lw 2 pt 7 title "size ratio 5"
