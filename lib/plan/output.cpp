#include "plan/output.hpp"

#include <algorithm>

#include "io/csv.hpp"
#include "io/log.hpp"
#include "io/version.hpp"

namespace saferoute::plan {
namespace {

io::Json measured(const Measured& m) {
  return {{"sampled", m.sampled}, {"exact", m.exact}};
}

io::Json optional_number(const std::optional<double>& v) {
  return v ? io::Json(*v) : io::Json(nullptr);
}

io::Json attempt_json(const Attempt& a) {
  return {{"start", a.start},
          {"degree", a.degree},
          {"status", termination_name(a.termination)},
          {"message", a.message},
          {"usable", a.usable()},
          {"iterations", a.iterations},
          {"solve_time_s", a.solve_time_s},
          {"evaluation_time_s", a.evaluation_time_s},
          {"cost", a.cost.total}};
}

io::Json verification_json(const Problem& p, const Verification& v) {
  io::Json humans = io::Json::array(), obstacles = io::Json::array();
  for (std::size_t i = 0; i < v.keep_outs.size(); ++i) {
    const KeepOutCheck& k = v.keep_outs[i];
    if (i < p.humans.size()) {
      io::Json human = {{"clearance_m", k.radius_m},
                        {"min_distance_m", measured(k.distance_m)},
                        {"max_arousal", optional_number(k.max_arousal)}};
      if (k.outside_support) {
        human["support"] = {{"outside_fraction", *k.outside_support},
                            {"worst_ratio", *k.worst_support_ratio},
                            {"worst_t_s", k.worst_support_t_s}};
      }
      humans.push_back(human);
    } else {
      obstacles.push_back({{"radius_m", k.radius_m}, {"min_distance_m", measured(k.distance_m)}});
    }
  }
  return {{"samples", v.samples},
          {"max_speed_mps", measured(v.max_speed_mps)},
          {"max_acceleration_mps2", measured(v.max_acceleration_mps2)},
          {"humans", humans},
          {"obstacles", obstacles},
          {"dense_penalty", optional_number(v.dense_penalty)},
          {"limits_hold", v.limits_hold},
          {"violations", v.violations}};
}

io::Json penalty_json(const Summary& r) {
  const Rule& rule = r.formulation->discretisation().penalty_rule;
  return {{"rule", "composite Legendre-Gauss-Lobatto"},
          {"panels", rule.panels()},
          {"panel_nodes", rule.panel_nodes},
          {"nodes", rule.nodes.size()},
          {"agrees", r.penalty_agrees}};
}

io::Json refinements_json(const Summary& r) {
  io::Json passes = io::Json::array();
  for (const Refinement& p : r.refinements) {
    passes.push_back(
        {{"panels", p.panels},
         {"nodes", p.nodes},
         {"cap_nodes", p.cap_nodes},
         {"speed_pieces", p.speed_pieces},
         {"acceleration_pieces", p.acceleration_pieces},
         {"quadrature_penalty", p.quadrature_penalty},
         {"dense_penalty", p.dense_penalty},
         {"max_arousal", p.cap_nodes > 0 ? io::Json(p.max_arousal) : io::Json(nullptr)},
         {"speed_hull_gap", p.speed_hull_gap},
         {"acceleration_hull_gap", p.acceleration_hull_gap},
         {"imposed_rows", p.imposed_rows},
         {"all_rows", p.all_rows},
         {"iterations", p.iterations}});
  }
  return passes;
}

}  // namespace

void report_failure(const Summary& r, const Verification& v) {
  for (const Attempt& a : r.attempts) {
    io::error("start " + std::to_string(a.start) + ": " + a.message + " after " +
              std::to_string(a.iterations) + " iterations");
  }
  for (const std::string& what : v.violations) io::error("verification: " + what);
}

void warn_unsettled(const Summary& r, double hull_tolerance) {
  const bool stopped = std::any_of(r.attempts.begin(), r.attempts.end(), [](const Attempt& a) {
    return a.termination == Termination::time_limit;
  });
  if (stopped) io::warn("the time limit stopped a solve: the path is the best found before it");
  const std::string after = " after " + std::to_string(r.refinements.size() - 1) + " refinements";
  if (!r.penalty_agrees)
    io::warn("the penalty by the optimiser's rule and by the dense rule still differ" + after);
  if (!r.hulls_tight)
    io::warn("a speed or acceleration hull is still looser than " +
             io::format_general(100.0 * hull_tolerance, 3) + "% of its limit" + after);
}

io::Json path_to_json(const SolveOptions& options, const Summary& r, const Verification& v) {
  const Formulation& f = *r.formulation;
  const Problem& p = f.problem();
  const Trajectory& t = r.best.trajectory;
  io::Json points = io::Json::array();
  for (Eigen::Index k = 0; k < t.control_points.rows(); ++k) {
    const Eigen::RowVectorXd row = t.control_points.row(k);  // a copy: rows are strided
    points.push_back(std::vector<double>(row.data(), row.data() + row.size()));
  }
  const bool exact_hessian =
      options.hessian == Hessian::exact && options.derivatives == Derivatives::exact;
  io::Json doc = {
      {"format", kPathFormat},
      {"format_version", 1},
      {"generator", std::string("path-plan ") + kVersion},
      {"dimension", p.dimension},
      {"degree", p.degree},
      {"quadrature_nodes", p.nodes()},
      {"clearance_pieces", p.clearance_pieces},
      {"speed_breaks", f.discretisation().speed_breaks},
      {"acceleration_breaks", f.discretisation().acceleration_breaks},
      {"control_points_m", points},
      {"duration_s", t.duration_s},
      {"cost",
       {{"total", r.best.cost.total},
        {"time_s", r.best.cost.time_s},
        {"penalty", r.best.cost.penalty}}},
      {"penalty", penalty_json(r)},
      {"refinements", refinements_json(r)},
      {"limits",
       {{"max_speed_mps", optional_number(p.max_speed_mps)},
        {"max_acceleration_mps2", optional_number(p.max_acceleration_mps2)},
        {"max_arousal", optional_number(p.max_arousal)}}},
      {"solver",
       {{"name", "Ipopt"},
        {"derivatives", options.derivatives == Derivatives::exact ? "exact" : "finite-differences"},
        {"hessian", exact_hessian ? "exact" : "limited-memory"},
        {"linear_solver", options.linear_solver == LinearSolver::condensed ? "condensed" : "mumps"},
        {"status", termination_name(r.termination)},
        {"message", r.message},
        {"iterations", r.best.iterations},
        {"solve_time_s", r.solve_time_s},
        {"evaluation_time_s", r.evaluation_time_s},
        {"start", r.best.start},
        {"attempts", io::Json::array()}}},
      {"verification", verification_json(p, v)}};
  if (p.dimension == 2) doc["altitude_m"] = p.altitude_m;
  for (const Attempt& a : r.attempts) doc["solver"]["attempts"].push_back(attempt_json(a));
  return doc;
}

std::string samples_csv(const Formulation& f, const Trajectory& t, int count) {
  const Problem& p = f.problem();
  std::vector<io::CsvColumn> columns{{"t_s", 4}};
  for (const char* name : {"x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "ax_mps2", "ay_mps2",
                           "az_mps2", "speed_mps"})
    columns.push_back({name, 4});
  for (std::size_t h = 1; h <= p.humans.size(); ++h) {
    columns.push_back({"d_h" + std::to_string(h) + "_m", 4});
    if (f.arousal()) columns.push_back({"arousal_h" + std::to_string(h), 6});
  }
  io::CsvWriter w(columns);
  const std::vector<State> states = sample_uniformly(t, count);
  for (int i = 0; i < count; ++i) {
    const double time = t.duration_s * i / (count - 1);
    const State& s = states[static_cast<std::size_t>(i)];
    const Eigen::Vector3d position = to_world(p, s.position, false);
    const Eigen::Vector3d velocity = to_world(p, s.velocity, true);
    const Eigen::Vector3d acceleration = to_world(p, s.acceleration, true);
    w.add(time);
    for (const Eigen::Vector3d* v : {&position, &velocity, &acceleration})
      for (int a = 0; a < 3; ++a) w.add((*v)(a));
    w.add(velocity.norm());
    for (const Human& h : p.humans) {
      w.add((position - h.head_at(time)).norm());
      if (f.arousal()) w.add(arousal_seen_by(*f.arousal(), h, time, position, velocity));
    }
    w.end_row();
  }
  return std::move(w).text();
}

std::string hulls_csv(const Trajectory& t, int levels) {
  std::vector<bernstein::Points> pieces{t.control_points};
  const bernstein::Split halves = bernstein::split_matrices(t.degree(), 0.5);
  for (int l = 0; l < levels; ++l) {
    std::vector<bernstein::Points> next;
    for (const bernstein::Points& piece : pieces) {
      next.push_back(halves.left * piece);
      next.push_back(halves.right * piece);
    }
    pieces = std::move(next);
  }
  io::CsvWriter w({{"piece", 0}, {"vertex", 0}, {"x_m", 4}, {"y_m", 4}});
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    std::vector<Eigen::Vector2d> hull = bernstein::convex_hull(pieces[i].leftCols(2));
    hull.push_back(hull.front());
    for (std::size_t v = 0; v < hull.size(); ++v) {
      w.add(static_cast<long long>(i)).add(static_cast<long long>(v));
      w.add(hull[v].x()).add(hull[v].y());
      w.end_row();
    }
  }
  return std::move(w).text();
}

}  // namespace saferoute::plan
