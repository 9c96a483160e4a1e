# The style codes of the test clips on their first two principal components, coloured by
# style (paper Fig. 9), from style-codes.dat (paper_table.py writes it).
# usage: gnuplot -e "out='style-codes.png'; data='style-codes.dat'" style_codes.gp
set terminal pngcairo size 760,620 noenhanced font ",10"
set output out
set title "Style codes of the test clips (latents averaged over time), principal components"
set xlabel "first component"
set ylabel "second component"
set key outside right
set grid
stats data using 1 nooutput
plot for [i=0:STATS_blocks-1] data index i using 1:2 with points pt 7 ps 1.4 title columnheader(1)
