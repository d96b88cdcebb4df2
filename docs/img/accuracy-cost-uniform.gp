set terminal pngcairo size 1600,660 font ',10'
set output 'docs/img/accuracy-cost-uniform.png'
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set grid
set xrange [2.81188e-06:15.967]
set yrange [0.000631801:2.07624]
colour(n) = n == 16 ? 0xe6ab02 : n == 32 ? 0xd95f02 : n == 64 ? 0x7570b3 : n == 128 ? 0x1b9e77 : 0xe7298a
shape(i, d) = (i == 0 ? 6 : i == 1 ? 4 : 8) + d
size(steps) = 0.5 + 0.3 * log(steps / 25.0) / log(2)
set multiplot title "Case 3a, uniform stream: error against cost, at T = 1 s" font ',13'
set tmargin at screen 0.86
set bmargin at screen 0.10
set xlabel 'wall time (s), one thread'
set ylabel 'L1 error against the exact cloud (16^2 analysis lattice)'
set lmargin at screen 0.05
set rmargin at screen 0.385
set title 'drag.basis = lump'
unset key
plot 'docs/img/accuracy-cost-uniform.dat' index 0 using 1:($6 == 0 ? $2 : NaN):(size($4)):(shape($5, $7)):(colour($3)) with points ps variable pt variable lc rgb variable lw 1.5 notitle, '' index 0 using 1:($6 == 0 && $8 > 0 ? $2 : NaN) with points pt 6 ps 3.2 lc rgb 'black' notitle, '' index 0 using 1:($6 == 0 && $9 == 1 ? $2 : NaN):10 with labels offset char 1.2, 0.6 left font ',8' tc rgb '#404040' notitle, '' index 0 using 1:($6 == 0 && $9 == 2 ? $2 : NaN):10 with labels offset char -1.2, -0.6 right font ',8' tc rgb '#404040' notitle, '' index 1 using 1:2 with linespoints lw 2 pt 13 ps 0.8 lc rgb '#303030' title 'particle tracker, T/200', '' index 1 using 1:2:3 with labels offset char 0, -1 font ',8' notitle, '' index 2 using 1:2 with linespoints lw 2 dt 2 pt 11 ps 0.8 lc rgb '#909090' title 'particle tracker, one exact step', '' index 2 using 1:2:3 with labels offset char 0, 1 font ',8' tc rgb '#909090' notitle
set lmargin at screen 0.435
set rmargin at screen 0.77
set title 'drag.basis = quasi'
unset ylabel
set key at screen 0.777, 0.86 left top Left reverse samplen 1 spacing 1.1 font ',9' box opaque
plot 'docs/img/accuracy-cost-uniform.dat' index 0 using 1:($6 == 1 ? $2 : NaN):(size($4)):(shape($5, $7)):(colour($3)) with points ps variable pt variable lc rgb variable lw 1.5 notitle, '' index 0 using 1:($6 == 1 && $8 > 0 ? $2 : NaN) with points pt 6 ps 3.2 lc rgb 'black' notitle, '' index 0 using 1:($6 == 1 && $9 == 1 ? $2 : NaN):10 with labels offset char 1.2, 0.6 left font ',8' tc rgb '#404040' notitle, '' index 0 using 1:($6 == 1 && $9 == 2 ? $2 : NaN):10 with labels offset char -1.2, -0.6 right font ',8' tc rgb '#404040' notitle, '' index 1 using 1:2 with linespoints lw 2 pt 13 ps 0.8 lc rgb '#303030' title 'particle tracker, T/200', '' index 1 using 1:2:3 with labels offset char 0, -1 font ',8' notitle, '' index 2 using 1:2 with linespoints lw 2 dt 2 pt 11 ps 0.8 lc rgb '#909090' title 'particle tracker, one exact step', '' index 2 using 1:2:3 with labels offset char 0, 1 font ',8' tc rgb '#909090' notitle, NaN with points pt 5 ps 1.2 lc rgb colour(16) title 'lattice 16^2', NaN with points pt 5 ps 1.2 lc rgb colour(32) title 'lattice 32^2', NaN with points pt 5 ps 1.2 lc rgb colour(64) title 'lattice 64^2', NaN with points pt 5 ps 1.2 lc rgb colour(128) title 'lattice 128^2', NaN with points pt 5 ps 1.2 lc rgb colour(256) title 'lattice 256^2', NaN with points pt shape(0, 1) ps 1.2 lc rgb 'black' title 'integrator euler', NaN with points pt shape(1, 1) ps 1.2 lc rgb 'black' title 'integrator verlet', NaN with points pt shape(2, 1) ps 1.2 lc rgb 'black' title 'integrator exponential', NaN with points pt 7 ps 1.2 lc rgb 'black' title 'filled: dispersion conservative', NaN with points pt 6 ps 1.2 lw 1.5 lc rgb 'black' title 'open: dispersion paper', NaN with points pt 6 ps size(25) lc rgb 'black' title 'size: T/25 (dt = 0.04 s)', NaN with points pt 6 ps size(200) lc rgb 'black' title 'size: T/200 (dt = 0.005 s)', NaN with points pt 6 ps size(1600) lc rgb 'black' title 'size: T/1600 (dt = 0.000625 s)', NaN with points pt 6 ps 2.2 lc rgb 'black' title 'ringed: 1000000 particles binned (not 20000)', NaN with lines lc rgb 'white' title 'labelled: no run of its panel faster and closer'
unset multiplot
