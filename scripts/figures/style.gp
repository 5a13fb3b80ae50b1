# Shared look of every figure. Each script sets width_px and height_px, then loads this
# file; gnuplot is called with data (the plot-data folder), out (the path without
# extension) and format ('png' for the README, 'pdf' for papers).
if (format eq 'png') {
  set terminal pngcairo size width_px, height_px font 'Sans,11' linewidth 1.2
  set output out.'.png'
} else {
  set terminal pdfcairo size width_px / 100.0, height_px / 100.0 font 'Sans,9'
  set output out.'.pdf'
}
set key box opaque samplen 2
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set style line 1 lc rgb '#1f77b4' lw 1.5
set style line 2 lc rgb '#d62728' lw 1.5
set style line 3 lc rgb '#2ca02c' lw 1.5
set style line 4 lc rgb '#9467bd' lw 1.5
set style line 5 lc rgb '#ff7f0e' lw 1.5
set style line 6 lc rgb '#8c564b' lw 1.5
set style line 7 lc rgb '#7f7f7f' lw 1.0
