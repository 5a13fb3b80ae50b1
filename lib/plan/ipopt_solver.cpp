#include "plan/ipopt_solver.hpp"

#include <time.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <IpUtils.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "plan/ipopt_linear_solver.hpp"
#include "plan/refinement.hpp"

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
  const bool exact = uses_exact_hessian(options);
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
  set_option(*app, "tol", options.tuning.tolerance);
  set_option(*app, "constr_viol_tol", options.tuning.tolerance);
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
  const bool meets = feasible(f, nlp->solution(), options.tuning.feasibility_tolerance);
  a.termination = nlp->out_of_time() ? Termination::time_limit : termination_of(status, meets);
  a.message = std::string(termination_name(a.termination)) + " (Ipopt " + ipopt_status_name(status);
  if ((status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level) && !meets)
    a.message += ", constraints not met";
  if (nlp->abandoned_infeasible())
    a.message += ", infeasible for " +
                 std::to_string(options.tuning.screening_infeasible_iterations) +
                 " iterations in a row with a solution found";
  else if (nlp->abandoned())
    a.message += ", above " + io::format_general(options.tuning.screening_ratio, 3) +
                 " times the best cost after " +
                 std::to_string(options.tuning.screening_iterations) + " iterations";
  a.message += ")";
  return a;
}

// Ipopt behind the NlpSolver interface: one application, its options set before each run.
class IpoptSolver : public NlpSolver {
 public:
  explicit IpoptSolver(const SolveOptions& options)
      : options_(options), app_(make_application(options)) {}

  Attempt run(const Formulation& f, const Eigen::VectorXd& x0, int start, BarrierStart barrier,
              const Screening& screening, const Duals* duals, int max_iterations) override {
    set_barrier_start(*app_, barrier);
    set_option(*app_, "max_iter", max_iterations);
    return run_attempt(*app_, f, x0, start, options_, screening, duals);
  }

 private:
  SolveOptions options_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

}  // namespace

std::unique_ptr<NlpSolver> make_ipopt_solver(const SolveOptions& options) {
  return std::make_unique<IpoptSolver>(options);
}

}  // namespace saferoute::plan
