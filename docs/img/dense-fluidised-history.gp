set terminal pngcairo size 900,600 font ',10'
set output 'dense-fluidised-history.png'
set xlabel 't / {/Symbol t}_p'
set ylabel 'top / {/Symbol D}y (h_{1/2} at the theory''s {/Symbol f}, + {/Symbol D}y/2)'
set title 'Fluidised bed, {/Symbol D}t = 1 {/Symbol t}_p: the top against time; dashed: the theory''s H'
set key outside right
set grid
set yrange [0:128]
plot 'dense-fluidised-history.dat' index 0 using 1:2 with lines lw 1.5 lc rgb '#7f7f7f' title 'u = 0.0376 v_t', '' index 0 using 1:3 with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-history.dat' index 1 using 1:2 with lines lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', '' index 1 using 1:3 with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-history.dat' index 2 using 1:2 with lines lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', '' index 2 using 1:3 with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-history.dat' index 3 using 1:2 with lines lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', '' index 3 using 1:3 with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-history.dat' index 4 using 1:2 with lines lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', '' index 4 using 1:3 with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-history.dat' index 5 using 1:2 with lines lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t', '' index 5 using 1:3 with lines dt 2 lc rgb '#9467bd' notitle
