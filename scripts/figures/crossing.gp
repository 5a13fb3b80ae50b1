# The closed loop (make closed-loop): three flights past a person who walks across the
# drone's line, from scripts/crossing-demo: replanning as it flies (path-follow, told where
# the person is every period), the open-loop plan made for the person standing where they
# start, and the oracle's, planned knowing the walk. Top: the flights and the walk; middle:
# the distance to the moving head; bottom: the true arousal (the simulator's response).
# `heading` names the scenario (default: the crossing).
width_px = 1100; height_px = 1100
load style
if (!exists("heading")) heading = 'A person walks across the flight: replanning, open loop, oracle'
set multiplot layout 3, 1 title heading
set key outside right
set title 'The flights (x, y) and the walk'
set xlabel 'x (m)'; set ylabel 'y (m)'; set size ratio -1
plot data.'/replanning.dat' using 2:3 with lines ls 1 title 'replanning', \
     data.'/open-loop.dat' using 2:3 with lines ls 2 title 'open loop', \
     data.'/oracle.dat' using 2:3 with lines ls 3 dt 2 title 'oracle', \
     data.'/person.dat' using 2:3 with lines ls 7 lw 3 title 'the walk'
set size noratio
set title 'Distance to the moving head (3 m clearance)'
set xlabel 't (s)'; set ylabel 'distance (m)'; set yrange [0:12]
plot data.'/replanning.dat' using 1:4 with lines ls 1 title 'replanning', \
     data.'/open-loop.dat' using 1:4 with lines ls 2 title 'open loop', \
     data.'/oracle.dat' using 1:4 with lines ls 3 dt 2 title 'oracle', \
     3 with lines ls 7 title 'clearance'
set title 'True arousal (the simulator''s response)'
set ylabel 'arousal (units of y)'; set autoscale y
plot data.'/replanning.dat' using 1:5 with lines ls 1 title 'replanning', \
     data.'/open-loop.dat' using 1:5 with lines ls 2 title 'open loop', \
     data.'/oracle.dat' using 1:5 with lines ls 3 dt 2 title 'oracle'
unset multiplot
