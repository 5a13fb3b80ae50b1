// What path-plan writes: the path document (schemas/path.schema.json), a dense sampling
// of the trajectory (CSV), the convex hulls after de Casteljau subdivision (CSV), and its
// messages about a failed or unsettled result.
#pragma once

#include <string>

#include "io/json.hpp"
#include "plan/formulation.hpp"
#include "plan/solver.hpp"
#include "plan/verify.hpp"

namespace saferoute::plan {

io::Json path_to_json(const SolveOptions& options, const Summary& result,
                      const Verification& verification);

// On stderr: why there is no path (each attempt's message and iterations, each failure of
// the verification), one error line each.
void report_failure(const Summary& result, const Verification& verification);
// On stderr: what is still unsettled in a usable result after the last refinement (the
// penalty's rules disagree, a derivative hull is loose), a warning each.
void warn_unsettled(const Summary& result, double hull_tolerance);

// `count` >= 2 rows at uniform times over [0, t_f]: t_s, position (x_m, y_m, z_m), velocity,
// acceleration, speed_mps, and per human h: d_h<h>_m and (with a model) arousal_h<h>.
std::string samples_csv(const Formulation& formulation, const Trajectory& trajectory, int count);

// The horizontal (x, y) convex hull of each of the 2^levels pieces of the curve after
// `levels` rounds of de Casteljau subdivision at the middle: piece, vertex, x_m, y_m.
// Each hull's first vertex is repeated at its end, so plotting the rows closes it.
std::string hulls_csv(const Trajectory& trajectory, int levels);

}  // namespace saferoute::plan
