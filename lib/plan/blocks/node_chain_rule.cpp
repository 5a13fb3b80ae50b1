#include "plan/blocks/node_chain_rule.hpp"

namespace saferoute::plan::blocks {

void add_chain_rule(const NodeMaps& maps, double tf, const Eigen::MatrixXd& velocities,
                    const Eigen::MatrixXd& g, const std::vector<PlanarMatrix>& h,
                    Eigen::MatrixXd& hessian, const HeadRates* head) {
  const int d = static_cast<int>(velocities.cols());
  const Eigen::Index points = maps.values.cols(), tf_col = points * d;
  const Eigen::MatrixXd& b = maps.values;
  const Eigen::MatrixXd& dd = maps.derivatives;
  const Eigen::Index m = b.rows();
  Eigen::MatrixXd r1(m, d), r2(m, d);  // rows: (H_pv v)', (g_v + H_vv v)'
  double tt = 0.0;
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::VectorXd v = velocities.row(j).transpose();
    const PlanarMatrix& hj = h[static_cast<std::size_t>(j)];
    const Eigen::VectorXd hvv_v = hj.bottomRightCorner(d, d) * v;
    r1.row(j) = (hj.topRightCorner(d, d) * v).transpose();
    r2.row(j) = g.row(j).tail(d) + hvv_v.transpose();
    tt += v.dot(hvv_v) + 2.0 * g.row(j).tail(d).dot(v.transpose());
  }
  Eigen::MatrixXd pt = -(b.transpose() * r1) / tf - (dd.transpose() * r2) / (tf * tf);
  if (head != nullptr) {
    Eigen::MatrixXd r3(m, d), r4(m, d);  // rows: (H_pp a + H_pv c)', (H_vp a + H_vv c)'
    for (Eigen::Index j = 0; j < m; ++j) {
      const Eigen::VectorXd a = head->position.row(j).transpose();
      const Eigen::VectorXd c = head->velocity.row(j).transpose();
      const Eigen::VectorXd v = velocities.row(j).transpose();
      const PlanarMatrix& hj = h[static_cast<std::size_t>(j)];
      const Eigen::VectorXd hpp_a = hj.topLeftCorner(d, d) * a, hpv_c = hj.topRightCorner(d, d) * c;
      const Eigen::VectorXd hvp_a = hj.bottomLeftCorner(d, d) * a,
                            hvv_c = hj.bottomRightCorner(d, d) * c;
      r3.row(j) = (hpp_a + hpv_c).transpose();
      r4.row(j) = (hvp_a + hvv_c).transpose();
      hessian(tf_col, tf_col) += a.dot(hpp_a) + 2.0 * a.dot(hpv_c) + c.dot(hvv_c) -
                                 2.0 * (hvp_a + hvv_c).dot(v) / tf +
                                 g.row(j).head(d).dot(head->position2.row(j)) +
                                 g.row(j).tail(d).dot(head->velocity2.row(j));
    }
    pt += b.transpose() * r3 + dd.transpose() * r4 / tf;
  }
  Eigen::VectorXd w(m);
  for (int a = 0; a < d; ++a) {
    for (int c = 0; c < d; ++c) {
      const auto entry = [&](int row, int col) {
        for (Eigen::Index j = 0; j < m; ++j) w(j) = h[static_cast<std::size_t>(j)](row, col);
        return w.asDiagonal();
      };
      Eigen::MatrixXd block = b.transpose() * (entry(a, c) * b);
      block += b.transpose() * (entry(a, d + c) * dd) / tf;
      block += dd.transpose() * (entry(d + a, c) * b) / tf;
      block += dd.transpose() * (entry(d + a, d + c) * dd) / (tf * tf);
      hessian(Eigen::seqN(a, points, d), Eigen::seqN(c, points, d)) += block;
    }
    for (Eigen::Index k = 0; k < points; ++k) {  // the t_f row and column
      hessian(a + k * d, tf_col) += pt(k, a);
      hessian(tf_col, a + k * d) += pt(k, a);
    }
  }
  hessian(tf_col, tf_col) += tt / (tf * tf);
}

NodeStates node_states(const NodeMaps& maps, const Point& point) {
  return {maps.values * point.control_points,
          maps.derivatives * point.control_points / point.duration_s};
}

PlanarVector planar(const StateVector& g, int d) {
  PlanarVector out(2 * d);
  out << g.head(d), g.segment(3, d);
  return out;
}

PlanarMatrix planar(const StateMatrix& h, int d) {
  PlanarMatrix out(2 * d, 2 * d);
  out << h.topLeftCorner(d, d), h.block(0, 3, d, d), h.block(3, 0, d, d), h.block(3, 3, d, d);
  return out;
}

}  // namespace saferoute::plan::blocks
