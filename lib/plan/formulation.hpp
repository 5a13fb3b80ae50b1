// The planning problem as a finite-dimensional nonlinear program, independent of the
// solver (Ipopt's adapter is in ipopt_solver.cpp; the unit tests check every derivative here,
// first and second, against finite differences).
//
// Variables: the interior control points P_1 .. P_{N-1} (P_0 and P_N are the start and the
// goal) and t_f, scaled to O(1): (P_k - c) / L with c the middle of start and goal and L
// their distance (at least 1 m), and t_f / T, T the straight-line time; then the penalty's
// excess variables (arousal units, unscaled). The constraints are written in physical
// units over all control points and t_f; the formulation maps their derivatives to the
// scaled variables.
//
// Cost: J = t_f + gamma * sum over humans of int_0^t_f max(0, f_beta(x(t)) - b_a)^2 dt, by a
// composite LGL rule (Discretisation::penalty_rule): J = t_f + gamma t_f sum_j w_j sum_h
// e_hj^2 with one excess variable e_hj per human and node and the rows e_hj >= f_h(x(s_j))
// - b_a (the block "arousal excess"). Minimising e^2 subject to e >= f - b_a gives e =
// max(0, f - b_a): the same cost, but smooth. The hinge's jump in second derivative, where
// a node's arousal crosses b_a, made Newton's method cycle (the intersection problem with
// the HMM: 200 iterations without converging at N = 15 to 25; with the excess variables
// it converges in tens). Constraints: a list of named blocks, each with its rows, bounds,
// values, Jacobian and Hessian, all on control points so that by the convex-hull property
// they hold on the whole continuous curve:
//   boundary velocity   N (P_1 - P_0) = v_0 t_f and N (P_N - P_{N-1}) = v_f t_f (m);
//   speed               |V_j|^2 <= v_max^2 for every control point V_j of the velocity
//                       curve after subdivision at Discretisation::speed_breaks
//                       (written |t_f V_j|^2 / (v_max T)^2 - (t_f / T)^2 <= 0);
//   acceleration        the same for the acceleration curve (acceleration_breaks), with
//                       (t_f / T)^4;
//   clearance <name>    every Bernstein coefficient of |p(t) - q|^2 (+ the height offset),
//                       on each piece (Discretisation::clearance_breaks), >= r^2 (scaled
//                       by 1 / r^2);
//   arousal excess <h>  f_beta(x(s_j)) - e_hj <= b_a at the penalty rule's nodes;
//   arousal cap <name>  f_beta(x(t_j)) <= A at the cap nodes t_j (with Problem::max_arousal).
// The region box is a bound on the variables, not a block: Ipopt keeps bounds exactly.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/model.hpp"
#include "plan/arousal.hpp"
#include "plan/problem.hpp"
#include "plan/quadrature.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

// The dense rule that checks the optimiser's quadrature of the penalty: adaptive
// Gauss-Kronrod 7-15 from 64 panels to a relative error estimate of 1e-8.
inline constexpr GaussKronrodOptions kDensePenaltyRule{1e-8, 1e-14, 64, 30};

struct Cost {
  double total = 0.0;
  double time_s = 0.0;   // t_f
  double penalty = 0.0;  // gamma * the integral
};

// The time a rest-to-rest straight flight of `length_m` takes under the problem's limits
// (bang-bang or trapezoidal speed profile): the reference time T and the start of t_f.
double straight_line_time(const Problem& problem, double length_m);

// What the solver may refine between solves of the same problem.
struct Discretisation {
  Rule penalty_rule;  // empty: LGL with problem.nodes() nodes
  // The arousal cap holds at the penalty rule's nodes and at these (s in [0, 1]): the
  // peaks that the solver found between nodes.
  std::vector<double> cap_peaks;
  // The pieces of the velocity and of the acceleration curve whose control points are
  // bounded, as break points in [0, 1] (0 first, 1 last); empty: problem.derivative_pieces
  // equal pieces. The solver splits only the pieces where the bound is loose.
  std::vector<double> speed_breaks, acceleration_breaks;
  // The pieces of the path on which its squared distance to each keep-out zone is bounded
  // by its coefficients; empty: problem.clearance_pieces equal pieces.
  std::vector<double> clearance_breaks;
  // A working set: the rows of a clearance block that are imposed, by block name (1:
  // imposed); a block not named imposes every row. The solver starts
  // with the rows near their bounds and adds any that its solution comes near, so that the
  // KKT systems stay small (MUMPS factors the dense rows as one front: its cost grows as
  // the cube of the rows).
  std::map<std::string, std::vector<char>> working_rows;
  // Every inequality is imposed with this margin in its scaled, dimensionless units, so
  // that Ipopt's tolerances (bound relaxation and constraint violation 1e-8) never leave
  // a limit exceeded: the verified figures meet the limits exactly.
  double margin = 1e-7;
};

// Where the pieces of the clearance, speed and acceleration rows begin and end (a
// Discretisation's breaks); an empty list: the problem's equal pieces.
struct PieceBreaks {
  std::vector<double> clearance, speed, acceleration;
};
PieceBreaks breaks_of(const Discretisation& d);
void set_breaks(Discretisation& d, const PieceBreaks& breaks);

// A solve's multipliers in the formulation's own terms, to start a refined problem from:
// the rows' by block name (every row of the block; 0 where it was not imposed), and the
// bounds' on the trajectory's variables (the excess variables have none).
struct Duals {
  std::map<std::string, Eigen::VectorXd> rows;
  Eigen::VectorXd lower, upper;
};

// The physical unknowns: all control points (row-major, (N + 1) x dimension), t_f, then
// the excess variables (human by human, node by node). Blocks write their derivatives in
// these; the formulation maps them to the variables.
struct Point {
  const bernstein::Points& control_points;
  double duration_s;
  const Eigen::VectorXd* excess = nullptr;  // empty without a penalty
};

// n equal pieces of [0, 1] as break points.
std::vector<double> uniform_breaks(int pieces);

// One Jacobian entry: row within the block, physical column, value.
using JacobianSink = std::function<void(int, int, double)>;

class ConstraintBlock {
 public:
  virtual ~ConstraintBlock() = default;
  const std::string& name() const { return name_; }
  int rows() const { return static_cast<int>(lower_.size()); }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  virtual void values(const Point& point, Eigen::Ref<Eigen::VectorXd> out) const = 0;
  // Emits every structural nonzero, whatever its value, in the same order on every call.
  virtual void jacobian(const Point& point, const JacobianSink& sink) const = 0;
  // The same entries with any values: the Jacobian itself unless a block can do it cheaper.
  virtual void structure(const Point& point, const JacobianSink& sink) const {
    jacobian(point, sink);
  }
  // hessian += sum_i weights(i) * the Hessian of row i (physical unknowns, full matrix).
  virtual void add_hessian(const Point& point, const Eigen::Ref<const Eigen::VectorXd>& weights,
                           Eigen::MatrixXd& hessian) const = 0;

 protected:
  ConstraintBlock(std::string name, Eigen::VectorXd lower, Eigen::VectorXd upper)
      : name_(std::move(name)), lower_(std::move(lower)), upper_(std::move(upper)) {}

 private:
  std::string name_;
  Eigen::VectorXd lower_, upper_;
};

class Formulation {
 public:
  // `model` may be null when the problem needs none (Problem::needs_model()); given, it
  // also serves the verification's arousal figures when gamma is 0.
  Formulation(const Problem& problem, const model::ArousalModel* model,
              Discretisation discretisation = {});
  // The problem and model of `like` (its model's derivative tables shared, not rebuilt) on
  // another discretisation: the solver's refinement builds one per pass.
  Formulation(const Formulation& like, Discretisation discretisation);
  ~Formulation();
  // The blocks refer to the formulation's own problem and model: it stays where it is built.
  Formulation(const Formulation&) = delete;
  Formulation& operator=(const Formulation&) = delete;

  int variables() const { return variables_; }
  // The excess variables per human: the penalty rule's node count, 0 without a penalty.
  int excess_per_human() const { return excess_per_human_; }
  int constraints() const { return constraints_; }   // the imposed rows
  int all_constraints() const { return all_rows_; }  // also those left out of the working set
  double reference_time() const { return reference_time_; }
  const Problem& problem() const { return problem_; }
  const Discretisation& discretisation() const { return discretisation_; }
  // Where the arousal cap is imposed: the penalty rule's nodes and the cap peaks.
  std::vector<double> cap_nodes() const;
  const std::vector<std::unique_ptr<ConstraintBlock>>& blocks() const { return blocks_; }
  // "speed 3": the block of an imposed constraint row and the row's index within it.
  std::string row_name(int row) const;

  Eigen::VectorXd pack(const Trajectory& trajectory) const;
  Trajectory unpack(const Eigen::VectorXd& x) const;
  void variable_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const;
  void constraint_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const;

  // The cost of the variables (with their excess variables: after pack(), the paper's
  // cost of the trajectory by the rule).
  Cost cost(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr) const;
  // The Hessian of the cost in the scaled variables (dense, symmetric).
  Eigen::MatrixXd cost_hessian(const Eigen::VectorXd& x) const;
  // max(0, f_h(x(s_j)) - b_a) at the penalty rule's nodes, human by human (empty without a
  // penalty): the excess variables that pack() sets.
  Eigen::VectorXd node_excess(const Trajectory& trajectory) const;
  Eigen::VectorXd constraint_values(const Eigen::VectorXd& x) const;
  // Every row of every block, imposed or not, and their bounds.
  Eigen::VectorXd all_constraint_values(const Eigen::VectorXd& x) const;
  void all_constraint_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const;
  // Block and row within it of row i of all_constraint_values.
  std::pair<const ConstraintBlock*, int> locate(int row) const;

  // The Jacobian's nonzeros: a fixed (row, column) structure, and values in its order.
  struct Entry {
    int row, column;
  };
  const std::vector<Entry>& jacobian_structure() const { return structure_; }
  Eigen::VectorXd jacobian_values(const Eigen::VectorXd& x) const;
  // sigma * the cost's Hessian + sum_i lambda_i * constraint i's Hessian, scaled variables.
  Eigen::MatrixXd lagrangian_hessian(const Eigen::VectorXd& x, double sigma,
                                     const Eigen::VectorXd& lambda) const;
  // Its nonzeros: the lower triangle of the trajectory's variables (dense), and of each
  // excess variable its diagonal and its entry with t_f; values in the structure's order.
  const std::vector<Entry>& hessian_structure() const { return hessian_structure_; }
  Eigen::VectorXd hessian_values(const Eigen::VectorXd& x, double sigma,
                                 const Eigen::VectorXd& lambda) const;

  // The multipliers of Ipopt's solution (imposed rows; bounds on all variables) by block,
  // and back for this formulation at x: a block of the same size takes its own, the
  // excess rows take 2 gamma t_f w_j e_j / T (stationarity in e_j of Ipopt's objective
  // J / T), every other row 0.
  Duals duals(const Eigen::VectorXd& lambda, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper) const;
  void multipliers(const Duals& duals, const Eigen::VectorXd& x, Eigen::VectorXd& lambda,
                   Eigen::VectorXd& lower, Eigen::VectorXd& upper) const;

  // The integrand max(0, f - b_a)^2 summed over humans at normalised time s.
  double penalty_integrand(const StateEvaluator& trajectory, double s) const;
  // gamma * the penalty integral by the dense rule (kDensePenaltyRule).
  double dense_penalty(const Trajectory& trajectory) const;
  // f_beta of a human for the robot in a state of the planning space (the head where it is
  // at the state's time), and at normalised time s of a trajectory (needs the model).
  double predicted_arousal(const Human& human, const State& state) const;
  // The state's distance from the model's training support over its radius (NaN: none).
  double support_ratio(const Human& human, const State& state) const;
  double predicted_arousal(const Human& human, const StateEvaluator& trajectory, double s) const;
  const ArousalField* arousal() const { return arousal_.get(); }

 private:
  Formulation(const Problem& problem, std::shared_ptr<const ArousalField> arousal,
              Discretisation discretisation);
  int index(int control_point, int axis) const;
  int duration_index() const { return (degree_ - 1) * dimension_; }
  int excess_count() const { return excess_per_human_ * static_cast<int>(problem_.humans.size()); }
  // The variable of a physical column (-1: a fixed control point) and its scale.
  std::pair<int, double> variable_of(int column) const;
  Eigen::MatrixXd scaled_hessian(const Eigen::MatrixXd& physical) const;
  // h += sigma * the cost's Hessian (scaled variables).
  void add_cost_hessian(const Eigen::VectorXd& x, double sigma, Eigen::MatrixXd& h) const;
  // Calls blocks_[b]->jacobian (or structure) at the point of x, and sink(row, physical
  // column, value) for each entry of an imposed row (row: its index among them). A
  // template, so that an entry costs one indirect call, the block's: a Jacobian has tens of
  // thousands of entries at high degree (rest to rest, N = 40: 31,000).
  template <class Sink>
  void each_jacobian(const Eigen::VectorXd& x, Sink&& sink, bool structure_only = false) const;

  Problem problem_;
  Discretisation discretisation_;
  std::shared_ptr<const ArousalField> arousal_;
  int degree_, dimension_, variables_, constraints_ = 0;
  int excess_per_human_ = 0;
  int first_excess_block_ = 0;        // blocks_ index of human 1's excess rows
  double reference_time_;             // T (s)
  double length_scale_;               // L (m)
  Eigen::VectorXd origin_;            // c (m)
  Eigen::MatrixXd node_values_;       // M x (N + 1): p at the penalty rule's nodes
  Eigen::MatrixXd node_derivatives_;  // M x (N + 1): dp/ds there
  std::vector<std::unique_ptr<ConstraintBlock>> blocks_;
  std::vector<int> block_offsets_;  // in the numbering of all rows
  int all_rows_ = 0;
  std::vector<int> imposed_;   // all-row index of each imposed row
  std::vector<int> position_;  // imposed index of each row, -1 where it is left out
  std::vector<Entry> structure_, hessian_structure_;
};

}  // namespace saferoute::plan
