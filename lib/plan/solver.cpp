#include "plan/solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/log.hpp"
#include "plan/verify.hpp"

namespace saferoute::plan {
namespace {

using Ipopt::Index;
using Ipopt::Number;

const char* ipopt_status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown_Status";
}

// Forward differences with a step of sqrt(machine epsilon) relative to the variable.
double difference_step(double x) {
  return 1.49e-8 * std::max(1.0, std::abs(x));
}

// Stop a start once it is feasible and clearly worse than the best cost found so far.
struct Screening {
  std::optional<double> incumbent;  // the best cost (s) of an earlier start
  int iterations = 0;
  double ratio = 0.0, infeasibility = 0.0;
};

// The formulation as Ipopt's TNLP. Ipopt's arrays are wrapped, not copied, where Eigen can.
class PlanningNlp : public Ipopt::TNLP {
 public:
  PlanningNlp(const Formulation& f, const Eigen::VectorXd& start, const SolveOptions& options,
              Screening screening)
      : f_(f),
        start_(start),
        derivatives_(options.derivatives),
        exact_hessian_(uses_exact_hessian(options)),
        screening_(screening),
        solution_(start) {}

  static bool uses_exact_hessian(const SolveOptions& o) {
    return o.hessian == Hessian::exact && o.derivatives == Derivatives::exact;
  }
  const Eigen::VectorXd& solution() const { return solution_; }
  bool abandoned() const { return abandoned_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_hess,
                    IndexStyleEnum& style) override {
    n = f_.variables();
    m = f_.constraints();
    nnz_jac = static_cast<Index>(f_.jacobian_structure().size());
    // The cost couples every control point through the penalty and the subdivided hulls
    // couple every control point of a curve: the lower triangle is dense.
    nnz_hess = exact_hessian_ ? n * (n + 1) / 2 : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    Eigen::VectorXd lower, upper;
    f_.variable_bounds(lower, upper);
    copy_bounds(lower, upper, n, x_l, x_u);
    f_.constraint_bounds(lower, upper);
    copy_bounds(lower, upper, m, g_l, g_u);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    Eigen::Map<Eigen::VectorXd>(x, n) = start_;
    return true;
  }

  // The objective Ipopt sees is J / T, O(1) like the variables and constraints.
  bool eval_f(Index n, const Number* x, bool, Number& value) override {
    value = f_.cost(vector(x, n)).total / f_.reference_time();
    return std::isfinite(value);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Eigen::VectorXd g;
    const Eigen::VectorXd at = vector(x, n);
    if (derivatives_ == Derivatives::exact) {
      f_.cost(at, &g);
    } else {
      g.resize(n);
      const double base = f_.cost(at).total;
      for (Index i = 0; i < n; ++i) {
        Eigen::VectorXd moved = at;
        moved(i) += difference_step(at(i));
        g(i) = (f_.cost(moved).total - base) / (moved(i) - at(i));
      }
    }
    Eigen::Map<Eigen::VectorXd>(grad, n) = g / f_.reference_time();
    return g.allFinite();
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<Eigen::VectorXd>(g, m) = f_.constraint_values(vector(x, n));
    return Eigen::Map<Eigen::VectorXd>(g, m).allFinite();
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    const auto& structure = f_.jacobian_structure();
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {
        rows[e] = structure[static_cast<std::size_t>(e)].row;
        cols[e] = structure[static_cast<std::size_t>(e)].column;
      }
      return true;
    }
    const Eigen::VectorXd at = vector(x, n);
    Eigen::VectorXd v =
        derivatives_ == Derivatives::exact ? f_.jacobian_values(at) : difference_jacobian(at);
    Eigen::Map<Eigen::VectorXd>(values, nele) = v;
    return v.allFinite();
  }

  // The structure (row >= column) and the values come from the same loop.
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index, Index* rows, Index* cols, Number* values) override {
    Eigen::MatrixXd h;
    if (values != nullptr) {
      h = f_.lagrangian_hessian(vector(x, n), obj_factor / f_.reference_time(),
                                Eigen::Map<const Eigen::VectorXd>(lambda, m));
      if (!h.allFinite()) return false;
    }
    Index e = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++e) {
        if (values == nullptr) {
          rows[e] = i;
          cols[e] = j;
        } else {
          values[e] = h(i, j);
        }
      }
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iteration, Number objective,
                             Number infeasibility, Number, Number, Number, Number, Number, Number,
                             Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    if (mode != Ipopt::RegularMode || !screening_.incumbent) return true;
    if (iteration < screening_.iterations || infeasibility > screening_.infeasibility) return true;
    abandoned_ = objective * f_.reference_time() > screening_.ratio * *screening_.incumbent;
    return !abandoned_;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_ = vector(x, n);
  }

 private:
  static Eigen::VectorXd vector(const Number* x, Index n) {
    return Eigen::Map<const Eigen::VectorXd>(x, n);
  }
  static void copy_bounds(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, Index n,
                          Number* l, Number* u) {
    // Ipopt's convention for "no bound": +-1e19 (its nlp_lower/upper_bound_inf).
    for (Index i = 0; i < n; ++i) {
      l[i] = std::isinf(lower(i)) ? -1e19 : lower(i);
      u[i] = std::isinf(upper(i)) ? 1e19 : upper(i);
    }
  }
  Eigen::VectorXd difference_jacobian(const Eigen::VectorXd& at) const {
    const Eigen::VectorXd base = f_.constraint_values(at);
    Eigen::MatrixXd dense(base.size(), at.size());
    for (Eigen::Index i = 0; i < at.size(); ++i) {
      Eigen::VectorXd moved = at;
      moved(i) += difference_step(at(i));
      dense.col(i) = (f_.constraint_values(moved) - base) / (moved(i) - at(i));
    }
    const auto& structure = f_.jacobian_structure();
    Eigen::VectorXd v(static_cast<Eigen::Index>(structure.size()));
    for (std::size_t e = 0; e < structure.size(); ++e)
      v(static_cast<Eigen::Index>(e)) = dense(structure[e].row, structure[e].column);
    return v;
  }

  const Formulation& f_;
  Eigen::VectorXd start_;
  Derivatives derivatives_;
  bool exact_hessian_;
  Screening screening_;
  bool abandoned_ = false;
  Eigen::VectorXd solution_;
};

// Options are checked: Ipopt returns false for one that does not exist in this version.
void set_option(Ipopt::IpoptApplication& app, const std::string& name, const std::string& value) {
  if (!app.Options()->SetStringValue(name, value))
    throw io::Error(io::ExitCode::software, "Ipopt rejected option " + name + " = " + value);
}
void set_option(Ipopt::IpoptApplication& app, const std::string& name, double value) {
  if (!app.Options()->SetNumericValue(name, value))
    throw io::Error(io::ExitCode::software, "Ipopt rejected option " + name);
}
void set_option(Ipopt::IpoptApplication& app, const std::string& name, int value) {
  if (!app.Options()->SetIntegerValue(name, value))
    throw io::Error(io::ExitCode::software, "Ipopt rejected option " + name);
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> make_application(const SolveOptions& options) {
  // No console journal: Ipopt must write nothing to stdout. With --verbose its log goes
  // to a journal on stderr.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  if (options.verbose) app->Jnlst()->AddFileJournal("stderr", "stderr", Ipopt::J_ITERSUMMARY);
  set_option(*app, "sb", "yes");
  set_option(*app, "print_level", options.verbose ? 5 : 0);
  const bool exact = PlanningNlp::uses_exact_hessian(options);
  set_option(*app, "hessian_approximation", exact ? "exact" : "limited-memory");
  set_option(*app, "linear_solver", "mumps");
  set_option(*app, "mu_strategy", "adaptive");
  set_option(*app, "tol", options.tolerance);
  set_option(*app, "constr_viol_tol", options.tolerance);
  set_option(*app, "max_iter", options.max_iterations);
  // With the limited-memory Hessian: 20 pairs make it nearly a full BFGS approximation for
  // these tens of variables (Ipopt's default of 6 needs far more iterations here).
  set_option(*app, "limited_memory_max_history", 20);
  // Approximate minimum degree: it eliminates the constraint rows first, so the dense
  // clearance rows cost little fill-in (METIS or the automatic choice: twice the time).
  set_option(*app, "mumps_pivot_order", 0);
  // "" skips the ipopt.opt file that Ipopt would otherwise read from the working directory.
  if (app->Initialize("") != Ipopt::Solve_Succeeded)
    throw io::Error(io::ExitCode::software, "Ipopt failed to initialise");
  return app;
}

// A re-solve after refinement starts at the last solution, which is feasible and nearly
// optimal: a small fixed barrier parameter and push keep Ipopt from walking away from it
// first (the adaptive strategy ignores mu_init: measured 50 iterations against 9).
void set_warm_start(Ipopt::IpoptApplication& app) {
  set_option(app, "mu_strategy", "monotone");
  set_option(app, "mu_init", 1e-6);
  set_option(app, "bound_push", 1e-6);
  set_option(app, "bound_frac", 1e-6);
}

// Whether x meets every constraint to `tolerance` in the formulation's scaled units.
bool feasible(const Formulation& f, const Eigen::VectorXd& x, double tolerance) {
  Eigen::VectorXd lower, upper;
  f.constraint_bounds(lower, upper);
  const Eigen::VectorXd g = f.constraint_values(x);
  return ((g - lower).array() >= -tolerance).all() && ((upper - g).array() >= -tolerance).all();
}

// The same for every row, imposed or not.
bool feasible_everywhere(const Formulation& f, const Eigen::VectorXd& x, double tolerance) {
  Eigen::VectorXd lower, upper;
  f.all_constraint_bounds(lower, upper);
  const Eigen::VectorXd g = f.all_constraint_values(x);
  return ((g - lower).array() >= -tolerance).all() && ((upper - g).array() >= -tolerance).all();
}

// The clearance rows to impose: those already imposed and those within
// SolveOptions::clearance_window of their bound at any of the points.
std::map<std::string, std::vector<char>> near_rows(const Formulation& f,
                                                   const std::vector<Eigen::VectorXd>& points,
                                                   const SolveOptions& o) {
  std::map<std::string, std::vector<char>> rows = f.discretisation().working_rows;
  Eigen::VectorXd lower, upper;
  f.all_constraint_bounds(lower, upper);
  std::vector<Eigen::VectorXd> values;
  for (const Eigen::VectorXd& x : points) values.push_back(f.all_constraint_values(x));
  for (int i = 0; i < f.all_constraints(); ++i) {
    const auto [block, row] = f.locate(i);
    const std::string& name = block->name();
    if (name.rfind("clearance ", 0) != 0) continue;
    std::vector<char>& imposed = rows[name];
    imposed.resize(static_cast<std::size_t>(block->rows()), 0);
    for (const Eigen::VectorXd& g : values)
      if (g(i) - lower(i) < o.clearance_window) imposed[static_cast<std::size_t>(row)] = 1;
  }
  return rows;
}

Termination termination_of(Ipopt::ApplicationReturnStatus status, bool meets_constraints) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return meets_constraints ? Termination::converged : Termination::infeasible;
    case Ipopt::Solved_To_Acceptable_Level:
      return meets_constraints ? Termination::converged_acceptable : Termination::infeasible;
    case Ipopt::Infeasible_Problem_Detected:
      return Termination::infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return Termination::iteration_limit;
    case Ipopt::User_Requested_Stop:
      return Termination::abandoned;
    default:
      return Termination::failed;
  }
}

Attempt run_attempt(Ipopt::IpoptApplication& app, const Formulation& f, const Eigen::VectorXd& x0,
                    int start, const SolveOptions& options, const Screening& screening) {
  Ipopt::SmartPtr<PlanningNlp> nlp = new PlanningNlp(f, x0, options, screening);
  const auto began = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus status = app.OptimizeTNLP(nlp);
  Attempt a;
  a.start = start;
  a.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  if (Ipopt::IsValid(app.Statistics())) a.iterations = app.Statistics()->IterationCount();
  a.trajectory = f.unpack(nlp->solution());
  a.cost = f.cost(nlp->solution());
  const bool meets = feasible(f, nlp->solution(), options.feasibility_tolerance);
  a.termination = termination_of(status, meets);
  a.message = std::string(termination_name(a.termination)) + " (Ipopt " + ipopt_status_name(status);
  if ((status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level) && !meets)
    a.message += ", constraints not met";
  if (nlp->abandoned())
    a.message += ", above " + io::format_general(options.screening_ratio, 3) +
                 " times the best cost after " + std::to_string(options.screening_iterations) +
                 " iterations";
  a.message += ")";
  return a;
}

// The largest local maxima of f_beta along the path (per human), located by golden-section
// search between the samples around each sampled maximum above `floor`.
struct Peak {
  double s, value;
};
std::vector<Peak> arousal_peaks(const Formulation& f, const Trajectory& t, double floor) {
  const Problem& p = f.problem();
  std::vector<Peak> peaks;
  const int count = kVerificationSamples;
  for (const Human& h : p.humans) {
    const auto at = [&](double s) {
      const State state = state_at(t, s * t.duration_s);
      return f.arousal()->value(h.head_m, to_world(p, state.position, false),
                                to_world(p, state.velocity, true));
    };
    std::vector<double> values(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i)
      values[static_cast<std::size_t>(i)] = at(static_cast<double>(i) / (count - 1));
    for (int i = 0; i < count; ++i) {
      const double v = values[static_cast<std::size_t>(i)];
      const bool left = i == 0 || v >= values[static_cast<std::size_t>(i) - 1];
      const bool right = i == count - 1 || v >= values[static_cast<std::size_t>(i) + 1];
      if (!left || !right || v <= floor) continue;
      double a = std::max(0.0, (i - 1.0) / (count - 1)), b = std::min(1.0, (i + 1.0) / (count - 1));
      const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
      double c = b - ratio * (b - a), d = a + ratio * (b - a), fc = at(c), fd = at(d);
      for (int k = 0; k < 40; ++k) {
        if (fc > fd) {
          b = d, d = c, fd = fc, c = b - ratio * (b - a), fc = at(c);
        } else {
          a = c, c = d, fc = fd, d = a + ratio * (b - a), fd = at(d);
        }
      }
      const Peak candidates[3] = {{static_cast<double>(i) / (count - 1), v}, {c, fc}, {d, fd}};
      peaks.push_back(
          *std::max_element(candidates, candidates + 3,
                            [](const Peak& x, const Peak& y) { return x.value < y.value; }));
    }
  }
  return peaks;
}

// Where the penalty's integrand switches on or off: the roots of max_h f_h(s) - b_a,
// bracketed on the verification's samples and bisected to 1e-12. LGL on panels that end at
// these kinks integrates a smooth function on each, instead of one with a kink inside.
std::vector<double> penalty_kinks(const Formulation& f, const Trajectory& t) {
  const Problem& p = f.problem();
  const auto excess = [&](double s) {
    const State state = state_at(t, s * t.duration_s);
    double most = -INFINITY;
    for (const Human& h : p.humans) {
      most = std::max(most, f.arousal()->value(h.head_m, to_world(p, state.position, false),
                                               to_world(p, state.velocity, true)) -
                                p.threshold);
    }
    return most;
  };
  std::vector<double> kinks;
  const int count = kVerificationSamples;
  double previous = excess(0.0);
  for (int i = 1; i < count; ++i) {
    double a = static_cast<double>(i - 1) / (count - 1), b = static_cast<double>(i) / (count - 1);
    const double current = excess(b);
    if ((previous > 0.0) != (current > 0.0)) {
      const bool rising = current > 0.0;
      while (b - a > 1e-12) {
        const double middle = (a + b) / 2.0;
        ((excess(middle) > 0.0) == rising ? b : a) = middle;
      }
      kinks.push_back((a + b) / 2.0);
    }
    previous = current;
  }
  return kinks;
}

bool penalty_checked(const Formulation& f) {
  const Problem& p = f.problem();
  return f.arousal() && !p.humans.empty() && (p.gamma > 0.0 || p.max_arousal);
}

// The breaks after halving every piece whose hull gap is above the agreement and that is
// wider than the narrowest allowed; the same breaks when none is.
std::vector<double> split_loose(const Trajectory& t, int order, const std::vector<double>& breaks,
                                const std::optional<double>& limit, const SolveOptions& o) {
  if (!limit) return breaks;
  const std::vector<double> gaps = hull_gaps(t, order, breaks, *limit);
  std::vector<double> next{breaks.front()};
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    const double width = breaks[i + 1] - breaks[i];
    if (gaps[i] > o.hull_agreement && width > 1.5 / o.max_derivative_pieces)
      next.push_back(breaks[i] + width / 2.0);
    next.push_back(breaks[i + 1]);
  }
  return next;
}

double largest_gap(const Trajectory& t, int order, const std::vector<double>& breaks,
                   const std::optional<double>& limit) {
  if (!limit) return 0.0;
  const std::vector<double> gaps = hull_gaps(t, order, breaks, *limit);
  return *std::max_element(gaps.begin(), gaps.end());
}

Refinement measure(const Formulation& f, const Attempt& a, const SolveOptions& o) {
  const Discretisation& d = f.discretisation();
  Refinement r;
  r.panels = d.penalty_rule.panels();
  r.nodes = static_cast<int>(d.penalty_rule.nodes.size());
  r.cap_nodes = f.problem().max_arousal ? static_cast<int>(d.cap_nodes.size()) : 0;
  r.speed_pieces = static_cast<int>(d.speed_breaks.size()) - 1;
  r.acceleration_pieces = static_cast<int>(d.acceleration_breaks.size()) - 1;
  r.iterations = a.iterations;
  r.imposed_rows = f.constraints();
  r.all_rows = f.all_constraints();
  r.quadrature_penalty = a.cost.penalty;
  const Problem& p = f.problem();
  r.speed_hull_gap = largest_gap(a.trajectory, 1, d.speed_breaks, p.max_speed_mps);
  r.acceleration_hull_gap =
      largest_gap(a.trajectory, 2, d.acceleration_breaks, p.max_acceleration_mps2);
  r.hulls_refinable =
      split_loose(a.trajectory, 1, d.speed_breaks, p.max_speed_mps, o) != d.speed_breaks ||
      split_loose(a.trajectory, 2, d.acceleration_breaks, p.max_acceleration_mps2, o) !=
          d.acceleration_breaks;
  if (penalty_checked(f) && f.problem().gamma > 0.0) {
    const Trajectory& t = a.trajectory;
    const auto integrand = [&](double s) { return f.penalty_integrand(t, s); };
    r.dense_penalty = f.problem().gamma * t.duration_s *
                      gauss_kronrod(integrand, 0.0, 1.0, kDensePenaltyRule).value;
  }
  if (penalty_checked(f) && f.problem().max_arousal) {
    r.max_arousal = -INFINITY;
    for (const Peak& peak : arousal_peaks(f, a.trajectory, -INFINITY))
      r.max_arousal = std::max(r.max_arousal, peak.value);
  }
  return r;
}

bool penalty_agrees(const Problem& p, const Refinement& r, const SolveOptions& o) {
  const bool penalty =
      std::abs(r.quadrature_penalty - r.dense_penalty) <=
      std::max(o.penalty_agreement * r.dense_penalty, o.penalty_agreement_absolute);
  return penalty && (!p.max_arousal || r.max_arousal <= *p.max_arousal);
}

bool hulls_tight(const Refinement& r) {
  return !r.hulls_refinable;
}

// Splits the panels that carry the disagreement (each keeps the rule's nodes per panel)
// and adds a cap node at every local maximum of f_beta above the cap.
Discretisation refined(const Formulation& f, const Attempt& a, const Refinement& r,
                       const SolveOptions& o) {
  const Problem& p = f.problem();
  Discretisation d = f.discretisation();
  const std::vector<double>& breaks = d.penalty_rule.breaks;
  d.speed_breaks = split_loose(a.trajectory, 1, d.speed_breaks, p.max_speed_mps, o);
  d.acceleration_breaks =
      split_loose(a.trajectory, 2, d.acceleration_breaks, p.max_acceleration_mps2, o);
  const double allowed =
      std::max(o.penalty_agreement * r.dense_penalty, o.penalty_agreement_absolute);
  if (p.gamma > 0.0 && std::abs(r.quadrature_penalty - r.dense_penalty) > allowed) {
    // Panels end where the integrand switches on or off; the earlier ends stay, so a bump
    // that moves back is still resolved. A pass that finds no new kink halves every panel.
    std::vector<double> next = breaks;
    for (double kink : penalty_kinks(f, a.trajectory)) {
      const bool known = std::any_of(next.begin(), next.end(),
                                     [&](double b) { return std::abs(b - kink) < 1e-9; });
      if (!known) next.push_back(kink);
    }
    if (next.size() == breaks.size()) {
      for (std::size_t i = 0; i + 1 < breaks.size(); ++i)
        next.push_back((breaks[i] + breaks[i + 1]) / 2.0);
    }
    std::sort(next.begin(), next.end());
    d.penalty_rule = composite_lgl(next, d.penalty_rule.nodes_per_panel);
  }
  // The cap nodes: the (new) rule's nodes and every peak added so far.
  std::vector<double> added(d.cap_nodes.begin() + f.discretisation().penalty_rule.nodes.size(),
                            d.cap_nodes.end());
  if (p.max_arousal) {
    for (const Peak& peak : arousal_peaks(f, a.trajectory, *p.max_arousal)) added.push_back(peak.s);
  }
  d.cap_nodes.assign(d.penalty_rule.nodes.data(),
                     d.penalty_rule.nodes.data() + d.penalty_rule.nodes.size());
  d.cap_nodes.insert(d.cap_nodes.end(), added.begin(), added.end());
  return d;
}

void check_cap_at_endpoints(const Formulation& f) {
  const Problem& p = f.problem();
  if (!p.max_arousal) return;
  for (std::size_t h = 0; h < p.humans.size(); ++h) {
    for (const auto& [name, e] : {std::pair{"start", &p.start}, std::pair{"goal", &p.goal}}) {
      const double a = f.arousal()->value(p.humans[h].head_m, to_world(p, e->position, false),
                                          to_world(p, e->velocity, true));
      if (a > *p.max_arousal) {
        io::fail_data("the arousal cap " + io::format_general(*p.max_arousal, 6) +
                      " is below the predicted arousal of human " + std::to_string(h + 1) +
                      " at the " + name + " (" + io::format_general(a, 6) +
                      "): no path can meet it");
      }
    }
  }
}

void log_attempt(const Attempt& a) {
  io::info("start " + std::to_string(a.start) + ": " + a.message + ", " +
           std::to_string(a.iterations) + " iterations, cost " +
           io::format_general(a.cost.total, 8));
}

}  // namespace

const char* termination_name(Termination t) {
  switch (t) {
    case Termination::converged:
      return "converged";
    case Termination::converged_acceptable:
      return "converged_acceptable";
    case Termination::kept_initial_guess:
      return "kept_initial_guess";
    case Termination::infeasible:
      return "infeasible";
    case Termination::iteration_limit:
      return "iteration_limit";
    case Termination::abandoned:
      return "abandoned";
    case Termination::failed:
      return "failed";
  }
  return "failed";
}

bool Attempt::usable() const {
  return termination == Termination::converged ||
         termination == Termination::converged_acceptable ||
         termination == Termination::kept_initial_guess;
}

bool Summary::usable() const {
  return best.usable();
}

std::string Summary::brief_report() const {
  int iterations = 0;
  for (const Attempt& a : attempts) iterations += a.iterations;
  std::string line = std::string(termination_name(termination)) + ": t_f " +
                     io::format_general(best.cost.time_s, 6) + " s, penalty " +
                     io::format_general(best.cost.penalty, 4);
  if (!refinements.empty() && formulation->problem().gamma > 0.0)
    line += " (dense rule " + io::format_general(refinements.back().dense_penalty, 4) + ")";
  return line + ", " + std::to_string(attempts.size()) + " solves, " + std::to_string(iterations) +
         " iterations, " + io::format_general(solve_time_s * 1e3, 3) + " ms";
}

std::vector<Trajectory> initial_guesses(const Problem& p, int count, const SolveOptions& options) {
  std::vector<Trajectory> guesses;
  if (p.initial_guess) {
    const InitialGuess g = elevated(*p.initial_guess, p.degree);
    guesses.push_back({g.control_points, g.duration_s});
  }
  const int n = p.degree;
  const Eigen::VectorXd chord = p.goal.position - p.start.position;
  const double length = chord.norm();
  // The side to bow to: perpendicular to the chord, horizontal in 3-D.
  Eigen::VectorXd side = Eigen::VectorXd::Zero(p.dimension);
  if (length > 0.0 && (p.dimension == 2 || chord.head(2).norm() > 0.0)) {
    side(0) = -chord(1) / chord.head(2).norm();
    side(1) = chord(0) / chord.head(2).norm();
  } else {
    side(0) = 1.0;
  }
  for (int g = 0; static_cast<int>(guesses.size()) < count; ++g) {
    const double bow =
        (g % 2 == 1 ? 1.0 : -1.0) * ((g + 1) / 2) * options.bow_fraction * std::max(length, 1.0);
    Trajectory t{bernstein::Points(n + 1, p.dimension), 0.0};
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      t.control_points.row(k) =
          (p.start.position + s * chord + bow * std::sin(M_PI * s) * side).transpose();
    }
    double polygon = 0.0;
    for (int k = 0; k < n; ++k)
      polygon += (t.control_points.row(k + 1) - t.control_points.row(k)).norm();
    t.duration_s = options.guess_time_factor * straight_line_time(p, polygon);
    t.control_points.row(1) = (p.start.position + p.start.velocity * t.duration_s / n).transpose();
    t.control_points.row(n - 1) =
        (p.goal.position - p.goal.velocity * t.duration_s / n).transpose();
    guesses.push_back(t);
  }
  return guesses;
}

namespace {

// What the stages of one solve() share.
struct Session {
  const Problem& problem;
  const model::ArousalModel* model;
  const SolveOptions& options;
  // Applications are reused: setting one up costs about as much as a small solve. `cold`
  // and `warm` (from a solution: working set, polish, refinement) use the options'
  // Hessian; `fallback` is the limited-memory one.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> cold, warm, fallback;
  std::shared_ptr<const Formulation> f;  // the current discretisation
  Summary summary;
  bool found = false;  // a start converged

  std::shared_ptr<const Formulation> formulation(const Discretisation& d) const {
    return std::make_shared<const Formulation>(problem, model, d);
  }
  void record(const Attempt& a) {
    summary.solve_time_s += a.solve_time_s;
    if (options.verbose) log_attempt(a);
    summary.attempts.push_back(a);
  }
  Attempt attempt(const Formulation& on, const Trajectory& from, int start,
                  const Screening& screening, bool from_solution);
  Attempt complete_working_set(std::shared_ptr<const Formulation>& on, Attempt a);
};

// A solve that the exact Hessian does not bring to convergence within
// SolveOptions::exact_hessian_patience iterations is done again with the limited-memory
// one: with a cubic arousal model, or with the acceleration limit's t_f^4 term, the
// Lagrangian can be so indefinite that Ipopt's regularisation stalls (measured: rest to
// rest over 10 m, |a| <= 1, N = 12, 16, 24 and 40; the intersection problem with the HMM
// of `make bench`).
Attempt Session::attempt(const Formulation& on, const Trajectory& from, int start,
                         const Screening& screening, bool from_solution) {
  Attempt a =
      run_attempt(from_solution ? *warm : *cold, on, on.pack(from), start, options, screening);
  if (a.usable() || a.termination == Termination::abandoned ||
      !PlanningNlp::uses_exact_hessian(options))
    return a;
  SolveOptions limited = options;
  limited.hessian = Hessian::limited_memory;
  if (!Ipopt::IsValid(fallback)) fallback = make_application(limited);
  Attempt retry = run_attempt(*fallback, on, on.pack(from), start, limited, screening);
  retry.iterations += a.iterations;
  retry.solve_time_s += a.solve_time_s;
  retry.message += "; with the exact Hessian: " + a.message;
  return retry;
}

// Solves again, from the attempt's own solution, with the rows its solution comes near,
// until the working set holds every such row; then the attempt must meet every row. A
// re-solve that fails is repeated once with every row imposed.
Attempt Session::complete_working_set(std::shared_ptr<const Formulation>& on, Attempt a) {
  for (int round = 0; round < 8 && a.usable(); ++round) {
    auto rows = near_rows(*on, {on->pack(a.trajectory)}, options);
    if (rows == on->discretisation().working_rows) break;
    Discretisation d = on->discretisation();
    d.working_rows = std::move(rows);
    auto larger = formulation(d);
    Attempt again = attempt(*larger, a.trajectory, a.start, {}, true);
    if (!again.usable()) {
      d.working_rows.clear();
      larger = formulation(d);
      again = attempt(*larger, a.trajectory, a.start, {}, true);
    }
    again.iterations += a.iterations;
    again.solve_time_s += a.solve_time_s;
    a = std::move(again);
    on = larger;
  }
  if (a.usable() &&
      !feasible_everywhere(*on, on->pack(a.trajectory), options.feasibility_tolerance)) {
    a.termination = Termination::infeasible;
    a.message += ", rows outside the working set not met";
  }
  return a;
}

// The first discretisation: the clearance rows near any start, and, when the problem has
// its own guess (it may come from a refined solve), the equal derivative pieces it needs
// to show that it meets its limits.
void first_formulation(Session& session, const std::vector<Trajectory>& guesses) {
  Discretisation d;
  d.margin = session.options.constraint_margin;
  std::vector<Eigen::VectorXd> starts;
  for (const Trajectory& g : guesses) starts.push_back(session.f->pack(g));
  d.working_rows = near_rows(*session.f, starts, session.options);
  session.f = session.formulation(d);
  if (!session.problem.initial_guess) return;
  const double tolerance = session.options.feasibility_tolerance;
  for (int pieces = 2; pieces <= session.options.max_derivative_pieces; pieces *= 2) {
    if (feasible_everywhere(*session.f, session.f->pack(guesses.front()), tolerance)) return;
    Discretisation finer = d;
    finer.speed_breaks = finer.acceleration_breaks = uniform_breaks(pieces);
    auto candidate = session.formulation(finer);
    if (feasible_everywhere(*candidate, candidate->pack(guesses.front()), tolerance))
      session.f = candidate;
  }
}

// Every start; the usable one of least cost is the best.
void run_starts(Session& session, const std::vector<Trajectory>& guesses,
                const std::optional<Attempt>& kept) {
  const SolveOptions& o = session.options;
  Screening screening{std::nullopt, o.screening_iterations, o.screening_ratio,
                      o.screening_infeasibility};
  if (kept) screening.incumbent = kept->cost.total;
  Summary& s = session.summary;
  for (std::size_t g = 0; g < guesses.size(); ++g) {
    Attempt a = session.complete_working_set(
        session.f, session.attempt(*session.f, guesses[g], static_cast<int>(g), screening, false));
    session.record(a);
    if (a.usable() && (!session.found || a.cost.total < s.best.cost.total)) {
      s.best = a;
      session.found = true;
    } else if (!session.found) {
      s.best = a;
    }
    if (a.usable())
      screening.incumbent = std::min(screening.incumbent.value_or(INFINITY), a.cost.total);
  }
}

// Never worse than a feasible initial guess: when no start beats it, a warm solve from it
// usually improves it; else it is returned itself.
void keep_or_polish(Session& session, const Attempt& kept) {
  Summary& s = session.summary;
  if (session.found && kept.cost.total >= s.best.cost.total) return;
  Attempt polished = session.complete_working_set(
      session.f, session.attempt(*session.f, kept.trajectory, -1, {}, true));
  session.record(polished);
  const bool better = polished.usable() && polished.cost.total <= kept.cost.total;
  s.best = better ? polished : kept;
  if (!better) {
    io::warn(
        std::string(session.found ? "every start ended worse than" : "no start converged from") +
        " the feasible initial guess: returning the guess itself");
  }
}

// Until the penalty agrees with the dense rule, the cap holds between nodes and the hulls
// are tight: refine the discretisation and solve again from the best solution.
void refine(Session& session) {
  Summary& s = session.summary;
  const SolveOptions& o = session.options;
  for (int pass = 0;; ++pass) {
    const Refinement r = measure(*session.f, s.best, o);
    s.refinements.push_back(r);
    s.penalty_agrees = penalty_agrees(session.problem, r, o);
    s.hulls_tight = hulls_tight(r);
    if ((s.penalty_agrees && s.hulls_tight) || pass == o.max_refinements) return;
    auto next = session.formulation(refined(*session.f, s.best, r, o));
    Attempt a = session.complete_working_set(
        next, session.attempt(*next, s.best.trajectory, s.best.start, {}, true));
    session.record(a);
    if (!a.usable()) return;  // the last pass's figures stand, with its disagreement
    s.best = std::move(a);
    session.f = next;
  }
}

}  // namespace

Summary solve(const Problem& problem, const model::ArousalModel* model,
              const SolveOptions& options) {
  Discretisation plain;
  plain.margin = options.constraint_margin;
  SolveOptions patient = options;
  if (PlanningNlp::uses_exact_hessian(options))
    patient.max_iterations = std::min(options.max_iterations, options.exact_hessian_patience);
  Session session{problem,
                  model,
                  options,
                  make_application(patient),
                  make_application(patient),
                  {},
                  std::make_shared<const Formulation>(problem, model, plain),
                  {}};
  check_cap_at_endpoints(*session.f);
  const std::vector<Trajectory> guesses =
      initial_guesses(problem, std::max(1, options.starts), options);
  first_formulation(session, guesses);
  // The problem's own initial guess, if it already meets every constraint, is a result
  // that no start may make worse.
  std::optional<Attempt> kept;
  const Eigen::VectorXd guess = session.f->pack(guesses.front());
  if (problem.initial_guess &&
      feasible_everywhere(*session.f, guess, options.feasibility_tolerance)) {
    kept = Attempt{-1,
                   Termination::kept_initial_guess,
                   "the feasible initial guess",
                   0,
                   0.0,
                   session.f->cost(guess),
                   guesses.front()};
  }
  set_warm_start(*session.warm);
  run_starts(session, guesses, kept);
  if (kept) keep_or_polish(session, *kept);
  if (session.summary.best.usable()) refine(session);
  Summary& s = session.summary;
  s.termination = s.best.termination;
  s.message = s.best.message;
  s.formulation = session.f;
  return std::move(s);
}

}  // namespace saferoute::plan
