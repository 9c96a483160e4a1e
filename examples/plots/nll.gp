# Train and test NLL per frame against the training step, one line a series of nll.dat
# (paper_table.py writes it). usage: gnuplot -e "out='nll.png'; data='nll.dat'" nll.gp
set terminal pngcairo size 900,560 noenhanced font ",10"
set output out
set title "NLL per modelled frame (nats, normalised units): training (noisy contexts, smoothed over 200 steps) and test"
set xlabel "training step"
set ylabel "NLL per frame"
set key top right
set grid
stats data using 1 nooutput
# Blocks come in pairs, train then test, of one model: one colour a model, the test line thicker.
plot for [i=0:STATS_blocks-1:2] data index i using 1:2 with lines lc (int(i / 2) + 1) lw 1 dt 3 \
       title columnheader(1), \
     for [i=1:STATS_blocks-1:2] data index i using 1:2 with lines lc (int(i / 2) + 1) lw 2.5 title columnheader(1)
