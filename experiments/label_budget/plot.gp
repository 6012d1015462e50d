# Label-budget curve from results.csv (written by summarize.py): mean reward over seeds with its
# 95 % CI against the expert labels used, BC and DAgger. `gnuplot plot.gp` in this folder writes
# label_budget.png; restyle freely.
set datafile separator ','
set key at graph 0.02, graph 0.80 left
set grid
set xlabel 'expert-labelled transitions (mean over seeds)'
set ylabel 'mean evaluation reward (95 % CI over 3 seeds)'
set title 'BC vs DAgger against the expert-label budget (car\_racing, pilot expert, pixels learner)'
set logscale x
set xrange [300:30000]
set yrange [-400:1100]
set arrow from graph 0, first 935.7 to graph 1, first 935.7 nohead dt 2 lc rgb '#2ca02c'
set label 'expert 935.7' at graph 0.80, first 980 tc rgb '#2ca02c'
plot_cmd = "plot '< grep ^bc, results.csv' using 4:5:($5 - $6):($5 + $6) with yerrorlines lw 2 pt 7 lc rgb '#d62728' title 'BC', " . \
           "'< grep ^dagger, results.csv' using 4:5:($5 - $6):($5 + $6) with yerrorlines lw 2 pt 7 lc rgb '#1f77b4' title 'DAgger'"
set terminal pngcairo size 800,480 enhanced font 'DejaVu Sans,10'
set output 'label_budget.png'
eval plot_cmd
