#include "plan/solve_types.hpp"

#include "io/csv.hpp"

namespace saferoute::plan {

namespace {

// The first setting out of its range, in words; empty when every one is within.
std::string first_invalid(const SolveOptions& o) {
  const SolveTuning& t = o.tuning;
  const std::pair<bool, const char*> checks[] = {
      {o.starts >= 1, "starts must be at least 1"},
      {o.max_iterations >= 1, "max_iterations must be at least 1"},
      {o.max_refinements >= 0, "max_refinements must not be negative"},
      {o.hull_tolerance > 0.0 && o.hull_tolerance < 1.0, "hull_tolerance must be in (0, 1)"},
      {o.continuation_degree == 0 || o.continuation_degree >= 3,
       "continuation_degree must be 0 (off) or at least 3"},
      {t.exact_hessian_patience >= 1, "tuning.exact_hessian_patience must be at least 1"},
      {t.tolerance > 0.0, "tuning.tolerance must be positive"},
      {t.constraint_margin > t.tolerance,
       "tuning.constraint_margin must exceed tuning.tolerance (Ipopt's tolerances would leave "
       "limits exceeded)"},
      {t.feasibility_tolerance >= t.constraint_margin,
       "tuning.feasibility_tolerance must be at least tuning.constraint_margin"},
      {t.active_tolerance > 0.0 && t.stationarity_tolerance > 0.0,
       "tuning.active_tolerance and tuning.stationarity_tolerance must be positive"},
      {t.bow_fraction > 0.0, "tuning.bow_fraction must be positive"},
      {t.guess_time_factor >= 1.0, "tuning.guess_time_factor must be at least 1"},
      {t.screening_iterations >= 1 && t.screening_infeasible_iterations >= 1,
       "tuning.screening_iterations and screening_infeasible_iterations must be at least 1"},
      {t.screening_ratio >= 1.0, "tuning.screening_ratio must be at least 1"},
      {t.screening_infeasibility > 0.0, "tuning.screening_infeasibility must be positive"},
      {t.penalty_agreement > 0.0 && t.penalty_agreement_absolute >= 0.0,
       "tuning.penalty_agreement must be positive (and its absolute part not negative)"},
      {t.least_pass_iterations >= 1, "tuning.least_pass_iterations must be at least 1"},
      {t.max_derivative_pieces >= 1, "tuning.max_derivative_pieces must be at least 1"},
      {t.clearance_window >= 0.0, "tuning.clearance_window must not be negative"},
  };
  for (const auto& [holds, what] : checks)
    if (!holds) return what;
  return {};
}

}  // namespace

bool SolveOptions::validate(std::string* error) const {
  const std::string why = first_invalid(*this);
  if (error != nullptr) *error = why;
  return why.empty();
}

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

}  // namespace saferoute::plan
