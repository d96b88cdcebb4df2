set terminal pngcairo size 800,560 font ',10'
set output 'docs/img/accuracy-cost.png'
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set xlabel 'wall time (s)'
set ylabel 'L1 error of the concentration (16^2 analysis lattice)'
set grid
set key top right
plot 'docs/img/accuracy-cost.dat' index 0 with points pt 7 title 'lumped, euler', '' index 1 with points pt 5 title 'lumped, verlet', '' index 2 with points pt 9 title 'lumped, exponential', '' index 3 with linespoints lw 2 pt 13 title 'particle tracker, 200 steps, 10^3..10^7', '' index 4 with linespoints lw 2 pt 11 title 'particle tracker, 1000 steps'
