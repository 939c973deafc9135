#include "dartcatch/rt/estimator/hit_predictor.hpp"

#include <cmath>

namespace dartcatch::rt {

std::optional<HitPrediction> predict_hit(const State6& x, const Cov6& p, std::int64_t t_ns, double q,
                                         double min_approach_speed) {
  const double z = x[2];
  const double vz = x[5];
  if (!(z > 0.0) || !(vz < -min_approach_speed)) return std::nullopt;
  // Gravity acts along y only, so z is linear in time and the crossing time is exact.
  const double tau = -z / vz;
  const Eigen::Matrix<double, 6, 6> phi = transition_matrix(tau);
  const State6 at_board = phi * x + gravity_input(tau);
  const Cov6 p_board = phi * p * phi.transpose() + process_noise(tau, q);

  // At the nominal crossing a z error δz shifts the crossing time by -δz/vz, and the point
  // slides along its path by v·δt in that time: that is the slope term.
  const double bvz = at_board[5];
  Eigen::Matrix<double, 2, 6> j = Eigen::Matrix<double, 2, 6>::Zero();
  j(0, 0) = 1.0;
  j(1, 1) = 1.0;
  j(0, 2) = -at_board[3] / bvz;
  j(1, 2) = -at_board[4] / bvz;

  HitPrediction hit;
  hit.xy = at_board.head<2>();
  const Eigen::Matrix2d cov = j * p_board * j.transpose();
  hit.covariance = 0.5 * (cov + cov.transpose());
  hit.t_impact_ns = t_ns + static_cast<std::int64_t>(std::llround(tau * 1e9));
  hit.velocity = at_board.tail<3>();
  return hit;
}

}  // namespace dartcatch::rt
