#include "plan/score.hpp"

#include <algorithm>
#include <cmath>

#include "io/csv.hpp"
#include "io/time_axis.hpp"
#include "model/parallel.hpp"
#include "plan/arousal.hpp"
#include "plan/formulation.hpp"
#include "plan/quadrature.hpp"
#include "plan/verify.hpp"

namespace saferoute::plan {
namespace {

// f of one human along the trajectory at normalised time s.
struct ArousalAlong {
  const Problem& problem;
  const ArousalField& field;
  const StateEvaluator& states;
  const Human& human;
  double operator()(double s) const {
    const State x = states.at(s);
    return arousal_seen_by(field, human, x.t_s, to_world(problem, x.position, false),
                           to_world(problem, x.velocity, true));
  }
};

// The largest value on the samples, refined by golden section between its neighbours.
double peak(const ArousalAlong& f, const std::vector<double>& values) {
  const auto count = static_cast<double>(values.size() - 1);
  const auto top = std::max_element(values.begin(), values.end()) - values.begin();
  double a = std::max(0.0, (static_cast<double>(top) - 1.0) / count);
  double b = std::min(1.0, (static_cast<double>(top) + 1.0) / count);
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - ratio * (b - a), d = a + ratio * (b - a), fc = f(c), fd = f(d);
  while (b - a > 1e-12) {
    if (fc > fd) {
      b = d, d = c, fd = fc, c = b - ratio * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + ratio * (b - a), fd = f(d);
    }
  }
  return std::max({values[static_cast<std::size_t>(top)], fc, fd});
}

// The root of f - level between samples a and b (f - level changes sign), by bisection.
double crossing(const ArousalAlong& f, double level, double a, double b) {
  const bool rising = f(a) <= level;
  while (b - a > 1e-12) {
    const double m = 0.5 * (a + b);
    ((f(m) > level) == rising ? b : a) = m;
  }
  return 0.5 * (a + b);
}

// The fraction of [0, 1] where f > level, from the samples and the crossings between them.
double fraction_above(const ArousalAlong& f, const std::vector<double>& values, double level) {
  const auto count = static_cast<double>(values.size() - 1);
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < values.size(); ++i) {
    const double a = static_cast<double>(i) / count, b = static_cast<double>(i + 1) / count;
    const bool in_a = values[i] > level, in_b = values[i + 1] > level;
    if (in_a && in_b) {
      total += b - a;
    } else if (in_a != in_b) {
      const double x = crossing(f, level, a, b);
      total += in_a ? x - a : b - x;
    }
  }
  return total;
}

}  // namespace

PathScore score_path(const Problem& problem, const Trajectory& t, const model::ArousalModel& model,
                     const ScoreSettings& settings) {
  const ArousalField field(model);
  const StateEvaluator states(t);
  const std::vector<KeepOut> zones = keep_outs(problem);  // the humans first
  PathScore score;
  score.duration_s = t.duration_s;
  std::vector<ArousalAlong> along;
  for (std::size_t h = 0; h < problem.humans.size(); ++h) {
    const ArousalAlong f{problem, field, states, problem.humans[h]};
    along.push_back(f);
    std::vector<double> values(kVerificationSamples);
    for (int i = 0; i < kVerificationSamples; ++i)
      values[static_cast<std::size_t>(i)] = f(static_cast<double>(i) / (kVerificationSamples - 1));
    HumanScore s;
    s.min_distance_m = exact_min_distance(zones[h], t);
    s.arousal_integral = t.duration_s * gauss_kronrod(f, 0.0, 1.0, kDensePenaltyRule).value;
    s.arousal_peak = peak(f, values);
    s.time_above_s = t.duration_s * fraction_above(f, values, settings.above);
    score.humans.push_back(s);
  }
  if (settings.gamma > 0.0 && !along.empty()) {
    const auto integrand = [&](double s) {
      double sum = 0.0;
      for (const ArousalAlong& f : along) {
        const double excess = f(s) - settings.threshold;
        if (excess > 0.0) sum += excess * excess;
      }
      return sum;
    };
    score.penalty =
        settings.gamma * t.duration_s * gauss_kronrod(integrand, 0.0, 1.0, kDensePenaltyRule).value;
  }
  score.cost = score.duration_s + score.penalty;
  return score;
}

PathScore score_flight(const Problem& problem, const std::vector<FlightSample>& flight,
                       const model::ArousalModel& model, const ScoreSettings& settings) {
  const ArousalField field(model);
  PathScore score;
  // The step from sample i to i + 1, or 0 across a hole.
  const auto flown_step = [&](std::size_t i) {
    const double dt = flight[i + 1].t_s - flight[i].t_s;
    return dt > settings.max_gap_s ? 0.0 : dt;
  };
  for (std::size_t i = 0; i + 1 < flight.size(); ++i) score.duration_s += flown_step(i);
  const auto trapezoid = [&](const std::vector<double>& f) {
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < flight.size(); ++i)
      sum += 0.5 * (f[i] + f[i + 1]) * flown_step(i);
    return sum;
  };
  std::vector<double> excess_squared(flight.size(), 0.0);
  for (const Human& human : problem.humans) {
    HumanScore s;
    s.min_distance_m = INFINITY;
    std::vector<double> f(flight.size());
    for (std::size_t i = 0; i < flight.size(); ++i) {
      const FlightSample& x = flight[i];
      const double t = x.t_s - flight.front().t_s;
      s.min_distance_m = std::min(s.min_distance_m, (x.position - human.head_at(t)).norm());
      f[i] = arousal_seen_by(field, human, t, x.position, x.velocity);
      const double excess = std::max(0.0, f[i] - settings.threshold);
      excess_squared[i] += excess * excess;
    }
    s.arousal_integral = trapezoid(f);
    s.arousal_peak = *std::max_element(f.begin(), f.end());
    for (std::size_t i = 0; i + 1 < flight.size(); ++i) {
      const double a = f[i] - settings.above, b = f[i + 1] - settings.above;
      const double dt = flown_step(i);
      if (a > 0.0 && b > 0.0)
        s.time_above_s += dt;
      else if ((a > 0.0) != (b > 0.0))
        s.time_above_s += dt * std::max(a, b) / std::abs(a - b);
    }
    score.humans.push_back(s);
  }
  if (settings.gamma > 0.0) score.penalty = settings.gamma * trapezoid(excess_squared);
  score.cost = score.duration_s + score.penalty;
  return score;
}

std::vector<FlightSample> read_flight(const std::string& path) {
  const io::CsvTable table = io::CsvTable::read(path);
  const io::TimeAxis time = io::read_time_axis(table);
  std::vector<FlightSample> flight(table.rows());
  const char* names[2][3] = {{"x_m", "y_m", "z_m"}, {"vx_mps", "vy_mps", "vz_mps"}};
  for (int kind = 0; kind < 2; ++kind) {
    for (int a = 0; a < 3; ++a) {
      const std::vector<double> v =
          table.numbers(names[kind][a], kind == 0 ? io::range::position : io::range::velocity);
      for (std::size_t i = 0; i < v.size(); ++i)
        (kind == 0 ? flight[i].position : flight[i].velocity)(a) = v[i];
    }
  }
  if (flight.size() < 2)
    io::fail_data("a flight needs two samples or more", table.header_location());
  for (std::size_t i = 0; i < flight.size(); ++i) flight[i].t_s = time.t_s[i];
  return flight;
}

FlightGaps flight_gaps(const std::vector<FlightSample>& flight, double max_gap_s) {
  FlightGaps gaps;
  for (std::size_t i = 0; i + 1 < flight.size(); ++i) {
    const double dt = flight[i + 1].t_s - flight[i].t_s;
    if (dt <= max_gap_s) continue;
    ++gaps.count;
    gaps.longest_s = std::max(gaps.longest_s, dt);
  }
  return gaps;
}

std::string scores_csv(const Problem& problem, const std::vector<NamedPath>& paths,
                       const std::vector<NamedScoringModel>& models, const ScoreSettings& settings,
                       int threads) {
  std::vector<io::CsvColumn> columns{{"path", 0},      {"model", 0}, {"duration_s", 6},
                                     {"threshold", 6}, {"gamma", 6}, {"penalty", 0, 9},
                                     {"cost", 6},      {"above", 6}};
  for (std::size_t h = 1; h <= problem.humans.size(); ++h) {
    const std::string n = std::to_string(h);
    columns.push_back({"min_distance_h" + n + "_m", 6});
    columns.push_back({"arousal_integral_h" + n, 6});
    columns.push_back({"arousal_peak_h" + n, 6});
    columns.push_back({"time_above_h" + n + "_s", 6});
  }
  // Each path x model is a lane of its own; the rows are written in order afterwards.
  std::vector<PathScore> scores(paths.size() * models.size());
  model::run_lanes(scores.size(), threads, [&](std::size_t lane) {
    const NamedPath& path = paths[lane / models.size()];
    const model::ArousalModel& m = *models[lane % models.size()].model;
    scores[lane] = path.flight.empty() ? score_path(problem, path.trajectory, m, settings)
                                       : score_flight(problem, path.flight, m, settings);
  });
  io::CsvWriter w(columns);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const NamedPath& p = paths[i];
    for (std::size_t j = 0; j < models.size(); ++j) {
      const NamedScoringModel& m = models[j];
      const PathScore& s = scores[i * models.size() + j];
      w.add(p.name).add(m.name).add(s.duration_s).add(settings.threshold).add(settings.gamma);
      w.add(s.penalty).add(s.cost).add(settings.above);
      for (const HumanScore& h : s.humans)
        w.add(h.min_distance_m).add(h.arousal_integral).add(h.arousal_peak).add(h.time_above_s);
      w.end_row();
    }
  }
  return std::move(w).text();
}

}  // namespace saferoute::plan
