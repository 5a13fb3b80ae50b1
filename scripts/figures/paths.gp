# Figure 7 ("Flight paths generated with the proposed model" / "... with the MSE
# minimization model"), and the oracle's (planned with the simulator's truth) when the
# study has one: per planner the lateral offset of the path from the straight route
# against the distance along it, for every b_a (a tenth of a metre shows); last, the
# paths for the lowest b_a to scale, with the person, the clearance and the obstacles.
levels = system('cat '.data.'/b-a.txt')
planners = system('cat '.data.'/planners.txt')
panels = words(planners) + 1
width_px = 1200; height_px = 330 * panels
load style
set multiplot layout panels, 1 title 'Optimal flight paths for several b_a'
set key outside right
name(m) = m eq 'gauss' ? 'the MSE minimisation (least-squares) model' : \
          (m eq 'truth' ? "the simulator's true response (the oracle)" : 'the proposed model ('.m.')')
set xlabel 'distance along the straight route (m)'; set ylabel 'lateral offset (m, + left)'
do for [m = 1:words(planners)] {
  set title 'With '.name(word(planners, m))
  plot data.'/offsets-'.word(planners, m).'.dat' index 0 using 1:2 with lines ls 1 title 'b_a = '.word(levels, 1), \
       for [i=2:words(levels)] '' index (i - 1) using 1:2 with lines ls i title 'b_a = '.word(levels, i), \
       data.'/person-route.dat' using 1:2 with points pt 7 ps 1.2 lc rgb 'black' title 'person'
}
set title 'To scale: each planner at b_a = '.word(levels, words(levels)).' (person, clearance and obstacles)'
set xlabel 'y (m), along the flight'; set ylabel 'x (m)'
set size ratio -1
set xrange [-42:42]; set yrange [-6:16]
set style fill transparent solid 0.4 noborder
last = words(levels) - 1
plot data.'/obstacles.dat' using 2:1 with filledcurves closed lc rgb '#2ca02c' title 'obstacles', \
     data.'/clearance.dat' using 2:1 with lines ls 7 dashtype 2 title 'clearance', \
     data.'/person.dat' using 2:1 with points pt 7 ps 1.2 lc rgb 'black' title 'person', \
     for [m=1:words(planners)] data.'/paths-'.word(planners, m).'.dat' index last using 2:1 with lines ls m title word(planners, m)
unset multiplot
