// What the constraint blocks share: the robot's state at a rule's nodes and the chain rule
// that maps a function of (position, velocity) at the nodes to the physical unknowns
// (control points and t_f). Internal to lib/plan.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <vector>

#include "plan/arousal.hpp"
#include "plan/formulation.hpp"

namespace saferoute::plan::blocks {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The physical column of control point k's axis (row-major control points, then t_f).
inline int column(int control_point, int axis, int dimension) {
  return control_point * dimension + axis;
}

// The second derivatives of a function phi(p, v) summed over the nodes of a rule, with
// p = B P and v = D P / t_f (B, D: M x (N + 1)), mapped to the physical unknowns (P, t_f).
// g: M x 2d (d phi / dp, d phi / dv per node, already weighted); h: the M weighted
// 2d x 2d Hessians. With dv/dt_f = -v / t_f:
//   d2/dP_k dP_l = B_k B_l H_pp + (B_k D_l H_pv + D_k B_l H_vp) / t_f + D_k D_l H_vv / t_f^2
//   d2/dP_k dt_f = -B_k H_pv v / t_f - D_k (g_v + H_vv v) / t_f^2
//   d2/dt_f^2    = sum (v' H_vv v + 2 g_v . v) / t_f^2
// A moving head h(t) moves the relative position p - h(s t_f) and velocity v - h'(s t_f)
// with t_f, per node (HeadRates, M x d each): at the rates a = -s h'(s t_f) and
// c = -s h''(s t_f), and with the second derivatives a2 = -s^2 h'', c2 = -s^2 h''' there.
// With z = (p, v) and dz/dt_f = (a, c - v / t_f), this adds
//   d2/dP_k dt_f += B_k (H_pp a + H_pv c) + D_k (H_vp a + H_vv c) / t_f
//   d2/dt_f^2    += a' H_pp a + 2 a' H_pv c + c' H_vv c - 2 (a' H_pv + c' H_vv) v / t_f
//                   + g_p . a2 + g_v . c2
// (a constant velocity: c = a2 = c2 = 0).
struct HeadRates {
  Eigen::MatrixXd position, velocity, position2, velocity2;
};
struct NodeMaps {
  const Eigen::MatrixXd& values;       // B
  const Eigen::MatrixXd& derivatives;  // D (d/ds)
};
// A node's (p, v) Hessian of the planning space: 4 x 4 in 2-D, 6 x 6 in 3-D, kept inline
// (no heap allocation per node).
using PlanarMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using PlanarVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;

void add_chain_rule(const NodeMaps& maps, double tf, const Eigen::MatrixXd& velocities,
                    const Eigen::MatrixXd& g, const std::vector<PlanarMatrix>& h,
                    Eigen::MatrixXd& hessian, const HeadRates* head = nullptr);

// The robot's state at the nodes: positions B P and velocities D P / t_f (M x d).
struct NodeStates {
  Eigen::MatrixXd positions, velocities;
};
NodeStates node_states(const NodeMaps& maps, const Point& point);

// The planning-space part (position and velocity axes) of the model's 6-d derivatives.
PlanarVector planar(const StateVector& g, int d);
PlanarMatrix planar(const StateMatrix& h, int d);

}  // namespace saferoute::plan::blocks
