set terminal pngcairo size 1000,900 font ',10'
set output 'dense-fronts.png'
set datafile missing '?'
set multiplot layout 2,1
set xlabel 't / {/Symbol t}_p'
set ylabel 'top front h_{1/2} / {/Symbol D}y'
set title 'Settling column: the top front (half a cell of {/Symbol f}_0 above it) against time; dashed: Richardson-Zaki, H - {/Symbol D}y/2 - v_t {/Symbol e}_0^n t'
set key outside right font ',9'
set grid
set yrange [0:128]
plot 'dense-fronts.dat' index 0 using 1:2 with points pt 6 ps 0.8 lc rgb '#1f77b4' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 0.01 {/Symbol t}_p', \
     'dense-fronts.dat' index 1 using 1:2 with points pt 4 ps 0.8 lc rgb '#ff7f0e' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 0.1 {/Symbol t}_p', \
     'dense-fronts.dat' index 2 using 1:2 with points pt 8 ps 0.8 lc rgb '#2ca02c' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 1 {/Symbol t}_p', \
     'dense-fronts.dat' index 3 using 1:2 with points pt 12 ps 0.8 lc rgb '#d62728' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 10 {/Symbol t}_p', \
     'dense-fronts.dat' index 4 using 1:2 with points pt 6 ps 0.8 lc rgb '#9467bd' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 0.01 {/Symbol t}_p', \
     'dense-fronts.dat' index 5 using 1:2 with points pt 4 ps 0.8 lc rgb '#8c564b' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 0.1 {/Symbol t}_p', \
     'dense-fronts.dat' index 6 using 1:2 with points pt 8 ps 0.8 lc rgb '#e377c2' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 1 {/Symbol t}_p', \
     'dense-fronts.dat' index 7 using 1:2 with points pt 12 ps 0.8 lc rgb '#7f7f7f' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 10 {/Symbol t}_p', \
     (x <= 1762.77 ? 128 - 0.5 - 0.0612671486 * x : 1/0) with lines lw 1.5 dt 2 lc rgb 'black' title 'Richardson-Zaki, {/Symbol f}_0 = 0.1', \
     (x <= 3571.11 ? 128 - 0.5 - 0.0190417073 * x : 1/0) with lines lw 1.5 dt 2 lc rgb 'black' title 'Richardson-Zaki, {/Symbol f}_0 = 0.3'
set title 'the same, minus the Richardson-Zaki line, up to t_{meet}'
set ylabel '(h_{1/2} - (H - {/Symbol D}y/2 - v_s t)) / {/Symbol D}y'
set autoscale y
plot 'dense-fronts.dat' index 0 using 1:3 with points pt 6 ps 0.8 lc rgb '#1f77b4' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 0.01 {/Symbol t}_p', \
     'dense-fronts.dat' index 1 using 1:3 with points pt 4 ps 0.8 lc rgb '#ff7f0e' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 0.1 {/Symbol t}_p', \
     'dense-fronts.dat' index 2 using 1:3 with points pt 8 ps 0.8 lc rgb '#2ca02c' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 1 {/Symbol t}_p', \
     'dense-fronts.dat' index 3 using 1:3 with points pt 12 ps 0.8 lc rgb '#d62728' title '{/Symbol f}_0 = 0.1, {/Symbol D}t = 10 {/Symbol t}_p', \
     'dense-fronts.dat' index 4 using 1:3 with points pt 6 ps 0.8 lc rgb '#9467bd' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 0.01 {/Symbol t}_p', \
     'dense-fronts.dat' index 5 using 1:3 with points pt 4 ps 0.8 lc rgb '#8c564b' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 0.1 {/Symbol t}_p', \
     'dense-fronts.dat' index 6 using 1:3 with points pt 8 ps 0.8 lc rgb '#e377c2' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 1 {/Symbol t}_p', \
     'dense-fronts.dat' index 7 using 1:3 with points pt 12 ps 0.8 lc rgb '#7f7f7f' title '{/Symbol f}_0 = 0.3, {/Symbol D}t = 10 {/Symbol t}_p', \
     (x <= 1762.77 ? 0 : 1/0) with lines lw 1.5 dt 2 lc rgb 'black' notitle, \
     (x <= 3571.11 ? 0 : 1/0) with lines lw 1.5 dt 2 lc rgb 'black' notitle
unset multiplot
