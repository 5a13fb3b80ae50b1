# Figure 2 ("EDA analysis result"): skin conductance, its tonic and phasic parts, and the
# phasic driver of one participant.
width_px = 1100; height_px = 800
load style
set multiplot layout 2,1 title 'EDA decomposition (participant '.system('cat '.data.'/shown.txt').', '.system('cat '.data.'/eda-method.txt').')'
set xlabel 't (s)'
set ylabel 'conductance (uS)'
set key top left
plot data.'/eda.dat' using 1:2 with lines ls 7 lw 2 title 'SC', '' using 1:3 with lines ls 1 title 'tonic', \
     '' using 1:4 with lines ls 2 title 'phasic (SC - tonic)'
set ylabel 'phasic driver (uS/s)'
plot data.'/eda.dat' using 1:5 with lines ls 3 title 'phasic driver'
unset multiplot
