# Figure 1 ("Test events and flight paths"): the six flights seen from above, and the robot
# relative to the participant's head over one session (parked 150 m out while absent).
width_px = 1200; height_px = 900
load style
set multiplot layout 2,2 title 'Test events and flight paths (participant '.system('cat '.data.'/shown.txt').')'
set title 'Flights seen from above'
set xlabel 'x (m), along the forward road'; set ylabel 'y (m)'
set size ratio -1
set xrange [-160:160]; set yrange [-160:160]
set xtics 50; set ytics 50
set key outside right
plot for [i=0:5] data.'/flights-top.dat' index i with lines ls (i + 1) title word(system('cat '.data.'/flight-names.txt'), i + 1), \
     data.'/head.dat' with points pt 7 ps 1.2 lc rgb 'black' title 'participant'
set size noratio
set autoscale
set xtics autofreq; set ytics autofreq
set key inside top right
set title 'Distance to the head'
set xlabel 't (s)'; set ylabel 'd (m)'
plot data.'/session.dat' using 1:2 with lines ls 1 title 'd', 60 with lines ls 7 dashtype 2 title '60 m'
set title 'Position relative to the head'
set ylabel 'm'
plot data.'/session.dat' using 1:4 with lines ls 1 title 'x', '' using 1:5 with lines ls 2 title 'y', \
     '' using 1:6 with lines ls 3 title 'z'
set title 'Velocity relative to the head'
set ylabel 'm/s'
plot data.'/session.dat' using 1:7 with lines ls 1 title 'v_x', '' using 1:8 with lines ls 2 title 'v_y', \
     '' using 1:9 with lines ls 3 title 'v_z', '' using 1:3 with lines ls 4 title 'd-dot'
unset multiplot
