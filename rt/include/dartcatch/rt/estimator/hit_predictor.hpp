#pragma once
// Where and when the tracked point crosses the board plane z = 0, in closed form (z is linear
// in time), with the 2x2 covariance of the hit point (state covariance propagated to the
// crossing, including process noise, and the crossing-time uncertainty through the slope).
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "dartcatch/rt/estimator/ballistic_filter.hpp"

namespace dartcatch::rt {

struct HitPrediction {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();       // on z = 0, metres
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // m²
  std::int64_t t_impact_ns = 0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // of the tracked point at the crossing
};

// nullopt unless the point is in front of the board (z > 0) and moving toward it
// (vz < -min_approach_speed).
std::optional<HitPrediction> predict_hit(const State6& x, const Cov6& p, std::int64_t t_ns, double q,
                                         double min_approach_speed = 0.5);

}  // namespace dartcatch::rt
