# The long drive's time per scan and resident memory over the drive, from bench/long_drive's CSV.
#   gnuplot -e "csv='long_drive.csv'; out='docs/figures/long_drive.svg'" bench/long_drive.gp
set terminal svg size 800,360 font "sans,12" background rgb "white"
set output out
set datafile separator ","
set key top left
set xlabel "drive time (min)"
set ylabel "ms per scan (mean of 100 scans)"
set y2label "resident memory (MB)"
set ytics nomirror
set y2tics
set yrange [0:*]
set y2range [0:2048]
set grid
plot csv every ::1 using ($2/60):3 with lines lw 1.5 lc rgb "#1f77b4" title "ms per scan", \
     csv every ::1 using ($2/60):4 axes x1y2 with lines lw 2 lc rgb "#d62728" title "resident memory (MB)"
