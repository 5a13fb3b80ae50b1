# Figure 3 ("Phasic activation signal induced by the flying robot"): the phasic driver over
# the session, shaded where the robot is beyond 60 m or not in the scene.
width_px = 1100; height_px = 450
load style
stats data.'/eda.dat' using 5 nooutput
top = STATS_max + 0.05 * (STATS_max - STATS_min); bottom = STATS_min - 0.05 * (STATS_max - STATS_min)
set yrange [bottom:top]
set title 'Phasic activation over a session (participant '.system('cat '.data.'/shown.txt').'); shaded: robot beyond 60 m or absent'
set xlabel 't (s)'; set ylabel 'phasic driver (uS/s)'
set key top left
set style fill transparent solid 0.3 noborder
plot data.'/far-mask.dat' using 1:(bottom + $2 * (top - bottom)) with filledcurves y=bottom lc rgb '#aaaaaa' title 'robot beyond 60 m', \
     data.'/eda.dat' using 1:5 with lines ls 1 title 'phasic driver'
