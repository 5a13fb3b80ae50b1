#include "plan/solve_types.hpp"

#include "io/csv.hpp"

namespace saferoute::plan {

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
