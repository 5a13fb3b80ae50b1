# The trade-off under the simulator's truth: for each planner's sweep of b_a, the flight
# time against the true arousal integral over the flight and against its true peak. The
# oracle plans with the truth itself: a learned model's point above the oracle's curve at
# the same t_f is its regret.
width_px = 1200; height_px = 520
load style
planners = system('cat '.data.'/planners.txt')
set multiplot layout 1, 2 title "Flight time against the arousal the simulator's people feel (points labelled with b_a)"
set xlabel 't_f (s)'
set key top right
set ylabel 'true arousal integral over the flight (units of y x s)'
plot for [m=1:words(planners)] data.'/front-'.word(planners, m).'.dat' using 1:2 with linespoints ls m pt 7 title word(planners, m), \
     for [m=1:words(planners)] data.'/front-'.word(planners, m).'.dat' using 1:2:4 with labels left offset 0.5, 0.5 font ',8' notitle
set ylabel 'true peak arousal (units of y)'
plot for [m=1:words(planners)] data.'/front-'.word(planners, m).'.dat' using 1:3 with linespoints ls m pt 7 title word(planners, m)
unset multiplot
