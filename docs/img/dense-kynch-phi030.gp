set terminal pngcairo size 900,600 font ',10'
set output 'dense-kynch-phi030.png'
set xlabel 'height / {/Symbol D}y'
set ylabel 'volume fraction {/Symbol f} (mean of the row)'
set title "Settling column, {/Symbol f}_0 = 0.3, {/Symbol D}t = 1 {/Symbol t}_p: {/Symbol f} against height (Kynch); t_{meet} = 1919 {/Symbol t}_p"
set key outside right
set grid
set yrange [0:0.7]
set xrange [0:128]
plot 0.64 with lines dt 2 lc rgb 'black' title '{/Symbol F}_p', \
     'dense-kynch-phi030.dat' index 0 using 1:2 with steps lw 1.5 title 't = 0 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 1 using 1:2 with steps lw 1.5 title 't = 384 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 2 using 1:2 with steps lw 1.5 title 't = 768 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 3 using 1:2 with steps lw 1.5 title 't = 1152 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 4 using 1:2 with steps lw 1.5 title 't = 1535 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 5 using 1:2 with steps lw 1.5 title 't = 1919 {/Symbol t}_p'
