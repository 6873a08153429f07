# The damage ratio and the largest fragment's mass fraction against the impact velocity, normal
# incidence (docs/impact.md), from normal/impacts.csv; the oblique impacts and the 5000-particle
# granule (size5000/impacts.csv) as open symbols.
# Run in docs/impact: gnuplot damage_vs_velocity.gp
set terminal pngcairo size 1000,420 font ",11"
set output "damage_vs_velocity.png"
set datafile separator ","
set multiplot layout 1,2
set logscale x
set xrange [0.03:30]
set yrange [0:1.05]
set xlabel "impact velocity (m/s)"
set key top left
# The regime bands of the largest fragment: minor deformation >= 0.9, minor fragmentation
# [0.5, 0.9), major fragmentation [0.1, 0.5), disintegration < 0.1.
set title "damage ratio"
set ylabel "broken share of the initial bonds"
plot "normal/impacts.csv" using ($3 == 0 && strcol(1) eq "sr1-s0" ? $2 : NaN):4 with linespoints pt 7 lw 2 lc 1 title "size ratio 1, normal", \
     "normal/impacts.csv" using ($3 == 0 && (strcol(1) eq "sr1-s1" || strcol(1) eq "sr1-s2") ? $2 : NaN):4 with points pt 7 ps 0.6 lc 1 title "  its other two granules", \
     "normal/impacts.csv" using ($3 == 0 && strcol(1) eq "sr5-s0" ? $2 : NaN):4 with linespoints pt 5 lw 2 lc 2 title "size ratio 5, normal", \
     "normal/impacts.csv" using ($3 == 0 && (strcol(1) eq "sr5-s1" || strcol(1) eq "sr5-s2") ? $2 : NaN):4 with points pt 5 ps 0.6 lc 2 title "  its other two granules", \
     "size5000/impacts.csv" using ($3 == 0 ? $2 : NaN):4 with points pt 4 ps 1.6 lw 2 lc 1 title "size ratio 1, 5000 particles", \
     "oblique/impacts.csv" using ($3 == 30 ? $2 : NaN):4 with points pt 6 ps 1.5 title "size ratio 1, 30°", \
     "oblique/impacts.csv" using ($3 == 60 ? $2 : NaN):4 with points pt 8 ps 1.5 title "size ratio 1, 60°"
set title "largest fragment"
set ylabel "mass fraction of the largest fragment"
set object 1 rect from 0.03,0.9 to 30,1.05 fc rgb "#e8f4e8" fs solid noborder behind
set object 2 rect from 0.03,0.5 to 30,0.9 fc rgb "#f4f4e0" fs solid noborder behind
set object 3 rect from 0.03,0.1 to 30,0.5 fc rgb "#f8ece0" fs solid noborder behind
set object 4 rect from 0.03,0 to 30,0.1 fc rgb "#f8e0e0" fs solid noborder behind
set label 1 "minor deformation" at 0.04,0.95 font ",9"
set label 2 "minor fragmentation" at 0.04,0.53 font ",9"
set label 3 "major fragmentation" at 0.04,0.3 font ",9"
set label 4 "disintegration" at 0.04,0.05 font ",9"
set key at 0.06,0.885 left top Left reverse font ",9" spacing 0.85
plot "normal/impacts.csv" using ($3 == 0 && strcol(1) eq "sr1-s0" ? $2 : NaN):9 with linespoints pt 7 lw 2 lc 1 title "size ratio 1, normal", \
     "normal/impacts.csv" using ($3 == 0 && (strcol(1) eq "sr1-s1" || strcol(1) eq "sr1-s2") ? $2 : NaN):9 with points pt 7 ps 0.6 lc 1 title "  its other two granules", \
     "normal/impacts.csv" using ($3 == 0 && strcol(1) eq "sr5-s0" ? $2 : NaN):9 with linespoints pt 5 lw 2 lc 2 title "size ratio 5, normal", \
     "normal/impacts.csv" using ($3 == 0 && (strcol(1) eq "sr5-s1" || strcol(1) eq "sr5-s2") ? $2 : NaN):9 with points pt 5 ps 0.6 lc 2 title "  its other two granules", \
     "size5000/impacts.csv" using ($3 == 0 ? $2 : NaN):9 with points pt 4 ps 1.6 lw 2 lc 1 title "size ratio 1, 5000 particles", \
     "oblique/impacts.csv" using ($3 == 30 ? $2 : NaN):9 with points pt 6 ps 1.5 title "size ratio 1, 30°", \
     "oblique/impacts.csv" using ($3 == 60 ? $2 : NaN):9 with points pt 8 ps 1.5 title "size ratio 1, 60°"
unset multiplot
