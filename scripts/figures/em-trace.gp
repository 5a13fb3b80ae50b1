# The EM log-likelihood trace of the HMM that plans the paths (never decreasing).
width_px = 800; height_px = 500
load style
set title 'EM: training log-likelihood by iteration ('.system('cat '.data.'/hmm-name.txt').')'
set xlabel 'step (EM iterations and accepted SQUAREM jumps)'; set ylabel 'training log-likelihood'
set key bottom right
plot data.'/em-trace.dat' using 1:2 with linespoints ls 1 pt 7 ps 0.5 title 'log-likelihood'
