#include "plan/solver.hpp"

#include <time.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <IpUtils.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/log.hpp"
#include "plan/corridor.hpp"
#include "plan/ipopt_linear_solver.hpp"
#include "plan/refinement.hpp"
#include "plan/verify.hpp"

namespace {
std::atomic<std::uint64_t> ipopt_clock_reads{0};
}

// Ipopt 3.11 times every step of every iteration (its TimedTask, inline in its headers)
// with CpuTime() and SysTime(), two getrusage system calls each: 28% of a rest-to-rest
// solve's time at N = 5 in a profile, more than the KKT factorisation. Ipopt 3.14 made that
// timing optional for this reason; 3.11 calls both through its PLT, so these definitions
// take their place in any program linked with this library. CpuTime reads the monotonic
// clock (a vDSO call, no system call) and SysTime is 0: the planner reads none of Ipopt's
// timings (it times solves itself), and Ipopt's max_cpu_time, never set here, becomes a
// wall-clock limit.
namespace Ipopt {
Number CpuTime() {
  ipopt_clock_reads.fetch_add(1, std::memory_order_relaxed);
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<Number>(now.tv_sec) + 1e-9 * static_cast<Number>(now.tv_nsec);
}
Number SysTime() {
  return 0.0;
}
}  // namespace Ipopt

namespace saferoute::plan {

std::uint64_t ipopt_clock_reads() {
  return ::ipopt_clock_reads.load(std::memory_order_relaxed);
}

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

// Adds the time of its scope to a total (s): the share of a solve spent in the
// formulation's evaluations, against Ipopt's own work.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& total) : total_(total), began_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - began_).count();
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point began_;
};

// Ipopt's bound_relax_factor (its default): bounds are relaxed by this, relative to
// max(1, |bound|).
constexpr double kBoundRelaxation = 1e-8;

// Stop a start once it is feasible and clearly worse than the best cost found so far.
struct Screening {
  std::optional<double> incumbent;  // the best cost (s) of an earlier start
  int iterations = 0;
  double ratio = 0.0, infeasibility = 0.0;
  int infeasible_iterations = 0;
};

// The formulation as Ipopt's TNLP. Ipopt's arrays are wrapped, not copied, where Eigen can.
class PlanningNlp : public Ipopt::TNLP {
 public:
  // With `duals`, Ipopt starts from their multipliers too (warm_start_init_point).
  PlanningNlp(const Formulation& f, const Eigen::VectorXd& start, const SolveOptions& options,
              Screening screening, const Duals* duals = nullptr)
      : f_(f),
        start_(start),
        derivatives_(options.derivatives),
        exact_hessian_(uses_exact_hessian(options)),
        screening_(screening),
        deadline_(options.deadline),
        solution_(start) {
    if (duals != nullptr) {
      f_.multipliers(*duals, start, start_lambda_, start_lower_, start_upper_);
      has_duals_ = true;
    }
  }

  static bool uses_exact_hessian(const SolveOptions& o) {
    return o.hessian == Hessian::exact && o.derivatives == Derivatives::exact;
  }
  const Eigen::VectorXd& solution() const { return solution_; }
  bool abandoned() const { return abandoned_; }
  bool out_of_time() const { return out_of_time_; }
  bool abandoned_infeasible() const { return abandoned_infeasible_; }
  double evaluation_time_s() const { return evaluation_s_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_hess,
                    IndexStyleEnum& style) override {
    n = f_.variables();
    m = f_.constraints();
    nnz_jac = static_cast<Index>(f_.jacobian_structure().size());
    nnz_hess = exact_hessian_ ? static_cast<Index>(f_.hessian_structure().size()) : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    Eigen::VectorXd lower, upper;
    f_.variable_bounds(lower, upper);
    copy_bounds(lower, upper, n, x_l, x_u);
    for (Index i = 0; i < n; ++i) {
      if (std::isfinite(lower(i))) x_l[i] += kBoundRelaxation * std::max(1.0, std::abs(x_l[i]));
      if (std::isfinite(upper(i))) x_u[i] -= kBoundRelaxation * std::max(1.0, std::abs(x_u[i]));
    }
    f_.constraint_bounds(lower, upper);
    copy_bounds(lower, upper, m, g_l, g_u);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index m, bool init_lambda, Number* lambda) override {
    if (!init_x || ((init_z || init_lambda) && !has_duals_)) return false;
    Eigen::Map<Eigen::VectorXd>(x, n) = start_;
    if (init_z) {
      Eigen::Map<Eigen::VectorXd>(z_l, n) = start_lower_;
      Eigen::Map<Eigen::VectorXd>(z_u, n) = start_upper_;
    }
    if (init_lambda) Eigen::Map<Eigen::VectorXd>(lambda, m) = start_lambda_;
    return true;
  }

  // The objective Ipopt sees is J / T, O(1) like the variables and constraints.
  bool eval_f(Index n, const Number* x, bool, Number& value) override {
    ScopedTimer timer(evaluation_s_);
    value = f_.cost(vector(x, n)).total / f_.reference_time();
    return std::isfinite(value);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    ScopedTimer timer(evaluation_s_);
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
    ScopedTimer timer(evaluation_s_);
    Eigen::Map<Eigen::VectorXd>(g, m) = f_.constraint_values(vector(x, n));
    return Eigen::Map<Eigen::VectorXd>(g, m).allFinite();
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    ScopedTimer timer(evaluation_s_);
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
              bool, Index nele, Index* rows, Index* cols, Number* values) override {
    ScopedTimer timer(evaluation_s_);
    if (values == nullptr) {
      const auto& structure = f_.hessian_structure();
      for (Index e = 0; e < nele; ++e) {
        rows[e] = structure[static_cast<std::size_t>(e)].row;
        cols[e] = structure[static_cast<std::size_t>(e)].column;
      }
      return true;
    }
    const Eigen::VectorXd h = f_.hessian_values(vector(x, n), obj_factor / f_.reference_time(),
                                                Eigen::Map<const Eigen::VectorXd>(lambda, m));
    Eigen::Map<Eigen::VectorXd>(values, nele) = h;
    return h.allFinite();
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iteration, Number objective,
                             Number infeasibility, Number, Number, Number, Number, Number, Number,
                             Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    if (deadline_ && std::chrono::steady_clock::now() > *deadline_) {
      out_of_time_ = true;
      return false;
    }
    if (!screening_.incumbent) return true;
    // Infeasible since the start or for as many iterations in a row: an iterate of a
    // feasible start that leaves the feasible region for a step or two is not abandoned
    // (the intersection from a path planned for b_a = 4, at b_a = 3: one step at iteration
    // 25 to a violation of 14, back under 1 at the next).
    if (infeasibility > screening_.infeasibility || mode != Ipopt::RegularMode) {
      abandoned_ = abandoned_infeasible_ = ++infeasible_run_ > screening_.infeasible_iterations;
      return !abandoned_;
    }
    infeasible_run_ = 0;
    if (iteration < screening_.iterations) return true;
    abandoned_ = objective * f_.reference_time() > screening_.ratio * *screening_.incumbent;
    return !abandoned_;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_l,
                         const Number* z_u, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_ = vector(x, n);
    duals_ = f_.duals(vector(lambda, m), vector(z_l, n), vector(z_u, n));
  }
  const Duals& duals() const { return duals_; }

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
  std::optional<std::chrono::steady_clock::time_point> deadline_;
  bool abandoned_ = false, abandoned_infeasible_ = false, out_of_time_ = false;
  int infeasible_run_ = 0;  // consecutive iterations above screening_.infeasibility
  Eigen::VectorXd solution_;
  double evaluation_s_ = 0.0;
  bool has_duals_ = false;
  Eigen::VectorXd start_lambda_, start_lower_, start_upper_;
  Duals duals_;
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
  // No console journal: Ipopt must write nothing to stdout. With SolveOptions::verbose its log goes
  // to a journal on stderr.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  if (options.verbose) app->Jnlst()->AddFileJournal("stderr", "stderr", Ipopt::J_ITERSUMMARY);
  set_option(*app, "sb", "yes");
  set_option(*app, "print_level", options.verbose ? 5 : 0);
  const bool exact = PlanningNlp::uses_exact_hessian(options);
  set_option(*app, "hessian_approximation", exact ? "exact" : "limited-memory");
  if (options.linear_solver == LinearSolver::condensed) {
    register_kkt_solver();
    set_option(*app, "linear_solver", "ma27");  // the MA27 entry points are kkt.hpp's
    set_option(*app, "linear_system_scaling", "none");
  } else {
    set_option(*app, "linear_solver", "mumps");
  }
  set_option(*app, "mu_strategy", "adaptive");
  // Zero initial constraint multipliers, not Ipopt's least-squares estimate: from a guess
  // that meets the limits, the estimate's multipliers of the speed and acceleration rows
  // (with their concave t_f^2 and t_f^4 terms) made the Lagrangian so indefinite that
  // the regularisation reached 1e20 and the restoration phase failed; from zero, rest to
  // rest converges in 6 to 9 iterations for N = 5 to 40 (measured).
  set_option(*app, "constr_mult_init_max", 0.0);
  // No second-order corrections: on the intersection problem with the HMM, Ipopt accepted
  // corrected steps that cut a 1e-3 violation and multiplied the objective by 60, then
  // spent a hundred iterations coming back (431 iterations against 112, measured).
  set_option(*app, "max_soc", 0);
  // The variables' bounds are given to Ipopt tightened by its relaxation (see
  // get_bounds_info), so its iterates never leave them and its final point needs no
  // projection onto them: the projection moved a control point at the geofence by 1e-8
  // (scaled) and broke a clearance row, whose derivative there was 800, by 8e-6 after
  // Ipopt had converged (a random scene, whose every refinement was then lost).
  set_option(*app, "bound_relax_factor", kBoundRelaxation);
  set_option(*app, "honor_original_bounds", "no");
  set_option(*app, "tol", options.tolerance);
  set_option(*app, "constr_viol_tol", options.tolerance);
  set_option(*app, "max_iter", options.max_iterations);
  // With the limited-memory Hessian: 20 pairs make it nearly a full BFGS approximation for
  // these tens of variables (Ipopt's default of 6 needs far more iterations here).
  set_option(*app, "limited_memory_max_history", 20);
  // Approximate minimum degree: it eliminates the constraint rows first, so the dense
  // clearance rows cost little fill-in (METIS or the automatic choice: twice the time).
  set_option(*app, "mumps_pivot_order", 0);
  // No iterative refinement unless the residual asks for it: every back-solve is a call of
  // Debian's MUMPS 5.5, which copies its whole state through string-keyed Fortran code on
  // each call (41% of the time in a profile); the mandatory refinement step made the
  // intersection problem 9 times slower (1.39 s against 0.14 s, measured).
  set_option(*app, "min_refinement_steps", 0);
  // "" skips the ipopt.opt file that Ipopt would otherwise read from the working directory.
  if (app->Initialize("") != Ipopt::Solve_Succeeded)
    throw io::Error(io::ExitCode::software, "Ipopt failed to initialise");
  return app;
}

// Where a solve starts, for the barrier: from a guess; from a feasible, nearly optimal
// point alone (a replan from the rest of the last plan, a polish of the initial guess); or
// from such a point with its multipliers (a re-solve after refinement).
enum class BarrierStart { guess, point, point_and_multipliers };

// A start from a guess has Ipopt's adaptive barrier and its default push. A start from a
// nearly optimal point has a small push, so Ipopt does not walk away from it first, and:
// - without multipliers, a small fixed barrier parameter (monotone): the adaptive
//   strategy ignores mu_init and, from Ipopt's own initial multipliers, chose a large one
//   (measured: the closed-loop replans of `make bench` took a median of 70 iterations
//   against 9, and 100 of 330 ran out of their time budget);
// - with them, the adaptive strategy, which reads the barrier parameter off the
//   multipliers' complementarity (measured: the benchmark problem's two quadrature
//   refinements in 10 and 3 iterations against 18 and 13 with the monotone one).
// One application serves every start, its options set before each solve: setting one up
// cost 3% of a solve.
void set_barrier_start(Ipopt::IpoptApplication& app, BarrierStart start) {
  const bool from_point = start != BarrierStart::guess;
  set_option(app, "mu_strategy", start == BarrierStart::point ? "monotone" : "adaptive");
  set_option(app, "mu_init", from_point ? 1e-6 : 0.1);
  set_option(app, "bound_push", from_point ? 1e-6 : 0.01);
  set_option(app, "bound_frac", from_point ? 1e-6 : 0.01);
  if (start != BarrierStart::point_and_multipliers) return;
  // The multipliers are kept as they are, not pushed into the interior.
  set_option(app, "warm_start_bound_push", 1e-9);
  set_option(app, "warm_start_bound_frac", 1e-9);
  set_option(app, "warm_start_slack_bound_push", 1e-9);
  set_option(app, "warm_start_slack_bound_frac", 1e-9);
  set_option(app, "warm_start_mult_bound_push", 1e-9);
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
                    int start, const SolveOptions& options, const Screening& screening,
                    const Duals* duals = nullptr) {
  Ipopt::SmartPtr<PlanningNlp> nlp = new PlanningNlp(f, x0, options, screening, duals);
  set_option(app, "warm_start_init_point", duals != nullptr ? "yes" : "no");
  const auto began = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus status;
  {
    KktSolverScope factorisations;
    status = app.OptimizeTNLP(nlp);
  }
  Attempt a;
  a.start = start;
  a.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  a.evaluation_time_s = nlp->evaluation_time_s();
  a.duals = nlp->duals();
  if (Ipopt::IsValid(app.Statistics())) a.iterations = app.Statistics()->IterationCount();
  a.trajectory = f.unpack(nlp->solution());
  a.cost = f.cost(f.pack(a.trajectory));  // the trajectory's own cost by the rule
  const bool meets = feasible(f, nlp->solution(), options.feasibility_tolerance);
  a.termination = nlp->out_of_time() ? Termination::time_limit : termination_of(status, meets);
  a.message = std::string(termination_name(a.termination)) + " (Ipopt " + ipopt_status_name(status);
  if ((status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level) && !meets)
    a.message += ", constraints not met";
  if (nlp->abandoned_infeasible())
    a.message += ", infeasible for " + std::to_string(options.screening_infeasible_iterations) +
                 " iterations in a row with a solution found";
  else if (nlp->abandoned())
    a.message += ", above " + io::format_general(options.screening_ratio, 3) +
                 " times the best cost after " + std::to_string(options.screening_iterations) +
                 " iterations";
  a.message += ")";
  return a;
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
    case Termination::time_limit:
      return "time_limit";
    case Termination::failed:
      return "failed";
    case Termination::no_corridor:
      return "no_corridor";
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
  std::string line = std::string(termination_name(termination)) + ": t_f " +
                     io::format_general(best.cost.time_s, 6) + " s, penalty " +
                     io::format_general(best.cost.penalty, 4);
  if (!refinements.empty() && formulation->problem().gamma > 0.0)
    line += " (dense rule " + io::format_general(refinements.back().dense_penalty, 4) + ")";
  return line + ", " + std::to_string(attempts.size()) + " solves, " +
         std::to_string(ipopt_iterations) + " iterations, " +
         io::format_general(solve_time_s * 1e3, 3) + " ms";
}

namespace {

// A smooth curve from start to goal: the cubic Hermite curve with the boundary velocities
// over `duration_s`, plus `bow` times the bump 16 s^2 (1 - s)^2 along `side` (zero value and
// slope at both ends, 1 in the middle), elevated to the problem's degree.
Trajectory smooth_curve(const Problem& p, double duration_s, double bow,
                        const Eigen::VectorXd& side) {
  bernstein::Points cubic(4, p.dimension);
  cubic.row(0) = p.start.position.transpose();
  cubic.row(1) = (p.start.position + p.start.velocity * duration_s / 3.0).transpose();
  cubic.row(2) = (p.goal.position - p.goal.velocity * duration_s / 3.0).transpose();
  cubic.row(3) = p.goal.position.transpose();
  if (p.degree == 3) return {cubic, duration_s};
  bernstein::Points quartic = bernstein::elevation_matrix(3, 1) * cubic;
  quartic.row(2) += (bow * 8.0 / 3.0) * side.transpose();
  return {bernstein::elevation_matrix(4, p.degree - 4) * quartic, duration_s};
}

}  // namespace

std::vector<Trajectory> initial_guesses(const Problem& p, int count, const SolveOptions& options) {
  std::vector<Trajectory> guesses;
  if (p.initial_guess) {
    const InitialGuess g = elevated(*p.initial_guess, p.degree);
    guesses.push_back({g.control_points, g.duration_s});
  }
  const std::size_t wanted = guesses.size() + static_cast<std::size_t>(count);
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
  for (int g = 0; guesses.size() < wanted; ++g) {
    const double bow =
        (g % 2 == 1 ? 1.0 : -1.0) * ((g + 1) / 2) * options.bow_fraction * std::max(length, 1.0);
    const auto curve = [&](double duration) { return smooth_curve(p, duration, bow, side); };
    const double duration = least_feasible_duration(
        p, curve, straight_line_time(p, length * (1.0 + std::abs(bow) / std::max(length, 1.0))));
    guesses.push_back(curve(options.guess_time_factor * duration));
  }
  return guesses;
}

namespace {

// The starts tried when none of initial_guesses' converged: in 2-D a curve along each way
// round the keep-outs, the shortest first (none in 3-D, where the ways do not fly over).
std::vector<Trajectory> corridor_guesses(const Problem& p, const SolveOptions& options) {
  std::vector<Trajectory> guesses;
  if (p.dimension != 2) return guesses;
  for (const Way& way : find_corridors(p).ways)
    guesses.push_back(curve_along(p, way, options.guess_time_factor));
  return guesses;
}

// What the stages of one solve() share.
struct Session {
  const Problem& problem;
  const model::ArousalModel* model;
  const SolveOptions& options;
  // Applications are reused: setting one up costs about as much as a small solve. `app`
  // has the options' Hessian (set_barrier_start before each solve); `fallback` is the
  // limited-memory one.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app, fallback;
  int iteration_limit;                   // app's
  std::shared_ptr<const Formulation> f;  // the current discretisation
  Summary summary;
  bool found = false;  // a start converged

  std::shared_ptr<const Formulation> formulation(const Discretisation& d) const {
    return std::make_shared<const Formulation>(*f, d);
  }
  void record(const Attempt& a) {
    if (options.verbose) log_attempt(a);
    summary.attempts.push_back(a);
  }
  // from_solution: the warm application, and with `duals` Ipopt's warm start from them.
  // cap > 0: at most that many iterations, and no limited-memory retry.
  Attempt attempt(const Formulation& on, const Trajectory& from, int start,
                  const Screening& screening, bool from_solution, const Duals* duals = nullptr,
                  int cap = 0);
  Attempt complete_working_set(std::shared_ptr<const Formulation>& on, Attempt a);
  // Every Ipopt run counts in the summary's effort, also those whose result is dropped.
  Attempt run(Ipopt::IpoptApplication& application, const Formulation& on, const Trajectory& from,
              int start, const SolveOptions& with, const Screening& screening, const Duals* duals) {
    Attempt a = run_attempt(application, on, on.pack(from), start, with, screening, duals);
    summary.solve_time_s += a.solve_time_s;
    summary.evaluation_time_s += a.evaluation_time_s;
    summary.ipopt_iterations += a.iterations;
    return a;
  }
};

// A later solve of the same start counts the iterations and time of the earlier ones.
void add_effort(Attempt& later, const Attempt& earlier) {
  later.iterations += earlier.iterations;
  later.solve_time_s += earlier.solve_time_s;
  later.evaluation_time_s += earlier.evaluation_time_s;
}

// A solve that the exact Hessian does not bring to convergence within
// SolveOptions::exact_hessian_patience iterations is done again with the limited-memory
// one: with a cubic arousal model, or with the acceleration limit's t_f^4 term, the
// Lagrangian can be so indefinite that Ipopt's regularisation stalls (measured: rest to
// rest over 10 m, |a| <= 1, N = 12, 16, 24 and 40; the intersection problem with the HMM
// of `make bench`).
Attempt Session::attempt(const Formulation& on, const Trajectory& from, int start,
                         const Screening& screening, bool from_solution, const Duals* duals,
                         int cap) {
  const Duals* multipliers = from_solution ? duals : nullptr;
  set_barrier_start(*app, multipliers != nullptr ? BarrierStart::point_and_multipliers
                          : from_solution        ? BarrierStart::point
                                                 : BarrierStart::guess);
  if (cap > 0) set_option(*app, "max_iter", std::min(cap, iteration_limit));
  Attempt a = run(*app, on, from, start, options, screening, multipliers);
  if (cap > 0) set_option(*app, "max_iter", iteration_limit);
  if (a.usable() || a.termination == Termination::abandoned ||
      a.termination == Termination::time_limit || cap > 0 ||
      !PlanningNlp::uses_exact_hessian(options))
    return a;
  SolveOptions limited = options;
  limited.hessian = Hessian::limited_memory;
  if (!Ipopt::IsValid(fallback)) fallback = make_application(limited);
  Attempt retry = run(*fallback, on, from, start, limited, screening, nullptr);
  add_effort(retry, a);
  retry.message += "; with the exact Hessian: " + a.message;
  return retry;
}

// Solves again, from the attempt's own solution, with the rows its solution comes near,
// until the working set holds every such row; then the attempt must meet every row. A
// warm re-solve that fails within SolveOptions::least_pass_iterations is done once with
// every row imposed, and that ends the rounds: with every row imposed the set is complete
// (a random scene went round eight times between the same two sets, each round a failed
// warm solve, its limited-memory retry and the solve with every row: 5 s of 6).
Attempt Session::complete_working_set(std::shared_ptr<const Formulation>& on, Attempt a) {
  for (int round = 0; round < 8 && a.usable(); ++round) {
    auto rows = near_rows(*on, {on->pack(a.trajectory)}, options);
    if (rows == on->discretisation().working_rows) break;
    Discretisation d = on->discretisation();
    d.working_rows = std::move(rows);
    auto larger = formulation(d);
    Attempt again =
        attempt(*larger, a.trajectory, a.start, {}, true, &a.duals, options.least_pass_iterations);
    const bool every_row = !again.usable();
    if (every_row) {
      d.working_rows.clear();
      larger = formulation(d);
      Attempt all = attempt(*larger, a.trajectory, a.start, {}, true);
      add_effort(all, again);
      again = std::move(all);
    }
    add_effort(again, a);
    a = std::move(again);
    on = larger;
    if (every_row) break;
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
void first_formulation(Session& session, const std::vector<Trajectory>& guesses,
                       bool own_guess_first) {
  Discretisation d;
  d.margin = session.options.constraint_margin;
  set_breaks(d, session.options.start_breaks);
  std::vector<Eigen::VectorXd> starts;
  for (const Trajectory& g : guesses) starts.push_back(session.f->pack(g));
  d.working_rows = near_rows(*session.f, starts, session.options);
  session.f = session.formulation(d);
  if (!own_guess_first) return;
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

// The order in which to try the guesses: the problem's own first, then the others from the
// least violation of any constraint (scaled; within `tolerance`, none) to the most, ties by
// cost. A guess that meets
// every limit mostly converges in a few iterations and gives the screening its incumbent
// early; the straight line through an obstacle is tried last.
std::vector<int> screening_order(const Formulation& f, const std::vector<Trajectory>& guesses,
                                 bool own_first, double tolerance) {
  std::vector<std::pair<double, double>> keys;
  for (const Trajectory& g : guesses) {
    const Eigen::VectorXd x = f.pack(g);
    // Violations within the feasibility tolerance are rounding (1e-13 on the intersection's
    // guesses): they tie, and the cost decides (sorted by them, the guess of cost 3.5e5 went
    // first and wandered for 141 iterations to the optimum the straight line reaches in 13).
    const double v = violation(f, x);
    keys.emplace_back(v <= tolerance ? 0.0 : v, f.cost(x).total);
  }
  std::vector<int> order(guesses.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin() + (own_first ? 1 : 0), order.end(),
                   [&](int a, int b) { return keys[a] < keys[b]; });
  return order;
}

// The problem's own guess solved with the warm barrier (SolveOptions::warm_initial_guess).
bool own_guess_is_warm(const Session& session) {
  return session.options.warm_initial_guess && session.problem.initial_guess.has_value();
}

// Every start, numbered from `first_start`; the usable one of least cost is the best.
// `own_guess_first`: guesses[0] is the problem's own initial guess.
void run_starts(Session& session, const std::vector<Trajectory>& guesses,
                const std::optional<Attempt>& kept, bool own_guess_first, int first_start) {
  const SolveOptions& o = session.options;
  Screening screening{std::nullopt, o.screening_iterations, o.screening_ratio,
                      o.screening_infeasibility, o.screening_infeasible_iterations};
  if (kept) screening.incumbent = kept->cost.total;
  Summary& s = session.summary;
  for (int g : screening_order(*session.f, guesses, own_guess_first, o.feasibility_tolerance)) {
    const bool warm = g == 0 && own_guess_first && own_guess_is_warm(session);
    Attempt a = session.complete_working_set(
        session.f, session.attempt(*session.f, guesses[g], first_start + g, screening, warm));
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
        std::string(session.found ? "every start ended worse than " : "no start converged from ") +
        session.options.initial_guess_name + ": returning it");
  }
}

// Until the penalty agrees with the dense rule, the cap holds between nodes and the hulls
// are tight: refine the discretisation and solve again from the best solution.
void refine(Session& session) {
  Summary& s = session.summary;
  const SolveOptions& o = session.options;
  bool solved = true;  // the pass's path was solved for on its discretisation
  // Each re-solve may take as many iterations as the solve it refines took (at least
  // SolveOptions::least_pass_iterations): the last solution meets every refined row, so a
  // pass that does not converge by then ends the refinement with that solution, which
  // costs less than the tail it cuts.
  // (The limited-memory Hessian, a comparison, needs many more iterations: uncapped.)
  const int cap =
      PlanningNlp::uses_exact_hessian(o) ? std::max(o.least_pass_iterations, s.best.iterations) : 0;
  for (int pass = 0;; ++pass) {
    Refinement r = measure(*session.f, s.best, o);
    if (!solved) r.iterations = 0;
    s.refinements.push_back(r);
    s.penalty_agrees = penalty_agrees(session.problem, r, o);
    s.hulls_tight = hulls_tight(r);
    if ((s.penalty_agrees && s.hulls_tight) || pass == o.max_refinements) return;
    auto next = session.formulation(refined(*session.f, s.best, r, o));
    // Split derivative pieces give slack that the next solution spends: it moves, and a
    // start with Ipopt's usual barrier does better than the warm one (rest to rest, N = 10
    // to 40: 23 to 34 iterations in all against 33 to 84 from the multipliers with the
    // adaptive barrier, and up to 230 with a fixed one, measured). A refined quadrature or
    // cap moves it little: the warm start keeps it near.
    const Discretisation& now = session.f->discretisation();
    const Discretisation& then = next->discretisation();
    const bool moves = now.speed_breaks != then.speed_breaks ||
                       now.acceleration_breaks != then.acceleration_breaks;
    // When only the pieces split, the last solution may still be optimal (rest to rest at
    // N = 5: the second split keeps it); a refined penalty rule or cap moves the cost and
    // its rows, and the check costs more than the warm re-solve it might save (19 ms on
    // the intersection at N = 40 against a 5-iteration re-solve).
    const bool only_pieces = moves && now.penalty_rule.breaks == then.penalty_rule.breaks &&
                             now.penalty_rule.panel_nodes == then.penalty_rule.panel_nodes &&
                             now.cap_peaks == then.cap_peaks;
    const Eigen::VectorXd from_point = next->pack(s.best.trajectory);
    Duals duals;
    if (only_pieces && feasible_everywhere(*next, from_point, o.feasibility_tolerance) &&
        stationary(*next, from_point, o.active_tolerance, o.stationarity_tolerance, duals)) {
      s.best.cost = next->cost(from_point);
      s.best.duals = std::move(duals);
      session.f = next;
      solved = false;
      continue;
    }
    solved = true;
    Attempt a =
        session.attempt(*next, s.best.trajectory, s.best.start, {}, !moves, &s.best.duals, cap);
    // The last solution meets the refined rows too: a re-solve that ends worse than it
    // has left its basin (measured on a test problem: 7.97 to 9.10) and is done again warm.
    const double from = next->cost(from_point).total;
    if (moves && (!a.usable() || a.cost.total > from)) {
      Attempt warm =
          session.attempt(*next, s.best.trajectory, s.best.start, {}, true, &s.best.duals, cap);
      add_effort(warm, a);
      if (warm.usable() && (!a.usable() || warm.cost.total < a.cost.total)) a = std::move(warm);
    }
    a = session.complete_working_set(next, std::move(a));
    session.record(a);
    if (!a.usable()) return;  // the last pass's figures stand, with its disagreement
    s.best = std::move(a);
    session.f = next;
  }
}

// One solve at the problem's own degree: the starts, the initial guess kept if no start
// beats it, the refinement.
Summary solve_at_degree(const Problem& problem, const model::ArousalModel* model,
                        const SolveOptions& options) {
  Discretisation plain;
  plain.margin = options.constraint_margin;
  set_breaks(plain, options.start_breaks);
  SolveOptions patient = options;
  if (PlanningNlp::uses_exact_hessian(options))
    patient.max_iterations = std::min(options.max_iterations, options.exact_hessian_patience);
  Session session{problem,
                  model,
                  options,
                  make_application(patient),
                  {},
                  patient.max_iterations,
                  std::make_shared<const Formulation>(problem, model, plain),
                  {}};
  check_cap_at_endpoints(*session.f);
  // Whether any way exists (the first way only: the others are searched for if needed).
  CorridorOptions first_way;
  first_way.ways = 1;
  if (const CorridorSearch search = find_corridors(problem, first_way); search.blocked) {
    Summary& s = session.summary;
    s.termination = s.best.termination = Termination::no_corridor;
    s.message = s.best.message = search.reason;
    s.formulation = session.f;
    return std::move(s);
  }
  const bool own_guess = problem.initial_guess.has_value();
  const std::vector<Trajectory> guesses =
      initial_guesses(problem, std::max(1, options.starts), options);
  first_formulation(session, guesses, own_guess);
  // The problem's own initial guess, if it already meets every constraint, is a result
  // that no start may make worse.
  std::optional<Attempt> kept;
  const Eigen::VectorXd guess = session.f->pack(guesses.front());
  if (problem.initial_guess &&
      feasible_everywhere(*session.f, guess, options.feasibility_tolerance)) {
    kept = Attempt{-1,
                   Termination::kept_initial_guess,
                   options.initial_guess_name,
                   0,
                   0.0,
                   0.0,
                   session.f->cost(guess),
                   guesses.front(),
                   {}};
  }
  run_starts(session, guesses, kept, own_guess, 0);
  // No start converged (and time is left): the ways round the keep-outs, each from its own
  // curve, numbered after the other starts. They are not the first starts: where the straight line
  // is free, or nearly (the grown discs block it more often than the clearances), the smooth curves
  // converged in fewer iterations on random scenes (docs/performance.md).
  const bool out_of_time = options.deadline && std::chrono::steady_clock::now() > *options.deadline;
  if (!session.found && !kept && !out_of_time) {
    const std::vector<Trajectory> ways = corridor_guesses(problem, options);
    if (!ways.empty()) {
      first_formulation(session, ways, false);
      run_starts(session, ways, std::nullopt, false, static_cast<int>(guesses.size()));
    }
  }
  if (kept) keep_or_polish(session, *kept);
  if (session.summary.best.usable()) refine(session);
  Summary& s = session.summary;
  s.termination = s.best.termination;
  s.message = s.best.message;
  s.formulation = session.f;
  for (Attempt& a : s.attempts) a.degree = problem.degree;
  s.best.degree = problem.degree;
  return std::move(s);
}

// `later` with the attempts and times of `earlier` before its own.
void prepend_effort(Summary& later, const Summary& earlier) {
  later.attempts.insert(later.attempts.begin(), earlier.attempts.begin(), earlier.attempts.end());
  later.solve_time_s += earlier.solve_time_s;
  later.evaluation_time_s += earlier.evaluation_time_s;
  later.ipopt_iterations += earlier.ipopt_iterations;
}

bool continues_from_lower_degree(const Problem& p, const SolveOptions& o) {
  return o.continuation_degree > 0 && p.degree >= 2 * o.continuation_degree && !p.initial_guess &&
         p.needs_model();
}

}  // namespace

Summary solve(const Problem& problem, const model::ArousalModel* model,
              const SolveOptions& options) {
  if (!continues_from_lower_degree(problem, options))
    return solve_at_degree(problem, model, options);
  // The starts at the lower degree, then one start at the problem's degree from its
  // optimum as the initial guess (elevated: the same curve, so the result is never worse);
  // if either fails, every start at the problem's degree.
  Problem lower = problem;
  lower.degree = options.continuation_degree;
  Summary earlier = solve_at_degree(lower, model, options);
  if (earlier.usable()) {
    SolveOptions one = options;
    one.starts = 1;
    // On the lower degree's pieces: elevated, each piece's control points are convex
    // combinations of its old ones, so the optimum meets those rows as it did. The equal
    // pieces that first_formulation would find for it are finer: three trees at N = 40
    // started with 16 speed and 16 acceleration pieces (1,232 rows, 505 ms) where the
    // degree-10 optimum's 6 and 8 (about 400 rows, 200 ms) are as tight (measured).
    one.start_breaks = breaks_of(earlier.formulation->discretisation());
    one.initial_guess_name =
        "the degree-" + std::to_string(options.continuation_degree) + " optimum (elevated)";
    Problem finer = problem;
    finer.initial_guess =
        InitialGuess{earlier.best.trajectory.control_points, earlier.best.trajectory.duration_s};
    Summary fine = solve_at_degree(finer, model, one);
    prepend_effort(fine, earlier);
    if (fine.usable()) return fine;
    earlier = std::move(fine);
  }
  Summary direct = solve_at_degree(problem, model, options);
  prepend_effort(direct, earlier);
  return direct;
}

}  // namespace saferoute::plan
