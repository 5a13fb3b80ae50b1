# The prediction f of the HMM that plans along a line out of the scene, 45 degrees to both roads, at
# the flights' typical speed: as fitted (bounded extrapolation) and as the bare polynomial.
width_px = 800; height_px = 550
load style
stats data.'/extrapolation-range.txt' using 1 nooutput
low = STATS_max
stats data.'/extrapolation-range.txt' using 2 nooutput
high = STATS_max
stats data.'/extrapolation-range.txt' using 3 nooutput
margin = STATS_max
set title 'Predicted arousal off the training routes'
set xlabel 'distance from the person (m)'; set ylabel 'predicted arousal (units of y)'
set logscale x
set yrange [low - 4 * margin - 2 : high + 4 * margin + 2]
set key top left
set arrow from graph 0, first high + margin to graph 1, first high + margin nohead lc rgb '#999999' dashtype 3
set arrow from graph 0, first low - margin to graph 1, first low - margin nohead lc rgb '#999999' dashtype 3
plot data.'/extrapolation.dat' using 1:2 with lines ls 1 lw 2 title 'bounded extrapolation (as fitted)', \
     '' using 1:3 with lines ls 2 dashtype 2 title 'the bare polynomial (--extrapolation none)', \
     NaN with lines lc rgb '#999999' dashtype 3 title 'training range of the prediction, widened by the margin'
