set terminal pngcairo size 1200,800 font ',9'
set output 'dense-kynch-phi030.png'
set multiplot layout 2,2 title "Settling column, {/Symbol f}_0 = 0.3: the mean {/Symbol f} of each row against height (Kynch), at 0, 1/4, 1/2, 3/4 and 1 t_{meet} and at the end"
set xlabel 'height / {/Symbol D}y'
set ylabel '{/Symbol f}'
set key top right font ',8'
set grid
set yrange [0:0.7]
set title '{/Symbol D}t = 0.01 {/Symbol t}_p, t_{meet} = 3571 {/Symbol t}_p'
set xrange [0:128]
plot 0.64 with lines dt 2 lc rgb 'black' title '{/Symbol F}_p', \
     'dense-kynch-phi030.dat' index 0 using 1:2 with steps lw 1.2 title 't = 0 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 1 using 1:2 with steps lw 1.2 title 't = 893 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 2 using 1:2 with steps lw 1.2 title 't = 1786 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 3 using 1:2 with steps lw 1.2 title 't = 2678 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 4 using 1:2 with steps lw 1.2 title 't = 3571 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 5 using 1:2 with steps lw 1.2 title 't = 5397 {/Symbol t}_p (end)'
set title '{/Symbol D}t = 0.1 {/Symbol t}_p, t_{meet} = 3571 {/Symbol t}_p'
set xrange [0:128]
plot 0.64 with lines dt 2 lc rgb 'black' title '{/Symbol F}_p', \
     'dense-kynch-phi030.dat' index 6 using 1:2 with steps lw 1.2 title 't = 0 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 7 using 1:2 with steps lw 1.2 title 't = 893 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 8 using 1:2 with steps lw 1.2 title 't = 1786 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 9 using 1:2 with steps lw 1.2 title 't = 2678 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 10 using 1:2 with steps lw 1.2 title 't = 3571 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 11 using 1:2 with steps lw 1.2 title 't = 5397 {/Symbol t}_p (end)'
set title '{/Symbol D}t = 1 {/Symbol t}_p, t_{meet} = 3571 {/Symbol t}_p'
set xrange [0:128]
plot 0.64 with lines dt 2 lc rgb 'black' title '{/Symbol F}_p', \
     'dense-kynch-phi030.dat' index 12 using 1:2 with steps lw 1.2 title 't = 0 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 13 using 1:2 with steps lw 1.2 title 't = 893 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 14 using 1:2 with steps lw 1.2 title 't = 1786 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 15 using 1:2 with steps lw 1.2 title 't = 2678 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 16 using 1:2 with steps lw 1.2 title 't = 3571 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 17 using 1:2 with steps lw 1.2 title 't = 5397 {/Symbol t}_p (end)'
set title '{/Symbol D}t = 10 {/Symbol t}_p, t_{meet} = 3571 {/Symbol t}_p'
set xrange [0:128]
plot 0.64 with lines dt 2 lc rgb 'black' title '{/Symbol F}_p', \
     'dense-kynch-phi030.dat' index 18 using 1:2 with steps lw 1.2 title 't = 0 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 19 using 1:2 with steps lw 1.2 title 't = 890 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 20 using 1:2 with steps lw 1.2 title 't = 1790 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 21 using 1:2 with steps lw 1.2 title 't = 2680 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 22 using 1:2 with steps lw 1.2 title 't = 3570 {/Symbol t}_p', \
     'dense-kynch-phi030.dat' index 23 using 1:2 with steps lw 1.2 title 't = 5400 {/Symbol t}_p (end)'
unset multiplot
