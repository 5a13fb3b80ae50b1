// The NLP solver of the planner: Ipopt 3.11 (interior point) on a Formulation, as Ipopt's
// TNLP, with the options and the linear solver that SolveOptions name (the condensed KKT
// factorisation of plan/kkt.hpp by default, MUMPS for comparison). Ipopt's own types and
// status codes stay inside ipopt_solver.cpp.
#pragma once

#include <cstdint>
#include <memory>

#include "plan/nlp_solver.hpp"
#include "plan/solve_types.hpp"

namespace saferoute::plan {

// A solver with the options' Hessian, derivatives, linear solver, tolerances, deadline and
// verbosity (SolveOptions::max_iterations is overridden by each run's limit). One serves
// every run of a solve: setting one up costs about as much as a small solve.
std::unique_ptr<NlpSolver> make_ipopt_solver(const SolveOptions& options);

// How often Ipopt has read its clock through this library's CpuTime (see
// ipopt_solver.cpp): it grows during a solve when the library's cheap clock has replaced
// Ipopt's own.
std::uint64_t ipopt_clock_reads();

}  // namespace saferoute::plan
