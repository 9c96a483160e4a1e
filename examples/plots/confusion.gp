# The style classifier's confusion on generated motion (paper Fig. 12's question, asked of a
# classifier): rows the intended style, columns the recognised one, shaded by the row's
# share, with the counts. From confusion.dat and confusion.tics (paper_table.py writes them).
# usage: gnuplot -e "out='confusion.png'; data='confusion.dat'; tics='confusion.tics'" confusion.gp
set terminal pngcairo size 720,640 noenhanced font ",10"
set output out
set title "Style recognised in generated motion (counts; shade: share of the intended style)"
set xlabel "recognised style"
set ylabel "intended style"
load tics
set cbrange [0:1]
set palette defined (0 "white", 1 "#2166ac")
set size ratio -1
unset key
plot data using 1:2:3 with image, '' using 1:2:(sprintf("%d", $4)) with labels
