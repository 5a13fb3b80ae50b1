# Figure 7 ("Flight paths generated with the proposed model" / "... with the MSE
# minimization model"): the optimal paths for several b_a with each model, to scale, drawn
# along the flight (y) to the right.
width_px = 1200; height_px = 850
load style
levels = system('cat '.data.'/b-a.txt')
hmm = system('cat '.data.'/hmm-name.txt')
set multiplot layout 2,1 title 'Optimal flight paths for several b_a (person, clearance and obstacles to scale)'
set xlabel 'y (m), along the flight'; set ylabel 'x (m)'
set size ratio -1
set xrange [-42:42]; set yrange [-6:12]
set key outside right
set style fill transparent solid 0.4 noborder
do for [m = 1:2] {
  set title (m == 1 ? 'With the proposed model ('.hmm.')' : 'With the MSE minimisation (least-squares) model')
  file = data.'/paths-'.(m == 1 ? hmm : 'gauss').'.dat'
  plot data.'/obstacles.dat' using 2:1 with filledcurves closed lc rgb '#2ca02c' title 'obstacles', \
       data.'/clearance.dat' using 2:1 with lines ls 7 dashtype 2 title 'clearance', \
       data.'/person.dat' using 2:1 with points pt 7 ps 1.2 lc rgb 'black' title 'person', \
       for [i=1:words(levels)] file index (i - 1) using 2:1 with lines ls i title 'b_a = '.word(levels, i)
}
unset multiplot
