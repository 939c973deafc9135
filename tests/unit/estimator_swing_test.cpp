// The swing model (tracker.model: per-camera-swing): the damped oscillator's transition, a
// SwingFilter on noise-free views of a swinging flight, the bank's choice of frequency and the
// tip's hit. Views come from the test rig's cameras (no simulator).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <vector>

#include "dartcatch/rt/estimator/swing_filter.hpp"
#include "dartcatch/rt/estimator/trajectory_manager.hpp"
#include "dartcatch/rt/estimator/view_measurement.hpp"
#include "test_rig.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kStepNs = 20'000'000;
constexpr double kTipRatio = 0.65;

// A throw from 2.4 m toward the board at about 6 m/s, its flight swinging across the path (along
// swing_basis of the path's velocity, turning with it as the simulator's dart's axis does).
struct SwingingThrow {
  State6 start;
  double omega = 2.0 * std::numbers::pi * 14.0;
  double decay = 3.3;
  double amplitude[2] = {0.012, 0.008};  // m
  double phase[2] = {0.4, 2.1};
  // The centre of mass is tracked; the flight centre is `lever` behind it and the tip `tip_lead`
  // ahead of it along the flight direction (0: the path is the flight's own).
  double lever = 0.0;
  double tip_lead = 0.0;

  SwingingThrow() { start << 0.05, 0.15, 2.4, -0.1, 1.4, -6.0; }
  State6 ballistic(double s) const { return transition_matrix(s) * start + gravity_input(s); }
  Eigen::Vector3d path(double s) const { return ballistic(s).head<3>(); }
  Eigen::Vector3d across(double s) const {
    const SwingBasis b = swing_basis(ballistic(s).tail<3>());
    return swing(0, s) * b.e1 + swing(1, s) * b.e2;
  }
  double swing(int k, double s) const {
    return amplitude[k] * std::exp(-decay * s) * std::sin(omega * s + phase[k]);
  }
  double swing_rate(int k, double s) const {
    return amplitude[k] * std::exp(-decay * s) *
           (omega * std::cos(omega * s + phase[k]) - decay * std::sin(omega * s + phase[k]));
  }
  Eigen::Vector3d direction(double s) const { return ballistic(s).tail<3>().normalized(); }
  Eigen::Vector3d flight(double s) const { return path(s) - lever * direction(s) + across(s); }
  Eigen::Vector3d tip(double s) const { return path(s) + tip_lead * direction(s) - kTipRatio * across(s); }
  State10 state(double s) const {
    State10 x;
    x.head<6>() = ballistic(s);
    x.tail<4>() << swing(0, s), swing_rate(0, s), swing(1, s), swing_rate(1, s);
    return x;
  }
};

std::vector<CameraModel> rig() { return test::three_camera_rig(true); }

ViewMeasurement view_of(const std::vector<CameraModel>& cams, const SwingingThrow& dart, int camera, std::int64_t t_ns) {
  const Eigen::Vector3d p = dart.flight(static_cast<double>(t_ns) * 1e-9);
  const auto pixel = cams[static_cast<std::size_t>(camera)].project(p);
  EXPECT_TRUE(pixel.has_value());
  const auto m = make_view_measurement(cams[static_cast<std::size_t>(camera)], camera, *pixel,
                                       0.01 * Eigen::Matrix2d::Identity(), t_ns);
  EXPECT_TRUE(m.has_value());
  return *m;
}

// Noise of a view for the filter: the pixel's (0.1 px) through the depth, no floor.
Eigen::Matrix2d noise_of(const ViewMeasurement& m, const SwingingThrow& dart) {
  return view_noise(m, dart.flight(static_cast<double>(m.t_ns) * 1e-9), 0.0);
}

TEST(SwingTransition, IsTheExactDampedOscillation) {
  const double omega = 2.0 * std::numbers::pi * 11.0;
  const double a = 2.5;
  const double s0 = 0.01, v0 = -0.3;
  const double big_b = (v0 + a * s0) / omega;
  for (const double h : {0.001, 0.02, 0.137, -0.05}) {
    const Eigen::Vector2d x = swing_transition(omega, a, h) * Eigen::Vector2d(s0, v0);
    const double e = std::exp(-a * h);
    const double s = e * (s0 * std::cos(omega * h) + big_b * std::sin(omega * h));
    const double v = -a * s + e * omega * (-s0 * std::sin(omega * h) + big_b * std::cos(omega * h));
    EXPECT_NEAR(x[0], s, 1e-15) << h;
    EXPECT_NEAR(x[1], v, 1e-13) << h;
  }
  const Eigen::Matrix2d composed = swing_transition(omega, a, 0.03) * swing_transition(omega, a, 0.011);
  EXPECT_LT((composed - swing_transition(omega, a, 0.041)).norm(), 1e-12);
}

TEST(SwingFilter, NoiseFreeViewsConvergeToThePathAndTheSwing) {
  const auto cams = rig();
  const SwingingThrow dart;
  // Start 5 cm and 0.5 m/s off, with no swing, and uncertain enough to cover that.
  State10 x = State10::Zero();
  x.head<6>() = dart.start;
  x.head<3>() += Eigen::Vector3d(0.05, -0.03, 0.04);
  x.segment<3>(3) += Eigen::Vector3d(-0.5, 0.3, 0.2);
  Cov10 p = Cov10::Zero();
  p.diagonal() << 0.01, 0.01, 0.01, 1.0, 1.0, 1.0, 4e-4, 2.0, 4e-4, 2.0;
  SwingModel model;
  model.omega = dart.omega;
  model.decay = dart.decay;
  model.q_path = 0.0;
  model.q_swing = 0.0;
  SwingFilter f(x, p, 0, model);
  for (int step = 0; step < 18; ++step) {
    for (int camera = 0; camera < 3; ++camera) {
      const ViewMeasurement m = view_of(cams, dart, camera, step * kStepNs + 15'000 + 20'000 * camera);
      f.predict_to(m.t_ns);
      f.update(m.h, m.b, noise_of(m, dart));
    }
  }
  const State10 truth = dart.state(static_cast<double>(f.time_ns()) * 1e-9);
  EXPECT_LT((f.state().head<3>() - truth.head<3>()).norm(), 1e-4);
  EXPECT_LT((f.state().segment<3>(3) - truth.segment<3>(3)).norm(), 2e-3);
  EXPECT_NEAR(f.state()[6], truth[6], 1e-4);
  EXPECT_NEAR(f.state()[8], truth[8], 1e-4);
  EXPECT_NEAR(f.state()[7], truth[7], 2e-2);
}

TEST(SwingFilter, HitIsWhereAndWhenTheTipCrossesTheBoard) {
  for (const double tip_lead : {0.0, 0.055}) {
    SwingingThrow dart;
    dart.tip_lead = tip_lead;
    SwingModel model;
    model.omega = dart.omega;
    model.decay = dart.decay;
    model.q_path = 0.0;
    model.q_swing = 0.0;
    const double s = 0.1;
    const SwingFilter f(dart.state(s), Cov10::Identity() * 1e-8, static_cast<std::int64_t>(s * 1e9), model);
    const auto hit = f.predict_hit(kTipRatio, tip_lead, 0.5);
    ASSERT_TRUE(hit.has_value());
    // The true crossing: bisect the tip's z over time.
    double lo = s, hi = 1.0;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (dart.tip(mid)[2] > 0.0 ? lo : hi) = mid;
    }
    const Eigen::Vector3d crossing = dart.tip(0.5 * (lo + hi));
    // To first order in what is left when the tip is slid to the board along the flight: the
    // swing's z component and the path's curvature over the tip's lead.
    EXPECT_LT((hit->xy - crossing.head<2>()).norm(), 5e-4) << tip_lead;
    EXPECT_NEAR(static_cast<double>(hit->t_impact_ns) * 1e-9, 0.5 * (lo + hi), 2e-4) << tip_lead;
    // The swing moves the hit: without it the path alone would land elsewhere.
    const auto plain = f.predict_hit(0.0, tip_lead, 0.5);
    EXPECT_GT((plain->xy - crossing.head<2>()).norm(), 1e-3) << tip_lead;
  }
}

TEST(SwingBank, WeighsTheTrueFrequencyHighest) {
  const auto cams = rig();
  for (const double f_true : {8.0, 14.0, 20.0}) {
    SwingingThrow dart;
    dart.omega = 2.0 * std::numbers::pi * f_true;
    SwingBankConfig config;  // 7 hypotheses, 8..20 Hz: 2 Hz apart
    config.q_path = 0.0;
    config.q_swing = 0.0;
    SwingBank bank;
    Cov6 p = Cov6::Zero();
    p.diagonal() << 1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2;
    bank.start(dart.start, p, 0, config);
    for (int step = 0; step < 15; ++step) {
      for (int camera = 0; camera < 2; ++camera) {
        const ViewMeasurement m = view_of(cams, dart, camera, step * kStepNs + 15'000 + 20'000 * camera);
        bank.predict_to(m.t_ns);
        bank.update(m.h, m.b, noise_of(m, dart));
      }
    }
    std::size_t best = 0;
    for (std::size_t i = 1; i < bank.size(); ++i) {
      if (bank.weight(i) > bank.weight(best)) best = i;
    }
    EXPECT_NEAR(bank.best().omega(), dart.omega, 1e-9) << f_true << " Hz";
    EXPECT_GT(bank.weight(best), 0.99) << f_true << " Hz";
  }
}

// The manager's per-camera-swing step: started from stereo seeds of the flight, then every view
// updates the bank; the hit is where the tip crosses, not where the swing-averaged path does.
TEST(SwingManager, TracksASwingingThrowToTheTipsCrossing) {
  const auto cams = rig();
  SwingingThrow dart;
  dart.amplitude[0] = 0.02;
  dart.amplitude[1] = 0.015;
  TrackerConfig config;
  dart.lever = config.com_to_flight_m;
  dart.tip_lead = config.com_to_tip_m;
  config.track_swing = true;
  config.swing_path_q = 1e-9;
  config.swing_noise_per_power = 0.0;
  config.swing_q = 0.0;
  config.swing_floor_m = 1e-4;
  config.swing_floor_gain = 0.0;
  config.tip_wobble_ratio = kTipRatio;
  TrajectoryManager manager(config);
  TrackPrediction last{};
  int predictions = 0;
  for (int k = 0; k < 16; ++k) {
    const std::int64_t t0 = k * kStepNs + 15'000;
    const std::int64_t t1 = k * kStepNs + 35'000;
    const std::vector<ViewMeasurement> views = {view_of(cams, dart, 0, t0), view_of(cams, dart, 1, t1)};
    const std::int64_t t = (t0 + t1) / 2;
    const std::vector<SeedPoint> seeds = {
        {{dart.flight(static_cast<double>(t) * 1e-9), 1e-6 * Eigen::Matrix3d::Identity(), t}, 0, 1}};
    const auto out = manager.process_views(k * kStepNs, views, seeds);
    if (!out.empty()) {
      last = out[0];
      ++predictions;
    }
  }
  EXPECT_EQ(predictions, 15);
  EXPECT_EQ(manager.trajectories_started(), 1u);
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (dart.tip(mid)[2] > 0.0 ? lo : hi) = mid;
  }
  const double t_tip = 0.5 * (lo + hi);
  const Eigen::Vector2d tip = dart.tip(t_tip).head<2>();
  lo = 0.0;
  hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (dart.path(mid)[2] > 0.0 ? lo : hi) = mid;
  }
  const Eigen::Vector2d path = dart.path(0.5 * (lo + hi)).head<2>();
  ASSERT_GT((tip - path).norm(), 2e-3);  // the swing matters at impact
  // The tip's crossing, to the approximation that the tip's path is the centre of mass's moved
  // along its tangent (the curvature over 55 mm: well under 1 mm).
  EXPECT_LT((last.hit.xy - tip).norm(), 1e-3);
  // And when (the centre of mass crosses 55 mm / speed after the tip).
  EXPECT_NEAR(static_cast<double>(last.hit.t_impact_ns) * 1e-9, t_tip, 5e-4);
}

}  // namespace
}  // namespace dartcatch::rt
