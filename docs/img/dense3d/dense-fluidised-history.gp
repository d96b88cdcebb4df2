set terminal pngcairo size 1000,990 font ',9'
set output 'dense-fluidised-history.png'
set multiplot layout 3,1
set key outside right
set grid
set xlabel 't / {/Symbol t}_p'
set ylabel 'top / {/Symbol D}y'
set yrange [0:128]
set title 'Fluidised bed, {/Symbol D}t = 1 {/Symbol t}_p: the top (h_{1/2} at the theory''s {/Symbol f}, + {/Symbol D}y/2) against time; dashed: the theory''s H'
plot 'dense-fluidised-history.dat' index 0 using 1:2 with lines lw 1.5 lc rgb '#7f7f7f' title 'u = 0.00432 v_t', '' index 0 using 1:3 with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-history.dat' index 1 using 1:2 with lines lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', '' index 1 using 1:3 with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-history.dat' index 2 using 1:2 with lines lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', '' index 2 using 1:3 with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-history.dat' index 3 using 1:2 with lines lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', '' index 3 using 1:3 with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-history.dat' index 4 using 1:2 with lines lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', '' index 4 using 1:3 with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-history.dat' index 5 using 1:2 with lines lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t'
set title 'Fluidised bed, {/Symbol D}t = 0.1 {/Symbol t}_p: the top (h_{1/2} at the theory''s {/Symbol f}, + {/Symbol D}y/2) against time; dashed: the theory''s H'
plot 'dense-fluidised-history.dat' index 6 using 1:2 with lines lw 1.5 lc rgb '#7f7f7f' title 'u = 0.00432 v_t', '' index 6 using 1:3 with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-history.dat' index 7 using 1:2 with lines lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', '' index 7 using 1:3 with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-history.dat' index 8 using 1:2 with lines lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', '' index 8 using 1:3 with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-history.dat' index 9 using 1:2 with lines lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', '' index 9 using 1:3 with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-history.dat' index 10 using 1:2 with lines lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', '' index 10 using 1:3 with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-history.dat' index 11 using 1:2 with lines lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t'
set title 'Fluidised bed, {/Symbol D}t = 10 {/Symbol t}_p: the top (h_{1/2} at the theory''s {/Symbol f}, + {/Symbol D}y/2) against time; dashed: the theory''s H'
plot 'dense-fluidised-history.dat' index 12 using 1:2 with lines lw 1.5 lc rgb '#7f7f7f' title 'u = 0.00432 v_t', '' index 12 using 1:3 with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-history.dat' index 13 using 1:2 with lines lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', '' index 13 using 1:3 with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-history.dat' index 14 using 1:2 with lines lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', '' index 14 using 1:3 with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-history.dat' index 15 using 1:2 with lines lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', '' index 15 using 1:3 with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-history.dat' index 16 using 1:2 with lines lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', '' index 16 using 1:3 with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-history.dat' index 17 using 1:2 with lines lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t'
unset multiplot
