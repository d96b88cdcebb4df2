set terminal pngcairo size 900,600 font ',10'
set output 'dense-fluidised.png'
set xlabel 'u / v_t'
set ylabel 'bed height / {/Symbol D}y'
set title 'Fluidised bed (12 packed rows at {/Symbol F}_p = 0.64): expanded height against the fluid velocity'
set key top left
set grid
set xrange [0:1]
set yrange [0:128]
set samples 400
set datafile missing '?'
n = 4.65
phi(u) = u < 0.00864582874 ? 0.64 : (1 - u**(1/n)) / 1
plot 12 * 0.64 / phi(x) with lines lw 2 lc rgb 'black' title 'theory: v_t {/Symbol e}^n = u, H = solids / ({/Symbol f} width)', \
     'dense-fluidised.dat' index 0 using 1:2 with points pt 7 ps 1.3 lc rgb '#c03020' title 'mass-defined top, {/Symbol D}t = 1 {/Symbol t}_p', \
     'dense-fluidised.dat' index 0 using 1:4 with points pt 6 ps 1.8 lc rgb '#20508a' title 'solids / (interior {/Symbol f} width), {/Symbol D}t = 1 {/Symbol t}_p', \
     'dense-fluidised.dat' index 1 using 1:2 with points pt 5 ps 1.3 lc rgb '#c03020' title 'mass-defined top, {/Symbol D}t = 0.1 {/Symbol t}_p', \
     'dense-fluidised.dat' index 1 using 1:4 with points pt 4 ps 1.8 lc rgb '#20508a' title 'solids / (interior {/Symbol f} width), {/Symbol D}t = 0.1 {/Symbol t}_p', \
     'dense-fluidised.dat' index 2 using 1:2 with points pt 9 ps 1.3 lc rgb '#c03020' title 'mass-defined top, {/Symbol D}t = 10 {/Symbol t}_p', \
     'dense-fluidised.dat' index 2 using 1:4 with points pt 8 ps 1.8 lc rgb '#20508a' title 'solids / (interior {/Symbol f} width), {/Symbol D}t = 10 {/Symbol t}_p'
