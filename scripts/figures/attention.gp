# The decoded attention state of one test subject against the simulator's truth.
width_px = 1100; height_px = 450
load style
set title 'Attention of '.system('cat '.data.'/attention-subject.txt').': Viterbi against the simulator''s truth'
set xlabel 't (s)'; set ylabel 'attentive'
set yrange [-0.1:1.6]; set ytics ('distracted' 0, 'attentive' 1)
set key top right
plot data.'/attention.dat' using 1:($3 * 1.0) with steps ls 7 lw 4 title 'truth', \
     '' using 1:($2 * 0.9) with steps ls 1 title 'decoded (x 0.9)', '' using 1:4 with lines ls 2 lw 0.8 title 'P(attentive)'
