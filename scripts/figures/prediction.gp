# Figure 5 ("Prediction"): f_beta(x) of the HMM and of least squares against the
# normalised phasic activation over the whole test data, and a close look at one event.
width_px = 1100; height_px = 850
load style
set multiplot layout 2,1 title 'Prediction of the normalised phasic activation (test subjects)'
set title 'All test samples (in order: subject by subject, flight by flight)'
set xlabel 'sample'; set ylabel 'y (normalised)'
set key top right
plot data.'/prediction-all.dat' using 1:2 with lines ls 7 title 'y', '' using 1:3 with lines ls 1 title 'HMM f_{/Symbol b}(x)', \
     '' using 1:4 with lines ls 2 title 'least squares'
set title 'One flight, '.system('cat '.data.'/event-subject.txt')
set xlabel 't (s)'
plot data.'/prediction-event.dat' using 1:2 with lines ls 7 title 'y', '' using 1:3 with lines ls 1 title 'HMM f_{/Symbol b}(x)', \
     '' using 1:4 with lines ls 2 title 'least squares'
unset multiplot
