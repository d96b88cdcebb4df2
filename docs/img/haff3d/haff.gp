set terminal pngcairo size 800,560 font ',10'
set output 'docs/img/haff3d/haff.png'
set logscale xy
set xlabel 't / t0'
set ylabel 'T / T0'
set key bottom left
set grid
set title 'Haff cooling, g0_a, e = 0.8, phi = 0.1, dt = 0.1 t0' noenhanced
plot [0.05:20] 1/(1+x)**2 with lines lw 3 lc rgb '#bbbbbb' title 'Haff: (1 + t/t0)^{-2}', 'docs/img/haff3d/haff-0.dat' using 1:2 with points pt 7 ps 0.6 title 'kinetic model, identical cells', 'docs/img/haff3d/haff-1.dat' using 1:2 with points pt 5 ps 0.5 title 'kinetic model, random gas', 'docs/img/haff3d/haff-2.dat' using 1:2 with lines lw 2 title 'paper procedure (rate kinetic), random gas'
