// Ipopt's linear solver for the planner: kkt::Factorisation behind the MA27 calling
// convention. Debian's Ipopt 3.11 is built with the linear-solver loader, whose installed
// header (HSLLoader.h) lets a program supply the MA27 routines at run time (LSL_setMA27);
// Ipopt then drives them with linear_solver = ma27, reading the inertia and the rank from
// MA27's INFO array as it does for HSL's own code. Nothing of HSL is used or needed.
//
// MA27 keeps its state in the caller's arrays; this one keeps each factorisation in a
// registry and its number in IKEEP(1) and IW(1). Ipopt never says when it drops one, so
// the factorisations made while a KktSolverScope lives are freed when it ends.
#pragma once

namespace saferoute::plan {

// Installs the MA27 entry points in Ipopt (once per process; thread-safe).
void register_kkt_solver();

// Every Ipopt solve with the registered solver runs inside one of these.
class KktSolverScope {
 public:
  KktSolverScope();
  ~KktSolverScope();
  KktSolverScope(const KktSolverScope&) = delete;
  KktSolverScope& operator=(const KktSolverScope&) = delete;

 private:
  int first_;  // the first registry number of this scope
};

}  // namespace saferoute::plan
