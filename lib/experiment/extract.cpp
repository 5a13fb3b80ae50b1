#include "experiment/extract.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "io/csv.hpp"
#include "signal/resample.hpp"

namespace saferoute::experiment {
namespace {

using features::FeatureVector;
using features::Vec3;

struct Kinematics {  // position and velocity at grid points
  std::vector<Vec3<double>> position, velocity;
};

// Smoothed position and velocity of a track at `times` (all inside the track's span).
Kinematics track_kinematics(const PositionTrack& track, const std::vector<double>& times,
                            const signal::LocalPolynomialOptions& smoothing) {
  Kinematics k{std::vector<Vec3<double>>(times.size()), std::vector<Vec3<double>>(times.size())};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    signal::ValueAndRate fit;
    try {
      fit = signal::local_polynomial_fit(track.time.t_s, track.position_m[axis], times, smoothing);
    } catch (const std::invalid_argument& e) {
      io::fail_data(std::string("too few samples to estimate velocity: ") + e.what(),
                    {track.time.source});
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
      k.position[i][axis] = fit.value[i];
      k.velocity[i][axis] = fit.rate[i];
    }
  }
  return k;
}

// Grid points of one flight that the robot track covers; checks the coverage.
std::vector<double> flight_grid(const Event& event, const PositionTrack& robot,
                                const ExtractOptions& o) {
  const TimeAxis& axis = robot.time;
  const auto first = std::lower_bound(axis.t_s.begin(), axis.t_s.end(), event.start_s);
  const auto last = std::upper_bound(axis.t_s.begin(), axis.t_s.end(), event.end_s);
  if (first == last || *first - event.start_s > o.max_gap_s ||
      event.end_s - *(last - 1) > o.max_gap_s) {
    io::fail_data("the robot track does not cover flight '" + event.flight + "' (" +
                      io::format_fixed(event.start_s, 3) + " s to " +
                      io::format_fixed(event.end_s, 3) + " s)",
                  {axis.source});
  }
  check_no_gap(axis, o.max_gap_s, event.start_s, event.end_s);
  return signal::uniform_grid(*first, *(last - 1), o.rate_hz);
}

bool inside(double t, const TimeAxis& axis) {
  return t >= axis.t_s.front() && t <= axis.t_s.back();
}

void normalise(Samples& s, Normalisation how) {
  if (how == Normalisation::none) return;
  double mean = 0.0;
  for (double v : s.y) mean += v;
  mean /= static_cast<double>(s.y.size());
  double ss = 0.0;
  for (double v : s.y) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / static_cast<double>(s.y.size()));
  if (!(sd > 0.0))
    io::fail_data("the phasic signal is constant over the samples: cannot normalise it");
  s.y_scale = sd;
  for (double& v : s.y) v /= sd;
}

}  // namespace

Samples extract_samples(const SessionInputs& in, const ExtractOptions& o) {
  if (!(o.rate_hz > 0.0)) throw std::invalid_argument("extract_samples: rate must be positive");
  const TimeAxis& phasic = in.phasic.time;
  check_no_gap(phasic, o.max_gap_s, -INFINITY, INFINITY);

  // Grid times with the robot present, then (optionally) the parked ones.
  Samples s;
  s.subject = in.subject;
  std::vector<double> robot_times;
  for (const Event& e : in.events) {
    for (double t : flight_grid(e, in.robot, o)) {
      if (inside(t, phasic)) {
        robot_times.push_back(t);
      } else {
        ++s.uncovered;
      }
    }
  }
  const Kinematics robot = track_kinematics(in.robot, robot_times, o.smoothing);
  struct Point {
    double t;
    Vec3<double> position, velocity;
  };
  std::vector<Point> points;
  for (std::size_t i = 0; i < robot_times.size(); ++i) {
    points.push_back({robot_times[i], robot.position[i], robot.velocity[i]});
  }
  if (o.absent == AbsentRobot::park) {
    const double first_flight = in.events.empty() ? INFINITY : in.events.front().start_s;
    for (double t : signal::uniform_grid(phasic.t_s.front(), phasic.t_s.back(), o.rate_hz)) {
      const bool in_flight = std::any_of(in.events.begin(), in.events.end(), [&](const Event& e) {
        return t >= e.start_s && t <= e.end_s;
      });
      if (in_flight || (!o.keep_baseline && t < first_flight)) continue;
      points.push_back({t, o.park_position_m, {0.0, 0.0, 0.0}});
    }
    std::sort(points.begin(), points.end(),
              [](const Point& a, const Point& b) { return a.t < b.t; });
  }
  if (points.empty()) {
    io::fail_data("no samples: the robot track, the flight events and the phasic signal (" +
                      phasic.source + ") do not overlap in time",
                  {in.robot.time.source});
  }
  for (const Point& p : points) s.t_s.push_back(p.t);

  Kinematics head{std::vector<Vec3<double>>(points.size(), in.head_position_m),
                  std::vector<Vec3<double>>(points.size(), {0.0, 0.0, 0.0})};
  if (in.head) {
    if (!inside(s.t_s.front(), in.head->time) || !inside(s.t_s.back(), in.head->time)) {
      io::fail_data("the head track does not cover the samples (" +
                        io::format_fixed(s.t_s.front(), 3) + " s to " +
                        io::format_fixed(s.t_s.back(), 3) + " s)",
                    {in.head->time.source});
    }
    check_no_gap(in.head->time, o.max_gap_s, s.t_s.front(), s.t_s.back());
    head = track_kinematics(*in.head, s.t_s, o.smoothing);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    s.x.push_back(features::compute_features<double>(points[i].position, points[i].velocity,
                                                     head.position[i], head.velocity[i]));
  }
  // The phasic signal's mean over each grid cell: keeps the area of short SCR bursts when
  // going down from the EDA rate, rather than picking single samples (which aliases).
  s.y = signal::interval_mean(phasic.t_s, in.phasic.value, s.t_s, 1.0 / o.rate_hz);
  normalise(s, o.normalise);
  return s;
}

std::string samples_to_csv(const Samples& s) {
  std::vector<io::CsvColumn> columns{{"subject", 0}, {"t_s", 6}};
  for (std::string_view name : features::kFeatureNames) columns.push_back({std::string(name), 5});
  columns.push_back({"y", 6});
  io::CsvWriter w(columns);
  w.comment(
      "y = phasic / " + io::format_fixed(s.y_scale, 9) +
      (s.y_scale == 1.0 ? " (not normalised)" : " (its standard deviation over these samples)"));
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    w.add(s.subject).add(s.t_s[i]);
    for (double v : s.x[i]) w.add(v);
    w.add(s.y[i]);
    w.end_row();
  }
  return w.text();
}

}  // namespace saferoute::experiment
