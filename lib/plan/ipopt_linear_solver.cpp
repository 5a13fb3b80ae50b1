#include "plan/ipopt_linear_solver.hpp"

#include <HSLLoader.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "plan/kkt.hpp"

namespace saferoute::plan {
namespace {

// MA27's default pivot threshold u (CNTL(1)); Ipopt overwrites it with ma27_pivtol.
constexpr double kDefaultThreshold = 0.1;

// MA27's INFO entries that Ipopt reads (0-based here).
enum Info {
  kFlag = 0,            // 0 ok, 3 singular (rank in kRank), -1 bad dimension
  kRank = 1,            // with flag 3
  kRealsNeeded = 4,     // after analysis: the A array's length
  kIntegersNeeded = 5,  // after analysis: the IW array's length
  kNegativeEigenvalues = 14,
  kInfoSize = 20,
};

std::mutex registry_mutex;
std::map<int, std::unique_ptr<kkt::Factorisation>> registry;
int next_number = 1;

kkt::Factorisation* find(int number) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  const auto it = registry.find(number);
  return it == registry.end() ? nullptr : it->second.get();
}

void initialise(ipfint* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = kDefaultThreshold;
}

void analyse(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, ipfint* /*iw*/,
             ipfint* /*liw*/, ipfint* ikeep, ipfint* /*iw1*/, ipfint* nsteps, ipfint* /*iflag*/,
             ipfint* /*icntl*/, double* /*cntl*/, ipfint* info, double* ops) {
  std::fill(info, info + kInfoSize, 0);
  std::vector<int> rows(irn, irn + *nz), columns(icn, icn + *nz);
  for (int& r : rows) --r;  // Fortran's 1-based indices
  for (int& c : columns) --c;
  try {
    auto f = std::make_unique<kkt::Factorisation>(*n, rows, columns);
    std::lock_guard<std::mutex> lock(registry_mutex);
    ikeep[0] = next_number++;
    registry.emplace(ikeep[0], std::move(f));
  } catch (const std::invalid_argument&) {
    info[kFlag] = -1;
    return;
  }
  info[kRealsNeeded] = std::max(*nz, 1);  // the values only: the factors live in the registry
  info[kIntegersNeeded] = 1;              // IW(1): the registry number
  *nsteps = 1;
  *ops = 0.0;
}

void factorise(ipfint* /*n*/, ipfint* /*nz*/, const ipfint* /*irn*/, const ipfint* /*icn*/,
               double* a, ipfint* /*la*/, ipfint* iw, ipfint* /*liw*/, ipfint* ikeep,
               ipfint* /*nsteps*/, ipfint* maxfrt, ipfint* /*iw1*/, ipfint* /*icntl*/, double* cntl,
               ipfint* info) {
  std::fill(info, info + kInfoSize, 0);
  kkt::Factorisation* f = find(ikeep[0]);
  if (!f) {
    info[kFlag] = -1;
    return;
  }
  iw[0] = ikeep[0];
  *maxfrt = 1;
  if (f->factorise(a, cntl[0]) == kkt::Factorisation::Status::singular) {
    info[kFlag] = 3;
    info[kRank] = f->rank();
  }
  info[kNegativeEigenvalues] = f->negative_eigenvalues();
}

void back_solve(ipfint* /*n*/, double* /*a*/, ipfint* /*la*/, ipfint* iw, ipfint* /*liw*/,
                double* /*w*/, ipfint* /*maxfrt*/, double* rhs, ipfint* /*iw1*/, ipfint* /*nsteps*/,
                ipfint* /*icntl*/, double* /*cntl*/) {
  if (kkt::Factorisation* f = find(iw[0])) f->solve(rhs);
}

}  // namespace

void register_kkt_solver() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(analyse, factorise, back_solve, initialise); });
}

KktSolverScope::KktSolverScope() {
  std::lock_guard<std::mutex> lock(registry_mutex);
  first_ = next_number;
}

KktSolverScope::~KktSolverScope() {
  std::lock_guard<std::mutex> lock(registry_mutex);
  registry.erase(registry.lower_bound(first_), registry.end());
}

}  // namespace saferoute::plan
