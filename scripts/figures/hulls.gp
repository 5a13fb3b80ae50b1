# Figure 6 ("Convex hulls (gray) containing the flight path"): a planned Bernstein curve,
# its control polygon and the convex hulls of its pieces after de Casteljau subdivision.
# Drawn along the flight (y) to the right; x is stretched so that the thin hulls show.
width_px = 1200; height_px = 500
load style
set title 'A planned path (the lowest b_a), its control points, and the convex hulls (gray) of its 4 pieces after subdivision'
set xlabel 'y (m), along the flight'; set ylabel 'x (m), stretched'
set xrange [-42:42]; set yrange [-2.5:5.5]
set key outside right
set style fill transparent solid 0.45 border lc rgb '#666666'
plot data.'/hulls.dat' using 2:1 with filledcurves closed lc rgb '#999999' title 'hulls', \
     data.'/hulls-control.dat' using 2:1 with linespoints ls 7 pt 6 title 'control points', \
     data.'/hulls-curve.dat' using 2:1 with lines ls 1 lw 2 title 'path', \
     data.'/obstacles.dat' using 2:1 with filledcurves closed lc rgb '#2ca02c' fs solid 0.4 noborder title 'obstacles', \
     data.'/clearance.dat' using 2:1 with lines ls 2 dashtype 2 title 'clearance', \
     data.'/person.dat' using 2:1 with points pt 7 ps 1.2 lc rgb 'black' title 'person'
