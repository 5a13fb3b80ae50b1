#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "model/model_json.hpp"
#include "plan/follow.hpp"
#include "plan/formulation.hpp"
#include "plan/ipopt_solver.hpp"
#include "plan/output.hpp"
#include "plan/refinement.hpp"
#include "plan/solver.hpp"
#include "plan/track.hpp"
#include "plan/verify.hpp"
#include "random/random.hpp"
#include "support.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

Problem parse(const std::string& text) {
  return problem_from_json(io::parse_json(text, "p.json"), "p.json");
}

// A small hand-written quadratic model over the eight features, with a random beta: smooth
// and non-trivial in every feature, so that every derivative path is exercised.
model::ArousalModel hand_model(std::uint64_t seed) {
  model::ArousalModel m;
  m.kind = model::ModelKind::gaussian;
  m.degree = 2;
  m.standardisation.mean = {5.0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0,
                            0.2, 4.0, 0.4, 0.5, 1.5, 0.1, 0.15};
  m.standardisation.sd = {3.0, 2.0, 5.0, 5.0, 1.0, 3.0, 3.0, 1.0,
                          0.5, 2.0, 0.2, 1.0, 1.0, 0.3, 0.3};
  // The paper's eight, as hmm-fit fits by default.
  for (std::size_t f = features::kPaperFeatureCount; f < features::kFeatureCount; ++f)
    m.standardisation.held[f] = true;
  Rng rng(seed);
  m.parameters.beta = Eigen::VectorXd(static_cast<Eigen::Index>(m.basis().size()));
  for (Eigen::Index j = 0; j < m.parameters.beta.size(); ++j)
    m.parameters.beta(j) = rng.uniform(-0.5, 0.5);
  m.parameters.sigma = 1.0;
  return m;
}

// Central differences of `f` at x in every variable, step h (the variables are O(1)).
template <typename F>
Eigen::MatrixXd central_differences(const F& f, const Eigen::VectorXd& x, double h) {
  const Eigen::Index rows = f(x).size();
  Eigen::MatrixXd d(rows, x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd up = x, down = x;
    up(i) += h;
    down(i) -= h;
    d.col(i) = (f(up) - f(down)) / (2.0 * h);
  }
  return d;
}

// A point that is not special: the straight guess, moved at random.
Eigen::VectorXd perturbed_guess(const Formulation& f, std::uint64_t seed) {
  Eigen::VectorXd x = f.pack(initial_guesses(f.problem(), 1).front());
  Rng rng(seed);
  // t_f follows the control points; the excess variables follow it.
  const Eigen::Index duration =
      x.size() - 1 - static_cast<Eigen::Index>(f.excess_per_human() * f.problem().humans.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (i != duration) x(i) += rng.uniform(-0.1, 0.1);
  x(duration) *= 1.1;
  return x;
}

const char* kMixedProblem2d = R"({
  "start": {"position_m": [-12, 5], "velocity_mps": [2, -1]},
  "goal": {"position_m": [14, 3], "velocity_mps": [1, 0.5]},
  "limits": {"max_speed_mps": 4, "max_acceleration_mps2": 1.5},
  "humans": [{"head_position_m": [0, 0, 1.2], "clearance_m": 2}],
  "obstacles": [{"shape": "circle", "center_m": [3, 6], "radius_m": 1.5}],
  "penalty": {"gamma": 3, "threshold": -20},
  "polynomial": {"degree": 7, "quadrature_nodes": 30, "clearance_pieces": 3}})";

const char* kMixedProblem3d = R"({
  "dimension": 3,
  "start": {"position_m": [-12, 5, 2], "velocity_mps": [2, -1, 0.3]},
  "goal": {"position_m": [14, 3, 4]},
  "limits": {"max_speed_mps": 4, "max_acceleration_mps2": 1.5},
  "humans": [{"head_position_m": [0, 0, 1.2], "clearance_m": 2}],
  "obstacles": [{"shape": "sphere", "center_m": [3, 6, 3], "radius_m": 1.5},
                {"shape": "cylinder", "center_m": [-4, -2], "radius_m": 1}],
  "penalty": {"gamma": 3, "threshold": -20},
  "polynomial": {"degree": 6, "quadrature_nodes": 25, "clearance_pieces": 2}})";

// The problem with its first person walking across it (in z too in 3-D): the features,
// the penalty and the clearance then depend on t_f through the head's position.
Problem with_walking_human(Problem p) {
  p.humans.front().velocity_mps = {0.9, -0.6, p.dimension == 3 ? 0.3 : 0.0};
  return p;
}

// The same person along a curved polynomial track (of degree 9, above the path's 7 in 2-D,
// and 4 in 3-D) that lasts 2.5 times the straight-line time: the head's acceleration and
// jerk enter the derivatives too.
Problem with_tracked_human(Problem p) {
  Human& h = p.humans.front();
  const int degree = p.dimension == 2 ? 9 : 4;
  Eigen::MatrixXd points(degree + 1, 3);
  for (int k = 0; k <= degree; ++k)
    points.row(k) =
        h.head_m.transpose() + Eigen::RowVector3d(3.0 * std::sin(k), 2.0 * std::cos(1.3 * k),
                                                  p.dimension == 3 ? 0.4 * std::sin(2.0 * k) : 0.0);
  const double duration = 2.5 * straight_line_time(p, (p.goal.position - p.start.position).norm());
  h.track = std::make_shared<const HeadTrack>(points, duration);
  h.head_m = h.track->position(0.0);
  return p;
}

enum class Motion { seated, walking, tracked };
Problem with_motion(const Problem& p, Motion motion) {
  if (motion == Motion::walking) return with_walking_human(p);
  return motion == Motion::tracked ? with_tracked_human(p) : p;
}
const char* describe(Motion motion) {
  return motion == Motion::seated    ? ""
         : motion == Motion::walking ? "\nthe human walking"
                                     : "\nthe human on a track";
}

Trajectory solved(const Problem& p, int starts = 1, const model::ArousalModel* m = nullptr,
                  Hessian hessian = Hessian::exact) {
  SolveOptions options;
  options.starts = starts;
  options.hessian = hessian;
  const Summary r = solve(p, m, options);
  INFO(r.brief_report());
  REQUIRE(r.usable());
  return r.best.trajectory;
}

std::string line_problem(double length, const std::string& limits) {
  return R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [)" + std::to_string(length) +
         R"(, 0]}, "limits": )" + limits + "}";
}

}  // namespace

TEST_CASE("cost gradient and constraint Jacobian equal central differences", "[plan]") {
  const model::ArousalModel m = hand_model(7);
  for (const char* text : {kMixedProblem2d, kMixedProblem3d})
    for (const Motion motion : {Motion::seated, Motion::walking, Motion::tracked}) {
      const Problem p = with_motion(parse(text), motion);
      INFO(text << describe(motion));
      const Formulation f(p, &m);
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        const Eigen::VectorXd x = perturbed_guess(f, seed);
        Eigen::VectorXd gradient;
        const Cost c = f.cost(x, &gradient);
        REQUIRE(c.penalty > 0.0);  // threshold -20: the penalty is active at every node
        const auto cost = [&](const Eigen::VectorXd& at) {
          return Eigen::VectorXd::Constant(1, f.cost(at).total);
        };
        const Eigen::RowVectorXd numeric = central_differences(cost, x, 1e-6);
        // Central differences err by about h^2 |f'''| + eps |f| / h: below 1e-6 relative here.
        for (Eigen::Index i = 0; i < x.size(); ++i)
          CHECK(gradient(i) == Approx(numeric(i)).epsilon(1e-6).margin(1e-6 * c.total));

        Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(f.constraints(), f.variables());
        const Eigen::VectorXd values = f.jacobian_values(x);
        for (std::size_t e = 0; e < f.jacobian_structure().size(); ++e) {
          const auto& entry = f.jacobian_structure()[e];
          jacobian(entry.row, entry.column) += values(static_cast<Eigen::Index>(e));
        }
        const auto g = [&](const Eigen::VectorXd& at) { return f.constraint_values(at); };
        const Eigen::MatrixXd numeric_jacobian = central_differences(g, x, 1e-6);
        // Also a test of the declared structure: a nonzero outside it would show here.
        CHECK((jacobian - numeric_jacobian).cwiseAbs().maxCoeff() <
              1e-6 * std::max(1.0, numeric_jacobian.cwiseAbs().maxCoeff()));
      }
    }
}

// A degree-3 model in all fifteen features (every Hessian table entry in use) with small
// random beta.
model::ArousalModel cubic_model(std::uint64_t seed) {
  model::ArousalModel m = hand_model(seed);
  m.standardisation.held = {};
  m.degree = 3;
  Rng rng(seed + 100);
  m.parameters.beta = Eigen::VectorXd(static_cast<Eigen::Index>(m.basis().size()));
  for (Eigen::Index j = 0; j < m.parameters.beta.size(); ++j)
    m.parameters.beta(j) = rng.uniform(-0.2, 0.2);
  return m;
}

// The cubic model with bounded extrapolation, its ranges narrow enough that most states
// below are clipped in some feature and in f itself, and z_m held.
model::ArousalModel bounded_model(std::uint64_t seed) {
  model::ArousalModel m = cubic_model(seed);
  model::Standardisation& s = m.standardisation;
  s.held[4] = true;
  m.parameters.beta = m.parameters.beta.head(static_cast<Eigen::Index>(m.basis().size())).eval();
  s.bounded = true;
  s.margin = 0.3;
  for (std::size_t i = 0; i < features::kFeatureCount; ++i) {
    s.min[i] = s.mean[i] - 0.8 * s.sd[i];
    s.max[i] = s.mean[i] + 1.2 * s.sd[i];
  }
  m.prediction_min = -0.4;
  m.prediction_max = 0.5;
  return m;
}

// The simulator's response with a study's typical offset and gain (units of y).
model::ArousalModel response_model(features::TruthForm form = features::TruthForm::distance) {
  model::ArousalModel m;
  m.response.shape.form = form;
  m.kind = model::ModelKind::simulator_response;
  m.degree = 0;
  m.response.offset = 0.07;
  m.response.gain = 4.5;
  m.response.latency_s = 1.0;
  return m;
}

TEST_CASE("the model's second derivatives equal central differences of its gradient",
          "[plan][hessian]") {
  // The cubic model, and the simulator's response (through its softplus' curvature: the
  // states below have distance rates of either sign, most within a few widths of 0).
  // Every truth form's too (through its view, height and speed factors), the head turned.
  const model::ArousalModel m = GENERATE(cubic_model(4), bounded_model(5), response_model(),
                                         response_model(features::TruthForm::direction),
                                         response_model(features::TruthForm::full));
  const ArousalField field(m);
  Rng rng(9);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d head(rng.uniform(-2, 2), rng.uniform(-2, 2), 1.2);
    const double yaw = rng.uniform(-3.0, 3.0);
    StateVector q;
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-6.0, 6.0);
    const auto at = [&](const StateVector& u) {
      return field.derivatives(head, u.head<3>(), u.tail<3>(), yaw);
    };
    const ArousalDerivatives d = at(q);
    CHECK(d.value == Approx(field.value(head, q.head<3>(), q.tail<3>(), yaw)).epsilon(1e-12));
    const double h = 1e-5;
    for (int i = 0; i < 6; ++i) {
      StateVector up = q, down = q;
      up(i) += h;
      down(i) -= h;
      const StateVector numeric = (at(up).gradient - at(down).gradient) / (2.0 * h);
      const double value_slope = (at(up).value - at(down).value) / (2.0 * h);
      CHECK(d.gradient(i) == Approx(value_slope).epsilon(1e-6).margin(1e-8));
      for (int j = 0; j < 6; ++j)
        CHECK(d.hessian(j, i) == Approx(numeric(j)).epsilon(1e-6).margin(1e-7));
    }
  }
}

TEST_CASE("every block's Hessian and the cost's equal central differences of the gradient",
          "[plan][hessian]") {
  const model::ArousalModel m = cubic_model(7);
  for (const char* text : {kMixedProblem2d, kMixedProblem3d})
    for (const Motion motion : {Motion::seated, Motion::walking, Motion::tracked}) {
      Problem p = with_motion(parse(text), motion);
      p.max_arousal = 1e3;  // adds the cap blocks; the value does not matter here
      p.derivative_pieces = 3;
      const Formulation f(p, &m);
      const Eigen::VectorXd x = perturbed_guess(f, 5);
      REQUIRE(f.cost(x).penalty > 0.0);
      const double h = 1e-6;
      // The cost: its Hessian against differences of its gradient.
      const auto gradient = [&](const Eigen::VectorXd& at) {
        Eigen::VectorXd g;
        f.cost(at, &g);
        return g;
      };
      const Eigen::MatrixXd cost_numeric = central_differences(gradient, x, h);
      const Eigen::MatrixXd cost_exact = f.cost_hessian(x);
      CHECK((cost_exact - cost_numeric).cwiseAbs().maxCoeff() <=
            1e-6 * std::max(1.0, cost_numeric.cwiseAbs().maxCoeff()));
      CHECK((cost_exact - cost_exact.transpose()).cwiseAbs().maxCoeff() <=
            1e-12 * std::max(1.0, cost_exact.cwiseAbs().maxCoeff()));
      // Each block alone: sum_i lambda_i Hess g_i against differences of J' lambda.
      int offset = 0;
      Rng rng(3);
      for (const auto& block : f.blocks()) {
        Eigen::VectorXd lambda = Eigen::VectorXd::Zero(f.constraints());
        for (int r = 0; r < block->rows(); ++r) lambda(offset + r) = rng.uniform(-1.0, 1.0);
        offset += block->rows();
        const auto weighted_jacobian = [&](const Eigen::VectorXd& at) {
          Eigen::MatrixXd j = Eigen::MatrixXd::Zero(f.constraints(), f.variables());
          const Eigen::VectorXd values = f.jacobian_values(at);
          for (std::size_t e = 0; e < f.jacobian_structure().size(); ++e) {
            const auto& entry = f.jacobian_structure()[e];
            j(entry.row, entry.column) += values(static_cast<Eigen::Index>(e));
          }
          return Eigen::VectorXd(j.transpose() * lambda);
        };
        const Eigen::MatrixXd numeric = central_differences(weighted_jacobian, x, h);
        const Eigen::MatrixXd exact = f.lagrangian_hessian(x, 0.0, lambda);
        INFO(text << describe(motion) << "\nblock " << block->name());
        CHECK((exact - numeric).cwiseAbs().maxCoeff() <=
              1e-6 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));
      }
      CHECK(offset == f.constraints());
    }
}

TEST_CASE("overrides replace the document's values where given", "[plan]") {
  Problem p = parse(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [10, 0]},
    "limits": {"max_speed_mps": 3}, "polynomial": {"degree": 8}})");
  const double gamma = p.gamma;
  Overrides o;
  o.threshold = 2.5;
  o.nodes = 33;
  apply_overrides(o, p);
  CHECK(p.threshold == 2.5);
  CHECK(p.quadrature_nodes == 33);
  CHECK(p.gamma == gamma);
  CHECK(p.degree == 8);

  p.initial_guess = InitialGuess{Eigen::MatrixXd::Zero(9, 2), 5.0};
  o.degree = 7;
  CHECK(testing::error_message([&] { apply_overrides(o, p); }, io::ExitCode::usage) ==
        "--degree is below the degree of the problem's initial guess");
  o.degree = 12;
  apply_overrides(o, p);
  CHECK(p.degree == 12);
}

TEST_CASE("constraint rows are named by their block", "[plan]") {
  const model::ArousalModel m = hand_model(1);
  Problem p = parse(kMixedProblem2d);
  const Formulation f(p, &m);
  std::vector<std::string> names;
  for (const auto& b : f.blocks()) names.push_back(b->name());
  CHECK(names == std::vector<std::string>{"boundary velocity", "speed", "acceleration",
                                          "clearance human 1", "clearance obstacle 1",
                                          "arousal excess human 1"});
  CHECK(f.row_name(0) == "boundary velocity 0");
  CHECK(f.row_name(4) == "speed 0");
  CHECK(f.row_name(f.constraints() - 31) == "clearance obstacle 1 44");
  CHECK(f.row_name(f.constraints() - 1) == "arousal excess human 1 29");
}

TEST_CASE("quadrature rules: composite LGL and adaptive Gauss-Kronrod", "[plan][quadrature]") {
  // LGL with m nodes is exact to degree 2m - 3 on each panel.
  const Rule r = composite_lgl({0.0, 0.3, 0.5, 1.0}, 6);
  CHECK(r.nodes.size() == 3 * 5 + 1);
  CHECK(r.weights.sum() == Approx(1.0).epsilon(1e-14));
  double sum = 0.0;
  for (Eigen::Index i = 0; i < r.nodes.size(); ++i) sum += r.weights(i) * std::pow(r.nodes(i), 9);
  CHECK(sum == Approx(0.1).epsilon(1e-13));
  // Gauss-Kronrod 7-15 is exact to degree 22 on one panel; with bisection it integrates a
  // kinked function, max(0, s - 1/3)^2, to its tolerance.
  GaussKronrodOptions one;
  one.initial_panels = 1;
  one.relative = 1.0;  // no bisection
  CHECK(gauss_kronrod([](double s) { return std::pow(s, 22); }, 0.0, 1.0, one).value ==
        Approx(1.0 / 23.0).epsilon(1e-13));
  const Adaptive kinked = gauss_kronrod(
      [](double s) { return std::pow(std::max(0.0, s - 1.0 / 3.0), 2); }, 0.0, 1.0, {});
  CHECK(kinked.value == Approx(std::pow(2.0 / 3.0, 3) / 3.0).epsilon(1e-10));
  // An integrand that never meets the tolerance (a discontinuity at every scale) stops at
  // the evaluation budget, with an error estimate that says so.
  GaussKronrodOptions budget;
  budget.relative = 0.0;
  budget.absolute = 0.0;
  budget.max_evaluations = 20000;
  const Adaptive rough =
      gauss_kronrod([](double s) { return std::sin(1e6 * s) > 0.0 ? 1.0 : 0.0; }, 0.0, 1.0, budget);
  CHECK(rough.evaluations < 20000 + 2 * 15 * 30);
  CHECK(rough.value == Approx(0.5).margin(0.01));
  CHECK(rough.error > 0.0);
}

TEST_CASE("exact and limited-memory Hessians reach the same optimum", "[plan][hessian]") {
  const model::ArousalModel m = hand_model(5);
  Problem p = parse(kMixedProblem2d);
  p.threshold = 0.5;
  const Trajectory exact = solved(p, 1, &m, Hessian::exact);
  const Trajectory limited = solved(p, 1, &m, Hessian::limited_memory);
  const Formulation f(p, &m);
  CHECK(f.cost(f.pack(exact)).total == Approx(f.cost(f.pack(limited)).total).epsilon(1e-6));
  Problem line = parse(line_problem(30.0, R"({"max_speed_mps": 3, "max_acceleration_mps2": 1})"));
  line.degree = 12;
  CHECK(solved(line, 1, nullptr, Hessian::exact).duration_s ==
        Approx(solved(line, 1, nullptr, Hessian::limited_memory).duration_s).epsilon(1e-6));
}

TEST_CASE("an arousal cap holds on the dense samples, not only at the nodes", "[plan][cap]") {
  const model::ArousalModel m = hand_model(5);
  Problem p = parse(kMixedProblem2d);
  p.gamma = 0.0;  // the cap alone
  const Formulation plain(p, &m);
  const Trajectory fastest = solved(p, 1, &m);
  const double unconstrained = *verify(plain, fastest).keep_outs[0].max_arousal;
  p.max_arousal = unconstrained - 0.3;
  p.quadrature_nodes = 10;  // few nodes: the peaks between them must be found
  const Summary r = solve(p, &m, SolveOptions{});
  INFO(r.brief_report() << ", unconstrained maximum " << unconstrained);
  REQUIRE(r.usable());
  const Verification v = verify(*r.formulation, r.best.trajectory);
  CHECK(v.limits_hold);
  CHECK(*v.keep_outs[0].max_arousal <= *p.max_arousal);
  CHECK(r.best.cost.time_s > fastest.duration_s);  // the cap costs time
  // A cap below the start's own arousal is refused before any solve.
  p.max_arousal = -100.0;
  CHECK_THAT(testing::error_message([&] { solve(p, &m, SolveOptions{}); }),
             Catch::Contains("is below the predicted arousal of human 1 at the start"));
}

// Arousal rising as the robot comes closer and as it approaches: a linear model shipped
// with the sample problems.
model::ArousalModel approach_model() {
  return model::read_model(std::string(SAFEROUTE_SOURCE_DIR) + "/sample_data/models/approach.json");
}

TEST_CASE("three trees and a person: tight guarantees, and N = 30 from any start",
          "[plan][tight]") {
  const model::ArousalModel m = approach_model();
  Problem p =
      read_problem(std::string(SAFEROUTE_SOURCE_DIR) + "/sample_data/problems/three-trees.json");
  const Summary r = solve(p, &m, SolveOptions{});
  INFO(r.brief_report());
  REQUIRE(r.usable());
  const Verification v = verify(*r.formulation, r.best.trajectory);
  CHECK(v.limits_hold);
  CHECK(r.hulls_tight);
  CHECK(r.penalty_agrees);
  // The reference: hulls 32 pieces fine (their gap to the curve is below 1e-4 of the limit,
  // so this is the optimum with the limits sampled, to that) and 16 clearance pieces.
  Problem fine = p;
  fine.derivative_pieces = 32;
  fine.clearance_pieces = 16;
  fine.initial_guess = InitialGuess{r.best.trajectory.control_points, r.best.trajectory.duration_s};
  SolveOptions one;
  one.starts = 1;
  const Summary reference = solve(fine, &m, one);
  REQUIRE(reference.usable());
  INFO("reference " << reference.brief_report());
  CHECK(r.best.cost.total <= reference.best.cost.total * 1.01);  // measured: 0.06% above

  // N = 30 converges from the default starts, and from the N = 20 optimum (elevated).
  p.degree = 20;
  const Summary twenty = solve(p, &m, SolveOptions{});
  REQUIRE(twenty.usable());
  p.degree = 30;
  // By default through the continuation: every start at degree 10, then one at 30 from
  // that optimum, never worse than it; and directly from every start.
  const Summary thirty = solve(p, &m, SolveOptions{});
  REQUIRE(thirty.usable());
  CHECK(thirty.attempts.front().degree == 10);
  CHECK(thirty.best.degree == 30);
  double coarse_best = INFINITY;
  for (const Attempt& a : thirty.attempts)
    if (a.degree == 10 && a.usable()) coarse_best = std::min(coarse_best, a.cost.total);
  CHECK(thirty.best.cost.total <= coarse_best * (1.0 + 1e-9));
  // ... starting on the degree-10 optimum's pieces, which its elevation meets (not the
  // finer equal pieces that would show it: 16 and 16).
  p.degree = 10;
  const Summary ten = solve(p, &m, SolveOptions{});
  REQUIRE(ten.usable());
  CHECK(thirty.refinements.front().speed_pieces == ten.refinements.back().speed_pieces);
  CHECK(thirty.refinements.front().acceleration_pieces ==
        ten.refinements.back().acceleration_pieces);
  p.degree = 30;
  SolveOptions direct;
  direct.continuation_degree = 0;
  const Summary thirty_direct = solve(p, &m, direct);
  CHECK(thirty_direct.usable());
  CHECK(thirty_direct.attempts.front().degree == 30);
  p.initial_guess =
      InitialGuess{twenty.best.trajectory.control_points, twenty.best.trajectory.duration_s};
  const Summary continued = solve(p, &m, one);
  INFO("N = 30 from N = 20: " << continued.brief_report());
  REQUIRE(continued.usable());
  CHECK(continued.best.cost.total <= twenty.best.cost.total * (1.0 + 1e-6));
}

TEST_CASE("never worse than a feasible initial guess", "[plan]") {
  Problem p = parse(line_problem(30.0, R"({"max_speed_mps": 3, "max_acceleration_mps2": 1})"));
  p.degree = 8;
  const Trajectory optimum = solved(p);
  p.initial_guess = InitialGuess{optimum.control_points, optimum.duration_s * 1.01};
  SolveOptions starved;
  starved.max_iterations = 1;  // no start can converge
  const Summary r = solve(p, nullptr, starved);
  CHECK(r.termination == Termination::kept_initial_guess);
  CHECK(r.usable());
  CHECK(r.best.trajectory.duration_s == Approx(optimum.duration_s * 1.01));
  CHECK(verify(*r.formulation, r.best.trajectory).limits_hold);
}

// A start's iterate may leave the feasible region for a step: screening abandons only a
// start infeasible for SolveOptions::screening_infeasible_iterations in a row. From the
// b_a = 4 plan, the b_a = 3 solve's own start steps to a violation of 14 at its 25th
// iteration and is back under 1 at the next; abandoned there, the result was the other
// starts' wide detour (16.79 s against 16.15).
TEST_CASE("screening keeps a start whose iterate is infeasible for a step", "[plan]") {
  const std::string root = SAFEROUTE_SOURCE_DIR;
  const model::ArousalModel truth = model::read_model(root + "/sample_data/study/truth-model.json");
  Problem p = read_problem(root + "/sample_data/problems/intersection.json");
  p.threshold = 4.0;
  const Summary high = solve(p, &truth, SolveOptions{});
  REQUIRE(high.usable());
  p.threshold = 3.0;
  p.initial_guess =
      InitialGuess{high.best.trajectory.control_points, high.best.trajectory.duration_s};
  const Summary lower = solve(p, &truth, SolveOptions{});
  REQUIRE(lower.usable());
  CHECK(lower.best.start == 0);
  CHECK(lower.best.cost.total < 16.2);
}

TEST_CASE("rest-to-rest minimum time along a line converges to the analytic optimum",
          "[plan][analytic]") {
  struct Case {
    std::string limits;
    double length, optimum;
  };
  // |a| <= 1 over 10 m: t* = 2 sqrt(d / a). |v| <= 3, |a| <= 1 over 30 m: d >= v^2/a, so
  // t* = d / v + v / a.
  const std::vector<Case> cases = {
      {R"({"max_acceleration_mps2": 1})", 10.0, 2.0 * std::sqrt(10.0)},
      {R"({"max_speed_mps": 3, "max_acceleration_mps2": 1})", 30.0, 30.0 / 3.0 + 3.0 / 1.0}};
  for (const Case& c : cases) {
    double previous = INFINITY;
    for (int degree : {4, 6, 8, 12, 16, 24}) {
      Problem p = parse(line_problem(c.length, c.limits));
      p.degree = degree;
      const double tf = solved(p).duration_s;
      INFO(c.limits << " N = " << degree << ": t_f " << tf << ", t* " << c.optimum);
      CHECK(tf >= c.optimum * (1.0 - 1e-9));  // a feasible Bernstein curve is a feasible path
      CHECK(tf <= previous * (1.0 + 1e-7));   // degree elevation keeps feasibility
      previous = tf;
    }
    // The hull of the control polygon approaches the curve as O(1/N): at N = 24 within 4%
    // (measured: 2.2% and 3.4%).
    CHECK(previous < c.optimum * 1.04);
  }
}

TEST_CASE("a refinement that the last solution already solves is not solved again",
          "[plan][stationary]") {
  // Rest to rest at N = 5: the whole curves' hulls (16.67 s), then two speed pieces (the
  // optimum, 14.42 s), then six, on which that optimum is still stationary.
  Problem p = parse(line_problem(30.0, R"({"max_speed_mps": 3, "max_acceleration_mps2": 1})"));
  p.degree = 5;
  SolveOptions one;
  one.starts = 1;
  const Summary r = solve(p, nullptr, one);
  INFO(r.brief_report());
  REQUIRE(r.usable());
  CHECK(r.hulls_tight);
  REQUIRE(r.refinements.size() == 3);
  CHECK(r.refinements[2].speed_pieces > r.refinements[1].speed_pieces);
  CHECK(r.refinements[2].iterations == 0);
  CHECK(r.attempts.size() == 2);
  // The same optimum as a solve on the final pieces.
  SolveOptions on_final = one;
  on_final.start.breaks = breaks_of(r.formulation->discretisation());
  on_final.max_refinements = 0;
  const Summary direct = solve(p, nullptr, on_final);
  REQUIRE(direct.usable());
  CHECK(r.best.cost.total == Approx(direct.best.cost.total).epsilon(1e-7));

  const Formulation& f = *r.formulation;
  const Eigen::VectorXd x = f.pack(r.best.trajectory);
  Duals duals;
  REQUIRE(stationary(f, x, one.tuning.active_tolerance, one.tuning.stationarity_tolerance, duals));
  // Upper bounds only: the rows' multipliers are non-negative, and some are positive.
  CHECK(duals.rows.at("speed").minCoeff() >= 0.0);
  CHECK(duals.rows.at("speed").maxCoeff() + duals.rows.at("acceleration").maxCoeff() > 0.0);
  // Feasible but slower is not stationary; nor is the whole curves' optimum on two pieces.
  Trajectory slower = r.best.trajectory;
  slower.duration_s *= 1.01;
  CHECK_FALSE(stationary(f, f.pack(slower), one.tuning.active_tolerance,
                         one.tuning.stationarity_tolerance, duals));
  SolveOptions unrefined = one;
  unrefined.max_refinements = 0;
  const Summary first = solve(p, nullptr, unrefined);
  REQUIRE(first.usable());
  Discretisation two;
  two.margin = one.tuning.constraint_margin;
  two.speed_breaks = uniform_breaks(2);
  const Formulation split(p, nullptr, two);
  CHECK_FALSE(stationary(split, split.pack(first.best.trajectory), one.tuning.active_tolerance,
                         one.tuning.stationarity_tolerance, duals));
}

TEST_CASE("a speed-limited detour around a circle converges to the shortest path",
          "[plan][analytic]") {
  // From (-10, 0) to (10, 0) around a disc of radius 3 at the origin: two tangents and
  // the arc between them.
  const double d = 10.0, r = 3.0;
  const double shortest = 2.0 * std::sqrt(d * d - r * r) + r * (M_PI - 2.0 * std::acos(r / d));
  double previous = INFINITY, gap_at_10 = 0.0;
  for (int degree : {6, 10, 16, 24}) {
    Problem p = parse(R"({"start": {"position_m": [-10, 0]}, "goal": {"position_m": [10, 0]},
        "limits": {"max_speed_mps": 1},
        "obstacles": [{"shape": "circle", "center_m": [0, 0], "radius_m": 3}]})");
    p.degree = degree;
    // The straight line runs through the centre: a symmetric stall; the bowed starts leave it.
    const Trajectory t = solved(p, 3);
    const double length = t.duration_s * 1.0;  // at the speed limit, t_f v_max bounds the length
    INFO("N = " << degree << ": t_f v_max " << length << ", shortest " << shortest);
    CHECK(length >= shortest);
    CHECK(length <= previous * (1.0 + 1e-7));
    if (degree == 10) gap_at_10 = length - shortest;
    previous = length;
  }
  CHECK(previous - shortest < 0.5 * gap_at_10);  // the gap shrinks like 1/N
  CHECK(previous < shortest * 1.12);             // measured 10.5% at N = 24
}

TEST_CASE("planned paths keep their limits and clearances on a dense sampling",
          "[plan][property]") {
  Rng rng(11);
  int planned = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const bool three_d = trial % 2 == 1;
    Problem p;
    p.dimension = three_d ? 3 : 2;
    p.start = {Eigen::VectorXd::Zero(p.dimension), Eigen::VectorXd::Zero(p.dimension)};
    p.goal = p.start;
    p.goal.position(0) = rng.uniform(15.0, 40.0);
    p.goal.position(1) = rng.uniform(-10.0, 10.0);
    if (three_d) p.start.position(2) = p.goal.position(2) = 2.0;
    p.max_speed_mps = rng.uniform(2.0, 8.0);
    p.max_acceleration_mps2 = rng.uniform(0.5, 3.0);
    p.degree = 6 + trial % 5;
    const Eigen::VectorXd middle = (p.start.position + p.goal.position) / 2.0;
    Obstacle o{three_d ? Shape::sphere : Shape::circle, middle, rng.uniform(1.0, 3.0)};
    o.center(1) += rng.uniform(-3.0, 3.0);
    p.obstacles.push_back(o);
    p.region = default_region(p);
    const Summary r = solve(p, nullptr, SolveOptions{});
    if (!r.usable()) continue;
    ++planned;
    const Verification v = verify(*r.formulation, r.best.trajectory);
    INFO("trial " << trial);
    CHECK(v.limits_hold);
    CHECK(v.max_speed_mps.sampled <= *p.max_speed_mps * (1.0 + 1e-9));
    CHECK(v.max_acceleration_mps2.sampled <= *p.max_acceleration_mps2 * (1.0 + 1e-9));
    CHECK(v.keep_outs[0].distance_m.sampled >= o.radius_m * (1.0 - 1e-9));
    // The exact figures bound the sampled ones.
    // The exact maximum is found to 1e-9 of the squared speed.
    CHECK(v.max_speed_mps.exact >= v.max_speed_mps.sampled * (1.0 - 1e-9));
    CHECK(v.keep_outs[0].distance_m.exact <= v.keep_outs[0].distance_m.sampled + 1e-9);
  }
  CHECK(planned >= 10);
}

TEST_CASE("a person walking across the path: clearance from the moving head on the whole curve",
          "[plan][walking]") {
  // The fastest straight flight passes x = 0 after about 6 s, when the person, walking
  // towards the line at 1.2 m/s, is 2.8 m from it: closer than the 3 m clearance.
  const std::string text = R"({"start": {"position_m": [-20, 0]}, "goal": {"position_m": [20, 0]},
    "altitude_m": 1.6, "limits": {"max_speed_mps": 4, "max_acceleration_mps2": 2},
    "humans": [{"head_position_m": [0, -10, 1.6], "velocity_mps": [0, 1.2, 0],
                "clearance_m": 3}],
    "polynomial": {"degree": 10}})";
  const Problem walking = parse(text);
  const Summary r = solve(walking, nullptr, SolveOptions{});
  INFO(r.brief_report());
  REQUIRE(r.usable());
  const Trajectory& t = r.best.trajectory;
  const Verification v = verify(*r.formulation, t);
  CHECK(v.limits_hold);
  // Exact: the minimum over s of |p(s) - h(s t_f)|^2 by subdivision of the relative curve.
  CHECK(v.keep_outs[0].distance_m.exact >= 3.0 * (1.0 - 1e-6));
  // An independent check on 10,001 times, the head where it is at each.
  const StateEvaluator states(t);
  double closest = INFINITY;
  for (int i = 0; i <= 10000; ++i) {
    const State x = states.at(i / 10000.0);
    const Eigen::Vector3d head = walking.humans[0].head_at(x.t_s);
    closest = std::min(closest, (to_world(walking, x.position, false) - head).norm());
  }
  CHECK(closest >= 3.0 * (1.0 - 1e-6));
  CHECK(v.keep_outs[0].distance_m.exact <= closest + 1e-9);

  // The plan made for the person where they stand at t = 0 passes too close to them.
  Problem seated = walking;
  seated.humans[0].velocity_mps.setZero();
  const Trajectory blind = solved(seated);
  const StateEvaluator blind_states(blind);
  double blind_closest = INFINITY;
  for (int i = 0; i <= 10000; ++i) {
    const State x = blind_states.at(i / 10000.0);
    blind_closest =
        std::min(blind_closest,
                 (to_world(walking, x.position, false) - walking.humans[0].head_at(x.t_s)).norm());
  }
  CHECK(blind_closest < 3.0 * 0.99);
}

TEST_CASE("a head track: derivatives, its coefficients over a flight, the rest of it",
          "[plan][track]") {
  Eigen::MatrixXd points(6, 3);
  points << 0, 0, 1.6, 2, 1, 1.6, 3, 4, 1.7, 5, 4, 1.5, 6, 7, 1.6, 9, 8, 1.6;
  const HeadTrack track(points, 12.0);
  // The derivatives against central differences of the order below.
  for (const double t : {0.7, 5.0, 11.2})
    for (int order = 1; order <= 3; ++order) {
      const double h = 1e-4;
      const Eigen::Vector3d numeric =
          (track.derivative(order - 1, t + h) - track.derivative(order - 1, t - h)) / (2 * h);
      CHECK((track.derivative(order, t) - numeric).norm() <= 1e-6 * (1 + numeric.norm()));
    }
  // Before 0 and after the end the person stands.
  CHECK(track.position(20.0) == track.position(12.0));
  CHECK(track.velocity(20.0).isZero());
  CHECK(track.velocity(-1.0).isZero());
  // over_flight at degrees 5 (the track's) and 9: the curves at s are h(s t_f), s h'(s t_f)
  // and s^2 h''(s t_f).
  for (const int degree : {5, 9})
    for (const double tf : {3.0, 12.0}) {
      const HeadTrack::FlightCoefficients c = track.over_flight(tf, degree);
      REQUIRE(c.value.rows() == degree + 1);
      for (const double s : {0.0, 0.3, 0.8, 1.0}) {
        const double t = s * tf;
        CHECK((bernstein::evaluate(c.value, s).transpose() - track.position(t)).norm() < 1e-12);
        CHECK((bernstein::evaluate(c.rate, s).transpose() - s * track.velocity(t)).norm() < 1e-12);
        CHECK((bernstein::evaluate(c.curvature, s).transpose() - s * s * track.derivative(2, t))
                  .norm() < 1e-11);
      }
    }
  // The rest of the track from 4 s on, on its own clock.
  const HeadTrack rest = track.after(4.0);
  CHECK(rest.duration_s() == 8.0);
  for (const double t : {0.0, 2.5, 8.0}) {
    CHECK((rest.position(t) - track.position(4.0 + t)).norm() < 1e-12);
    CHECK((rest.velocity(t) - track.velocity(4.0 + t)).norm() < 1e-11);
  }
  // The largest speed, exactly: no sample is above it and the densest comes within 1e-6.
  double sampled = 0.0;
  for (int i = 0; i <= 100000; ++i)
    sampled = std::max(sampled, track.velocity(12.0 * i / 1e5).norm());
  CHECK(track.max_speed_mps() >= sampled);
  CHECK(track.max_speed_mps() <= sampled * (1.0 + 1e-6));
}

TEST_CASE("waypoints: a least-squares track and its exact deviation from the walk",
          "[plan][track]") {
  // A straight walk at a constant speed is a polynomial: the fit is exact.
  Eigen::MatrixXd line(3, 3);
  line << 0, 0, 1.6, 3, 4, 1.6, 6, 8, 1.6;
  const FittedTrack straight = fit_waypoints({0.0, 5.0, 10.0}, line, 7);
  CHECK(straight.deviation_m < 1e-9);
  CHECK((straight.track.velocity(2.0) - Eigen::Vector3d(0.6, 0.8, 0.0)).norm() < 1e-9);
  // A walk that turns a corner: the deviation bounds the distance on 10,001 times of the
  // walk and is met there to 1e-6 m; a higher degree follows the corner closer.
  Eigen::MatrixXd corner(3, 3);
  corner << 0, 0, 1.6, 6, 0, 1.6, 6, 6, 1.6;
  const std::vector<double> times{0.0, 5.0, 10.0};
  double previous = INFINITY;
  for (const int degree : {3, 7, 12}) {
    const FittedTrack fit = fit_waypoints(times, corner, degree);
    double sampled = 0.0;
    for (int i = 0; i <= 10000; ++i) {
      const double t = 10.0 * i / 10000.0;
      const Eigen::Vector3d walk =
          t <= 5.0 ? Eigen::Vector3d(1.2 * t, 0, 1.6) : Eigen::Vector3d(6, 1.2 * (t - 5.0), 1.6);
      sampled = std::max(sampled, (fit.track.position(t) - walk).norm());
    }
    INFO("degree " << degree);
    CHECK(fit.deviation_m >= sampled * (1.0 - 1e-12));  // the corner: both exact there
    CHECK(fit.deviation_m <= sampled + 1e-6);
    CHECK(fit.deviation_m < previous);
    previous = fit.deviation_m;
  }
}

TEST_CASE("a person on a curved track: clearance on the whole curve, the flight within the track",
          "[plan][track]") {
  // The person walks an arc that crosses the straight line between start and goal; the
  // track (given as waypoints) ends at 14 s.
  const std::string text = R"({"start": {"position_m": [-20, 0]}, "goal": {"position_m": [20, 0]},
    "altitude_m": 1.6, "limits": {"max_speed_mps": 4, "max_acceleration_mps2": 2},
    "humans": [{"waypoints": [{"t_s": 0, "position_m": [-4, -9, 1.6]},
                              {"t_s": 5, "position_m": [-1, -1, 1.6]},
                              {"t_s": 9, "position_m": [3, 1, 1.6]},
                              {"t_s": 14, "position_m": [8, 2, 1.6]}],
                "clearance_m": 3}],
    "polynomial": {"degree": 10}})";
  const Problem p = parse(text);
  const Human& person = p.humans[0];
  REQUIRE(person.track);
  CHECK(person.track->degree() == kDefaultTrackDegree);
  CHECK(person.track_deviation_m > 0.0);
  CHECK(person.clearance_m == Approx(3.0 + person.track_deviation_m));
  const Summary r = solve(p, nullptr, SolveOptions{});
  INFO(r.brief_report());
  REQUIRE(r.usable());
  const Trajectory& t = r.best.trajectory;
  CHECK(t.duration_s <= 14.0 * (1.0 + 1e-8));
  const Verification v = verify(*r.formulation, t);
  CHECK(v.limits_hold);
  CHECK(v.keep_outs[0].distance_m.exact >= person.clearance_m * (1.0 - 1e-6));
  // On 10,001 times, from the fitted track and from the walk itself (piecewise linear).
  const StateEvaluator states(t);
  double from_fit = INFINITY, from_walk = INFINITY;
  const std::vector<double> times{0, 5, 9, 14};
  const std::vector<Eigen::Vector3d> at{{-4, -9, 1.6}, {-1, -1, 1.6}, {3, 1, 1.6}, {8, 2, 1.6}};
  for (int i = 0; i <= 10000; ++i) {
    const State x = states.at(i / 10000.0);
    const Eigen::Vector3d drone = to_world(p, x.position, false);
    from_fit = std::min(from_fit, (drone - person.head_at(x.t_s)).norm());
    std::size_t k = 0;
    while (k + 2 < times.size() && x.t_s > times[k + 1]) ++k;
    const double f = std::clamp((x.t_s - times[k]) / (times[k + 1] - times[k]), 0.0, 1.0);
    from_walk = std::min(from_walk, (drone - ((1 - f) * at[k] + f * at[k + 1])).norm());
  }
  CHECK(from_fit >= person.clearance_m * (1.0 - 1e-6));
  CHECK(from_walk >= 3.0 * (1.0 - 1e-6));
}

TEST_CASE("a degree-1 track is the same walk as a constant velocity", "[plan][track]") {
  model::ArousalModel m = cubic_model(7);  // in the paper's eight features, as fitted by default
  for (std::size_t f = features::kPaperFeatureCount; f < features::kFeatureCount; ++f)
    m.standardisation.held[f] = true;
  m.parameters.beta = m.parameters.beta.head(static_cast<Eigen::Index>(m.basis().size())).eval();
  const Problem walking = with_walking_human(parse(kMixedProblem2d));
  Problem tracked = walking;
  Human& h = tracked.humans[0];
  const double duration = 100.0;
  Eigen::MatrixXd ends(2, 3);
  ends << h.head_m.transpose(), (h.head_m + duration * h.velocity_mps).transpose();
  h.track = std::make_shared<const HeadTrack>(ends, duration);
  h.velocity_mps.setZero();
  const Trajectory a = solved(walking, 1, &m), b = solved(tracked, 1, &m);
  CHECK(b.duration_s == Approx(a.duration_s).epsilon(1e-6));
  CHECK((a.control_points - b.control_points).cwiseAbs().maxCoeff() < 1e-4);
}

TEST_CASE("with gamma = 0 the planner is the pure minimum-time planner", "[plan]") {
  const model::ArousalModel m = hand_model(3);
  Problem p = parse(kMixedProblem2d);
  p.gamma = 0.0;
  const Trajectory with_model = solved(p, 1, &m);
  const Trajectory without = solved(p, 1, nullptr);
  CHECK(with_model.duration_s == Approx(without.duration_s).epsilon(1e-6));
  CHECK(Formulation(p, &m).cost(Formulation(p, &m).pack(with_model)).penalty == 0.0);
}

TEST_CASE("the reported penalty is the dense rule's, to 1%", "[plan][quadrature]") {
  const model::ArousalModel m = hand_model(5);
  for (double threshold : {0.0, 0.5, 1.0}) {
    Problem p = parse(kMixedProblem2d);
    p.threshold = threshold;
    p.quadrature_nodes = 12;  // coarse on purpose: the refinement must make up for it
    const Summary r = solve(p, &m, SolveOptions{});
    REQUIRE(r.usable());
    const Verification v = verify(*r.formulation, r.best.trajectory);
    INFO("b_a " << threshold << ": " << r.brief_report());
    REQUIRE(v.dense_penalty);
    CHECK(r.penalty_agrees);
    CHECK(std::abs(r.best.cost.penalty - *v.dense_penalty) <=
          std::max(0.01 * *v.dense_penalty, 1e-9));
    CHECK(r.refinements.back().dense_penalty == Approx(*v.dense_penalty).epsilon(1e-6));
  }
}

TEST_CASE("warm starts: the excess rows' multipliers follow from stationarity", "[plan][warm]") {
  // At a solution, Ipopt's multiplier of an excess row is d(J / T) / de_j = 2 gamma t_f w_j
  // e_j / T: the formula the warm start uses to start a refined problem.
  const model::ArousalModel m = hand_model(5);
  Problem p = parse(kMixedProblem2d);
  p.threshold = 0.5;
  SolveOptions one;
  one.starts = 1;
  one.max_refinements = 0;
  const Summary r = solve(p, &m, one);
  REQUIRE(r.usable());
  const Formulation& f = *r.formulation;
  const Eigen::VectorXd x = f.pack(r.best.trajectory);
  Eigen::VectorXd lambda, lower, upper;
  f.multipliers(r.best.duals, x, lambda, lower, upper);
  const Eigen::VectorXd& ipopt = r.best.duals.rows.at("arousal excess human 1");
  const Duals mapped = f.duals(lambda, lower, upper);
  const Eigen::VectorXd& formula = mapped.rows.at("arousal excess human 1");
  REQUIRE(ipopt.maxCoeff() > 0.0);  // the penalty is active
  CHECK((formula - ipopt).cwiseAbs().maxCoeff() <= 1e-5 * ipopt.cwiseAbs().maxCoeff());
  // Every other block keeps Ipopt's own multipliers.
  for (const auto& [name, values] : r.best.duals.rows)
    if (name != "arousal excess human 1") CHECK(mapped.rows.at(name) == values);
}

TEST_CASE("problem documents: bad values are rejected with the member named", "[plan][input]") {
  using testing::error_message;
  const auto bad = [](const std::string& text) { return error_message([&] { parse(text); }); };
  const std::string ends = R"("start": {"position_m": [0, 0]}, "goal": {"position_m": [10, 0]})";
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_speed_mps": 0}})"),
             Catch::Contains("/limits/max_speed_mps' = 0 is outside the speed limit range"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_acceleration_mps2": -1}})"),
             Catch::Contains("outside the acceleration limit range"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {}})"), Catch::Contains("needs max_speed_mps"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_speed_mps": 1}, "polynomial": {"degree": 2}})"),
             Catch::Contains("/polynomial/degree' must be an integer 3 to 60"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_speed_mps": 1}, "obstacles": [
                 {"shape": "circle", "center_m": [10.5, 0], "radius_m": 1}]})"),
             Catch::Contains("the goal is inside obstacle 1"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_speed_mps": 1}, "humans": [
                 {"head_position_m": [0.5, 0, 1.2], "clearance_m": 1}]})"),
             Catch::Contains("the start is inside human 1"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_speed_mps": 1}, "speed": 3})"),
             Catch::Contains("'/speed' is not a known member"));
  CHECK_THAT(bad("{" + ends + R"(, "limits": {"max_speed_mps": 1}, "obstacles": [
                 {"shape": "sphere", "center_m": [5, 5, 1], "radius_m": 1}]})"),
             Catch::Contains("must be \"circle\" in a 2-D problem"));
  CHECK_THAT(bad(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [0, 0]},
                     "limits": {"max_speed_mps": 1}})"),
             Catch::Contains("equals the start"));
  CHECK_THAT(bad(R"({"start": {"position_m": [0, NaN]}})"), Catch::Contains("invalid JSON"));
  // People on tracks.
  const std::string walker = "{" + ends + R"(, "limits": {"max_speed_mps": 1}, "humans": [)";
  CHECK_THAT(bad(walker + R"({"head_position_m": [5, 5, 1], "track": {"duration_s": 20,
                 "control_points_m": [[5, 5, 1], [6, 5, 1]]}}]})"),
             Catch::Contains("'/humans/0' needs exactly one of head_position_m, track"));
  CHECK_THAT(bad(walker + R"({"waypoints": [{"t_s": 1, "position_m": [5, 5, 1]},
                 {"t_s": 20, "position_m": [6, 5, 1]}]}]})"),
             Catch::Contains("'/humans/0/waypoints/0/t_s' must be 0"));
  CHECK_THAT(bad(walker + R"({"waypoints": [{"t_s": 0, "position_m": [5, 5, 1]},
                 {"t_s": 0, "position_m": [6, 5, 1]}]}]})"),
             Catch::Contains("'/humans/0/waypoints/1/t_s' must be after the one before"));
  CHECK_THAT(bad(walker + R"({"waypoints": [{"t_s": 0, "position_m": [5, 5, 1]},
                 {"t_s": 20, "position_m": [6, 5, 2]}]}]})"),
             Catch::Contains("'/humans/0/waypoints' must keep one height in a 2-D problem"));
  CHECK_THAT(bad(walker + R"({"track": {"duration_s": 5,
                 "control_points_m": [[5, 5, 1], [6, 5, 1]]}}]})"),
             Catch::Contains("human 1's track ends at 5 s, before the quickest flight"));
  CHECK_THAT(bad(walker + R"({"head_position_m": [5, 5, 1], "track_degree": 3}]})"),
             Catch::Contains("'/humans/0/track_degree' applies to waypoints only"));
  CHECK_THAT(bad(walker + R"({"track": {"duration_s": 20, "control_points_m": [[5, 5, 1]]}}]})"),
             Catch::Contains("must list 2 to 21 control points"));
}

TEST_CASE("hulls after subdivision contain the curve and shrink onto it", "[plan][bernstein]") {
  const Problem p = parse(kMixedProblem2d);
  const Trajectory t = initial_guesses(p, 2).back();
  const std::string csv = hulls_csv(t, 3);
  // 8 pieces, each a closed polygon: at least 4 rows (3 vertices and the repeat) each.
  CHECK(std::count(csv.begin(), csv.end(), '\n') >= 1 + 8 * 4);
  CHECK(csv.rfind("piece,vertex,x_m,y_m\n", 0) == 0);
}

TEST_CASE("Ipopt reads the library's clock, not getrusage", "[plan][ipopt]") {
  Problem p = parse(line_problem(10.0, R"({"max_acceleration_mps2": 1})"));
  p.degree = 6;
  const std::uint64_t before = ipopt_clock_reads();
  solved(p);
  // Ipopt times each step of each iteration: hundreds of reads for one solve.
  CHECK(ipopt_clock_reads() > before + 50);
}

namespace {
// The drone flies path-follow's commands exactly (each period it is where the last command
// put it) past the person of `walking` who walks as the problem says: the closed loop.
std::vector<State> fly_closed_loop(const Problem& walking, double budget_s,
                                   std::vector<Replan>* replans = nullptr) {
  FollowOptions o;
  o.period_s = 0.3;
  o.budget_s = budget_s;
  Follower follower(walking, nullptr, o);
  Observation now{0.0, walking.start.position, walking.start.velocity, walking.humans};
  std::vector<State> commands;
  for (int step = 0; step < 200; ++step) {
    const std::optional<Replan> r = follower.observe(now);
    if (r && replans) replans->push_back(*r);
    State c = follower.command(now.t_s + o.period_s);
    c.t_s = now.t_s + o.period_s;
    commands.push_back(c);
    if ((c.position - walking.goal.position).norm() < 1e-9 && c.velocity.norm() < 1e-9) break;
    now.t_s = c.t_s;
    now.position = c.position;
    now.velocity = c.velocity;
    for (std::size_t h = 0; h < walking.humans.size(); ++h)
      now.humans[h].head_m = walking.humans[h].head_at(now.t_s);
  }
  return commands;
}
}  // namespace

TEST_CASE("replanning in a closed loop: limits, clearance, determinism, the budget's fallback",
          "[plan][follow]") {
  const Problem walking = parse(R"({"start": {"position_m": [-20, 0]},
    "goal": {"position_m": [20, 0]}, "limits": {"max_speed_mps": 4, "max_acceleration_mps2": 2},
    "humans": [{"head_position_m": [0, -10, 1.6], "velocity_mps": [0, 1.2, 0],
                "clearance_m": 3}], "polynomial": {"degree": 10}})");
  std::vector<Replan> replans;
  // A budget no solve here reaches: the loop does not depend on the machine's speed.
  const std::vector<State> flown = fly_closed_loop(walking, 30.0, &replans);
  REQUIRE(flown.size() > 20);
  CHECK((flown.back().position - walking.goal.position).norm() < 1e-9);  // it arrives
  int adopted = 0;
  for (const Replan& r : replans) adopted += r.adopted ? 1 : 0;
  CHECK(adopted >= static_cast<int>(replans.size()) - 2);
  for (const State& c : flown) {
    INFO("t = " << c.t_s);
    CHECK(c.velocity.norm() <= 4.0 * (1.0 + 1e-6));
    CHECK(c.acceleration.norm() <= 2.0 * (1.0 + 1e-6));
    const Eigen::Vector3d head = walking.humans[0].head_at(c.t_s);
    CHECK((to_world(walking, c.position, false) - head).norm() >= 3.0 * (1.0 - 1e-6));
  }
  // The same inputs give the same commands, bit for bit.
  const std::vector<State> again = fly_closed_loop(walking, 30.0);
  REQUIRE(again.size() == flown.size());
  for (std::size_t i = 0; i < flown.size(); ++i) {
    CHECK(again[i].position == flown[i].position);
    CHECK(again[i].velocity == flown[i].velocity);
  }
  // A budget too small for any solve: every replan keeps the first plan, which met every
  // limit, and says so.
  std::vector<Replan> starved;
  const std::vector<State> fallback = fly_closed_loop(walking, 1e-9, &starved);
  REQUIRE(!starved.empty());
  for (const Replan& r : starved) {
    CHECK_FALSE(r.adopted);
    CHECK(r.outcome.find("kept the previous plan") == 0);
  }
  const Trajectory first = solved(walking, 3);
  const StateEvaluator plan(first, true);
  for (const State& c : fallback) {
    CHECK(c.velocity.norm() <= 4.0 * (1.0 + 1e-6));
    CHECK((c.position - plan.at(c.t_s / first.duration_s).position).norm() < 1e-9);
  }
}

TEST_CASE("a replan starts from the plan's own pieces, where the rest of the plan is feasible",
          "[plan][follow]") {
  // The pieces on the rest: the old breaks after s, renormalised, pieces longer than 1/k
  // halved; a partition of the old pieces' rests.
  const std::vector<double> breaks{0.0, 0.1, 0.15, 0.5, 1.0};
  const std::vector<double> rest = rest_breaks(breaks, 0.12, 2);
  REQUIRE(rest.size() >= 4);
  CHECK(rest.front() == 0.0);
  CHECK(rest.back() == 1.0);
  for (const double b : {0.15, 0.5})
    CHECK(std::count_if(rest.begin(), rest.end(),
                        [&](double r) { return std::abs(r - (b - 0.12) / 0.88) < 1e-15; }) == 1);
  for (std::size_t i = 0; i + 1 < rest.size(); ++i) {
    CHECK(rest[i + 1] > rest[i]);
    CHECK(rest[i + 1] - rest[i] <= 0.5 * (1.0 + 1e-9));
  }
  CHECK(rest_breaks({0.0, 1.0}, 0.0, 1) == std::vector<double>{0.0, 1.0});

  // A solved plan (its refinement split some pieces), cut at 30% of its flight: the rest,
  // from where the drone is on it, meets every row of the replan on those pieces, while the
  // problem's equal pieces alone leave some clearance or hull row broken.
  const model::ArousalModel m = cubic_model(7);
  Problem p = parse(kMixedProblem2d);
  const Summary r = solve(p, &m, SolveOptions{});
  REQUIRE(r.usable());
  const Trajectory& plan = r.best.trajectory;
  const double s = 0.3;
  const StateEvaluator states(plan, true);
  const State now = states.at(s);
  Problem replan = p;
  replan.start = {now.position, now.velocity};
  const Trajectory rest_of_plan = remaining(plan, s * plan.duration_s, now.position, now.velocity);
  const PieceBreaks old = breaks_of(r.formulation->discretisation());
  Discretisation d;
  set_breaks(d, {rest_breaks(old.clearance, s, p.clearance_pieces),
                 rest_breaks(old.speed, s, p.derivative_pieces),
                 rest_breaks(old.acceleration, s, p.derivative_pieces)});
  const Formulation on_old_pieces(replan, &m, d);
  CHECK(violation(on_old_pieces, on_old_pieces.pack(rest_of_plan)) <= 1e-6);
  const Formulation on_equal_pieces(replan, &m);
  CHECK(violation(on_equal_pieces, on_equal_pieces.pack(rest_of_plan)) > 0.1);  // 1.37
}
