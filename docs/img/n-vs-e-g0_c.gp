set terminal pngcairo size 1000,600 font ',10'
set output 'docs/img/hindered-n-vs-e-g0_c.png'
set xlabel 'restitution e'
set ylabel 'n (mean +- sd over 20 realisations)'
set key outside right
set grid
set title 'Fitted exponent n, radial function g0_c' noenhanced
set xrange [0:1.05]
set yrange [0:7]
set object 1 rect from 0,3.0 to 1.05,6.5 fc rgb '#eeeeee' behind
set label 1 'the paper: n = 3.0 to 6.5' at 0.02,6.2
plot 'docs/img/n-vs-e-g0_c.dat' index 0 using 1:2:3 with yerrorlines title 'model paper, A2 paper, A5 paper, A6 full' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 1 using 1:2:3 with yerrorlines title 'model paper, A2 paper, A5 paper, A6 drag' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 2 using 1:2:3 with yerrorlines title 'model paper, A2 paper, A5 averaged, A6 full' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 3 using 1:2:3 with yerrorlines title 'model paper, A2 paper, A5 averaged, A6 drag' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 4 using 1:2:3 with yerrorlines title 'model paper, A2 kinetic, A5 paper, A6 full' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 5 using 1:2:3 with yerrorlines title 'model paper, A2 kinetic, A5 paper, A6 drag' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 6 using 1:2:3 with yerrorlines title 'model paper, A2 kinetic, A5 averaged, A6 full' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 7 using 1:2:3 with yerrorlines title 'model paper, A2 kinetic, A5 averaged, A6 drag' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 8 using 1:2:3 with yerrorlines title 'model kinetic, A2 -, A5 -, A6 full' noenhanced, 'docs/img/n-vs-e-g0_c.dat' index 9 using 1:2:3 with yerrorlines title 'model kinetic, A2 -, A5 -, A6 drag' noenhanced, 4.7 with lines dt 2 lc rgb 'black' title 'the paper, e = 0.8: 4.7'
