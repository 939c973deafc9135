#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "dartcatch/rt/estimator/ballistic_filter.hpp"
#include "dartcatch/rt/estimator/hit_predictor.hpp"

namespace dartcatch::rt {
namespace {

// Noise-free flight under gravity, no drag: the model's own truth.
struct Flight {
  Eigen::Vector3d p0{0.08, 0.05, 2.4};
  Eigen::Vector3d v0{-0.3, 1.4, -6.5};
  State6 at(double t) const {
    State6 x;
    x.head<3>() = p0 + v0 * t;
    x[1] -= 0.5 * kGravity * t * t;
    x.tail<3>() = v0;
    x[4] -= kGravity * t;
    return x;
  }
  double impact_time() const { return -p0.z() / v0.z(); }
};

std::int64_t ns(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

Cov6 loose_prior() {
  Cov6 p = Cov6::Zero();
  p.topLeftCorner<3, 3>() = 1e-4 * Eigen::Matrix3d::Identity();
  p.bottomRightCorner<3, 3>() = 0.25 * Eigen::Matrix3d::Identity();
  return p;
}

TEST(BallisticModel, ProcessNoiseIsTheWhiteAccelerationModel) {
  const double h = 0.02, q = 3.0;
  const Cov6 noise = process_noise(h, q);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_DOUBLE_EQ(noise(axis, axis), h * h * h / 3.0 * q);
    EXPECT_DOUBLE_EQ(noise(axis, axis + 3), h * h / 2.0 * q);
    EXPECT_DOUBLE_EQ(noise(axis + 3, axis), h * h / 2.0 * q);
    EXPECT_DOUBLE_EQ(noise(axis + 3, axis + 3), h * q);
  }
  EXPECT_DOUBLE_EQ(noise(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(noise(0, 4), 0.0);
  // Backwards the same noise, carried back through the dynamics; still positive definite.
  const Eigen::Matrix<double, 6, 6> back = transition_matrix(-h);
  EXPECT_NEAR((process_noise(-h, q) - back * noise * back.transpose()).norm(), 0.0, 1e-15);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Cov6>(process_noise(-h, q)).eigenvalues().minCoeff(), 0.0);
}

TEST(BallisticModel, TransitionAndGravityFollowTheFlight) {
  const Flight flight;
  for (const double h : {0.02, 0.0371, -0.05, 0.2}) {
    const State6 x = transition_matrix(h) * flight.at(0.1) + gravity_input(h);
    EXPECT_NEAR((x - flight.at(0.1 + h)).norm(), 0.0, 1e-12) << "h = " << h;
  }
}

TEST(BallisticFilter, FollowsNoiseFreeFlightThroughIrregularSteps) {
  const Flight flight;
  BallisticFilter filter(flight.at(0.0), loose_prior(), 0, 4.0);
  const Eigen::Matrix3d r = Eigen::Vector3d(4e-6, 4e-6, 2.5e-5).asDiagonal();
  // 20 ms steps with jitter, and a missed frame (the 40 ms gap from 0.0403 to 0.0802).
  for (const double t : {0.0198, 0.0403, 0.0802, 0.1001, 0.1197, 0.1403, 0.1599}) {
    filter.predict_to(ns(t));
    filter.update(flight.at(t).head<3>(), r);
    EXPECT_NEAR((filter.state() - flight.at(t)).norm(), 0.0, 1e-9) << "t = " << t;
  }
  const Cov6& p = filter.covariance();
  EXPECT_NEAR((p - p.transpose()).norm(), 0.0, 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Cov6>(p).eigenvalues().minCoeff(), 0.0);
  // The filter must have learned: tighter than the prior (with q = 4 the velocity keeps a
  // floor of about 0.2 m/s).
  EXPECT_LT(p(3, 3), 0.25 * loose_prior()(3, 3));
  EXPECT_LT(p(0, 0), r(0, 0));
}

TEST(BallisticFilter, CorrectsAWrongPriorFromMeasurements) {
  // With position measurements only, the velocity has to come from the dynamics; a filter
  // whose Φ or Γ were wrong would not converge onto the flight.
  const Flight flight;
  State6 wrong = flight.at(0.0);
  wrong.head<3>() += Eigen::Vector3d(0.01, -0.01, 0.02);
  wrong.tail<3>() += Eigen::Vector3d(0.4, -0.5, 0.6);
  BallisticFilter filter(wrong, loose_prior(), 0, 0.0);
  const Eigen::Matrix3d r = 1e-10 * Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 12; ++k) {
    const double t = 0.02 * k;
    filter.predict_to(ns(t));
    filter.update(flight.at(t).head<3>(), r);
  }
  EXPECT_NEAR((filter.state().head<3>() - flight.at(0.24).head<3>()).norm(), 0.0, 1e-6);
  EXPECT_NEAR((filter.state().tail<3>() - flight.at(0.24).tail<3>()).norm(), 0.0, 1e-3);
}

TEST(BallisticFilter, JosephUpdateEqualsTheOptimalGainForm) {
  Cov6 p = loose_prior();
  p(0, 3) = p(3, 0) = 0.002;
  p(2, 5) = p(5, 2) = -0.003;
  const Eigen::Matrix3d r = Eigen::Vector3d(1e-5, 2e-5, 9e-5).asDiagonal();
  BallisticFilter filter(State6::Zero(), p, 0, 1.0);
  filter.update(Eigen::Vector3d(0.01, 0.0, -0.02), r);
  const Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + r;
  const Eigen::Matrix<double, 6, 3> k = p.leftCols<3>() * s.inverse();
  Eigen::Matrix<double, 6, 6> i_kc = Eigen::Matrix<double, 6, 6>::Identity();
  i_kc.leftCols<3>() -= k;
  EXPECT_NEAR((filter.covariance() - i_kc * p).norm(), 0.0, 1e-12);
  EXPECT_NEAR((filter.state() - k * Eigen::Vector3d(0.01, 0.0, -0.02)).norm(), 0.0, 1e-12);
}

TEST(BallisticFilter, PredictsBackwardsAndForwards) {
  const Flight flight;
  BallisticFilter filter(flight.at(0.1), loose_prior(), ns(0.1), 4.0);
  filter.predict_to(ns(0.05));
  EXPECT_NEAR((filter.state() - flight.at(0.05)).norm(), 0.0, 1e-12);
  EXPECT_GT(filter.covariance()(0, 0), loose_prior()(0, 0));  // uncertainty grows backwards too
  filter.predict_to(ns(0.1));
  EXPECT_NEAR((filter.state() - flight.at(0.1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(filter.time_ns(), ns(0.1));
}

// A filter settled on a flight, then predicted to the next measurement time.
BallisticFilter settled_filter(const Eigen::Matrix3d& r, double t_next) {
  const Flight flight;
  BallisticFilter filter(flight.at(0.0), loose_prior(), 0, 4.0);
  for (int k = 1; k <= 10; ++k) {
    filter.predict_to(ns(0.02 * k));
    filter.update(flight.at(0.02 * k).head<3>(), r);
  }
  filter.predict_to(ns(t_next));
  return filter;
}

// A point `sigmas` standard deviations off along each principal axis of the innovation
// covariance: d² = 3 sigmas².
Eigen::Vector3d offset_along_principal_axes(const BallisticFilter& filter, const Eigen::Matrix3d& r, double sigmas) {
  const Eigen::Matrix3d s = filter.covariance().topLeftCorner<3, 3>() + r;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(s);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) offset += sigmas * std::sqrt(eig.eigenvalues()[i]) * eig.eigenvectors().col(i);
  return offset;
}

TEST(Gating, TwoSigmaIsInsideAndTenSigmaOutside) {
  const Eigen::Matrix3d r = Eigen::Vector3d(9e-6, 9e-6, 4e-5).asDiagonal();
  const BallisticFilter filter = settled_filter(r, 0.22);
  const Eigen::Vector3d predicted = filter.state().head<3>();
  const double d2_two = filter.mahalanobis2(predicted + offset_along_principal_axes(filter, r, 2.0), r);
  const double d2_ten = filter.mahalanobis2(predicted + offset_along_principal_axes(filter, r, 10.0), r);
  EXPECT_NEAR(d2_two, 12.0, 1e-6);
  EXPECT_LT(d2_two, kGateChi2Dof3);
  EXPECT_NEAR(d2_ten, 300.0, 1e-4);
  EXPECT_GT(d2_ten, kGateChi2Dof3);
  EXPECT_NEAR(filter.mahalanobis2(predicted, r), 0.0, 1e-12);
}

TEST(HitPrediction, EqualsTheAnalyticImpact) {
  const Flight flight;
  const double t = 0.25;
  const auto hit = predict_hit(flight.at(t), loose_prior(), ns(t), 4.0);
  ASSERT_TRUE(hit.has_value());
  const State6 truth = flight.at(flight.impact_time());
  EXPECT_NEAR(hit->xy.x(), truth[0], 1e-12);
  EXPECT_NEAR(hit->xy.y(), truth[1], 1e-12);
  EXPECT_NEAR(static_cast<double>(hit->t_impact_ns), flight.impact_time() * 1e9, 1.0);
}

TEST(HitPrediction, NoneBehindTheBoardOrWhenNotApproaching) {
  const Flight flight;
  State6 behind = flight.at(flight.impact_time() + 0.01);
  EXPECT_FALSE(predict_hit(behind, loose_prior(), 0, 4.0).has_value());
  State6 receding = flight.at(0.1);
  receding[5] = 3.0;
  EXPECT_FALSE(predict_hit(receding, loose_prior(), 0, 4.0).has_value());
  State6 slow = flight.at(0.1);
  slow[5] = -0.4;
  EXPECT_FALSE(predict_hit(slow, loose_prior(), 0, 4.0, 0.5).has_value());
  EXPECT_TRUE(predict_hit(slow, loose_prior(), 0, 4.0, 0.3).has_value());
}

TEST(HitPrediction, CovarianceMatchesMonteCarloOfTheCrossing) {
  // Sample states from the covariance, fly each exactly to z = 0: the spread of the crossing
  // points must match the predicted covariance, slope term included (a z-only uncertainty
  // would otherwise give zero hit covariance).
  const Flight flight;
  const double t = 0.2;
  Cov6 p = Cov6::Zero();
  p.topLeftCorner<3, 3>() = Eigen::Vector3d(1e-6, 1e-6, 4e-4).asDiagonal();
  p.bottomRightCorner<3, 3>() = Eigen::Vector3d(4e-3, 4e-3, 1e-2).asDiagonal();
  p(2, 5) = p(5, 2) = 1e-4;
  const State6 x = flight.at(t);
  const auto hit = predict_hit(x, p, ns(t), 0.0);
  ASSERT_TRUE(hit.has_value());

  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const Cov6 l = p.llt().matrixL();
  constexpr int kSamples = 20000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum_sq = Eigen::Matrix2d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    State6 e;
    for (int j = 0; j < 6; ++j) e[j] = normal(rng);
    const State6 s = x + l * e;
    const double tau = -s[2] / s[5];
    const Eigen::Vector2d xy(s[0] + s[3] * tau, s[1] + s[4] * tau - 0.5 * kGravity * tau * tau);
    sum += xy;
    sum_sq += xy * xy.transpose();
  }
  const Eigen::Vector2d mean = sum / kSamples;
  const Eigen::Matrix2d sample = sum_sq / kSamples - mean * mean.transpose();
  EXPECT_NEAR((mean - hit->xy).norm(), 0.0, 1e-3);
  const Eigen::Matrix2d l_inv = hit->covariance.llt().matrixL().solve(Eigen::Matrix2d::Identity());
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(l_inv * sample * l_inv.transpose()).eigenvalues();
  EXPECT_GT(ev.minCoeff(), 0.9) << ev.transpose();
  EXPECT_LT(ev.maxCoeff(), 1.1) << ev.transpose();
}

}  // namespace
}  // namespace dartcatch::rt
