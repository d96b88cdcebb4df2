set terminal pngcairo size 1000,990 font ',9'
set output 'dense-fluidised-profiles.png'
set multiplot layout 3,1
set key outside right
set grid
set xlabel 'height / {/Symbol D}y'
set ylabel '{/Symbol f} (mean of the row)'
set yrange [0:0.7]
set xrange [0:128]
set title 'Fluidised bed, {/Symbol D}t = 1 {/Symbol t}_p: {/Symbol f} against height at the end; dashed: the theory''s {/Symbol f} up to its H'
plot 'dense-fluidised-profiles.dat' index 0 using 1:2 with steps lw 1.5 lc rgb '#7f7f7f' title 'u = 0.00432 v_t', (x <= 12 ? 0.64 : 1/0) with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-profiles.dat' index 1 using 1:2 with steps lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', (x <= 22.9247108 ? 0.335009678 : 1/0) with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-profiles.dat' index 2 using 1:2 with steps lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', (x <= 33.6673228 ? 0.228114366 : 1/0) with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-profiles.dat' index 3 using 1:2 with steps lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', (x <= 55.4568909 ? 0.138485946 : 1/0) with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-profiles.dat' index 4 using 1:2 with steps lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', (x <= 104.013865 ? 0.0738363101 : 1/0) with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-profiles.dat' index 5 using 1:2 with steps lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t'
set title 'Fluidised bed, {/Symbol D}t = 0.1 {/Symbol t}_p: {/Symbol f} against height at the end; dashed: the theory''s {/Symbol f} up to its H'
plot 'dense-fluidised-profiles.dat' index 6 using 1:2 with steps lw 1.5 lc rgb '#7f7f7f' title 'u = 0.00432 v_t', (x <= 12 ? 0.64 : 1/0) with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-profiles.dat' index 7 using 1:2 with steps lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', (x <= 22.9247108 ? 0.335009678 : 1/0) with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-profiles.dat' index 8 using 1:2 with steps lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', (x <= 33.6673228 ? 0.228114366 : 1/0) with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-profiles.dat' index 9 using 1:2 with steps lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', (x <= 55.4568909 ? 0.138485946 : 1/0) with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-profiles.dat' index 10 using 1:2 with steps lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', (x <= 104.013865 ? 0.0738363101 : 1/0) with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-profiles.dat' index 11 using 1:2 with steps lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t'
set title 'Fluidised bed, {/Symbol D}t = 10 {/Symbol t}_p: {/Symbol f} against height at the end; dashed: the theory''s {/Symbol f} up to its H'
plot 'dense-fluidised-profiles.dat' index 12 using 1:2 with steps lw 1.5 lc rgb '#7f7f7f' title 'u = 0.00432 v_t', (x <= 12 ? 0.64 : 1/0) with lines dt 2 lc rgb '#7f7f7f' notitle, \
     'dense-fluidised-profiles.dat' index 13 using 1:2 with steps lw 1.5 lc rgb '#1f77b4' title 'u = 0.15 v_t', (x <= 22.9247108 ? 0.335009678 : 1/0) with lines dt 2 lc rgb '#1f77b4' notitle, \
     'dense-fluidised-profiles.dat' index 14 using 1:2 with steps lw 1.5 lc rgb '#ff7f0e' title 'u = 0.3 v_t', (x <= 33.6673228 ? 0.228114366 : 1/0) with lines dt 2 lc rgb '#ff7f0e' notitle, \
     'dense-fluidised-profiles.dat' index 15 using 1:2 with steps lw 1.5 lc rgb '#2ca02c' title 'u = 0.5 v_t', (x <= 55.4568909 ? 0.138485946 : 1/0) with lines dt 2 lc rgb '#2ca02c' notitle, \
     'dense-fluidised-profiles.dat' index 16 using 1:2 with steps lw 1.5 lc rgb '#d62728' title 'u = 0.7 v_t', (x <= 104.013865 ? 0.0738363101 : 1/0) with lines dt 2 lc rgb '#d62728' notitle, \
     'dense-fluidised-profiles.dat' index 17 using 1:2 with steps lw 1.5 lc rgb '#9467bd' title 'u = 1.2 v_t'
unset multiplot
