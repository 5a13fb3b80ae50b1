# Figure 4 ("Log-Likelihood with Test Data"): the HMM's test log-likelihood against the
# number of mixture components K, and the Gaussian (least-squares) baseline.
width_px = 800; height_px = 550
load style
set title 'Log-likelihood of the test subjects'
set xlabel 'mixture components K'; set ylabel 'test log-likelihood'
set xtics 1
set key bottom right
set offsets 0.3, 0.3, 0, 0
plot data.'/likelihood.dat' using 1:2 with linespoints ls 1 pt 7 title 'HMM', \
     '' using 1:3 with linespoints ls 2 pt 5 dashtype 2 title 'Gaussian (least squares)'
