#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "dartcatch/rt/estimator/trajectory_manager.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kStepNs = 20'000'000;  // 50 fps

struct Flight {
  Eigen::Vector3d p0{0.08, 0.05, 2.4};
  Eigen::Vector3d v0{-0.3, 1.4, -6.5};
  std::int64_t t0_ns = 0;
  Eigen::Vector3d position(std::int64_t t_ns) const {
    const double t = static_cast<double>(t_ns - t0_ns) * 1e-9;
    Eigen::Vector3d p = p0 + v0 * t;
    p.y() -= 0.5 * kGravity * t * t;
    return p;
  }
  Eigen::Vector3d velocity(std::int64_t t_ns) const {
    const double t = static_cast<double>(t_ns - t0_ns) * 1e-9;
    return v0 - Eigen::Vector3d(0.0, kGravity * t, 0.0);
  }
  double impact_s() const { return static_cast<double>(t0_ns) * 1e-9 - p0.z() / v0.z(); }
  Eigen::Vector2d impact_xy() const {
    const double t = -p0.z() / v0.z();
    return {p0.x() + v0.x() * t, p0.y() + v0.y() * t - 0.5 * kGravity * t * t};
  }
};

const Eigen::Matrix3d kR = Eigen::Vector3d(9e-6, 9e-6, 4e-5).asDiagonal();

Measurement3d measure(const Flight& f, std::int64_t t_ns) { return {f.position(t_ns), kR, t_ns}; }
Measurement3d point(const Eigen::Vector3d& p, std::int64_t t_ns) { return {p, kR, t_ns}; }

// A point particle: no floor, and the tracked point is the point whose impact is predicted.
TrackerConfig exact_config() {
  TrackerConfig c;
  c.measurement_floor_m = 0.0;
  c.tip_lead_m = 0.0;
  return c;
}

struct Step {
  std::vector<TrackPrediction> predictions;
};

Step run(TrajectoryManager& m, std::int64_t step_ns, const std::vector<Measurement3d>& ms) {
  const auto out = m.process(step_ns, ms);
  return {{out.begin(), out.end()}};
}

std::vector<int> ids(const TrajectoryManager& m) {
  std::vector<int> out;
  for (std::size_t i = 0; i < m.trajectory_count(); ++i) out.push_back(m.trajectory(i).id);
  return out;
}

TEST(TrajectoryManager, TracksNoiseFreeFlightExactlyThroughJitterAndAMissedFrame) {
  const Flight flight;
  TrajectoryManager m(exact_config());
  // Mid-exposure times jitter around the trigger; the frame at 60 ms is missing.
  const std::vector<std::pair<std::int64_t, std::int64_t>> steps = {
      {0, 310'000}, {20'000'000, 20'120'000}, {40'000'000, 40'450'000}, {80'000'000, 80'020'000},
      {100'000'000, 100'400'000}, {120'000'000, 120'000'000}, {140'000'000, 140'250'000},
      {160'000'000, 160'100'000}, {180'000'000, 180'330'000}, {200'000'000, 200'050'000},
      {220'000'000, 220'200'000}, {240'000'000, 240'100'000}, {260'000'000, 260'300'000}};
  int predictions = 0;
  for (const auto& [step, t] : steps) {
    const Step out = run(m, step, {measure(flight, t)});
    ASSERT_EQ(m.trajectory_count(), 1u);
    const TrajectoryView v = m.trajectory(0);
    EXPECT_EQ(v.id, 1);
    if (step == 0) {
      EXPECT_FALSE(v.initialised);
      EXPECT_TRUE(out.predictions.empty());
      continue;
    }
    ASSERT_TRUE(v.initialised);
    EXPECT_NEAR((v.state.head<3>() - flight.position(t)).norm(), 0.0, 1e-9) << "t " << t;
    EXPECT_NEAR((v.state.tail<3>() - flight.velocity(t)).norm(), 0.0, 1e-7) << "t " << t;
    ASSERT_EQ(out.predictions.size(), 1u);
    const TrackPrediction& p = out.predictions[0];
    EXPECT_EQ(p.track_id, 1);
    EXPECT_EQ(p.measurements, v.measurements);
    EXPECT_NEAR((p.hit.xy - flight.impact_xy()).norm(), 0.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(p.hit.t_impact_ns) * 1e-9, flight.impact_s(), 1e-4);
    ++predictions;
  }
  EXPECT_EQ(predictions, 12);
  EXPECT_EQ(m.trajectory(0).measurements, 13);
  EXPECT_EQ(m.trajectories_started(), 1u);
}

TEST(TrajectoryManager, TipLeadMovesTheImpactTimeEarlierByLeadOverSpeed) {
  // The tracked point trails the tip by tip_lead_m: same crossing point, earlier impact.
  const Flight flight;
  TrackerConfig with_lead = exact_config();
  with_lead.tip_lead_m = 0.14;
  TrajectoryManager point(exact_config()), dart(with_lead);
  std::vector<TrackPrediction> a, b;
  for (std::int64_t t = 0; t <= 100'000'000; t += 20'000'000) {
    a = run(point, t, {measure(flight, t)}).predictions;
    b = run(dart, t, {measure(flight, t)}).predictions;
  }
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].hit.xy, a[0].hit.xy);
  const double expected_ns = 0.14 / a[0].hit.velocity.norm() * 1e9;
  EXPECT_NEAR(static_cast<double>(a[0].hit.t_impact_ns - b[0].hit.t_impact_ns), expected_ns, 1.0);
  EXPECT_GT(expected_ns, 1e7);  // ~20 ms for a 7 m/s dart: the correction is not negligible
}

TEST(TrajectoryManager, TenSigmaOutlierStartsATentativeTrackInsteadOfUpdating) {
  const Flight flight;
  TrajectoryManager m(exact_config());
  for (int k = 0; k < 8; ++k) run(m, k * kStepNs, {measure(flight, k * kStepNs)});
  ASSERT_EQ(m.trajectory_count(), 1u);
  const TrajectoryView before = m.trajectory(0);

  const std::int64_t t = 8 * kStepNs;
  BallisticFilter predicted(before.state, before.covariance, before.last_update_ns, exact_config().accel_noise_q);
  predicted.predict_to(t);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(predicted.covariance().topLeftCorner<3, 3>() + kR);
  auto off_by = [&](double sigmas) -> Eigen::Vector3d {
    return flight.position(t) + sigmas * (eig.eigenvectors() * eig.eigenvalues().cwiseSqrt());
  };

  const Step outlier = run(m, t, {point(off_by(10.0), t)});
  EXPECT_TRUE(outlier.predictions.empty());
  ASSERT_EQ(m.trajectory_count(), 2u);
  EXPECT_EQ(m.trajectory(0).measurements, before.measurements);  // not updated
  EXPECT_FALSE(m.trajectory(1).initialised);
  EXPECT_EQ(m.trajectory(1).id, 2);
  EXPECT_EQ(m.trajectories_started(), 2u);

  // A 2σ measurement (d² = 12) at the next step is accepted by the established track.
  const std::int64_t t2 = 9 * kStepNs;
  BallisticFilter again(m.trajectory(0).state, m.trajectory(0).covariance, m.trajectory(0).last_update_ns,
                        exact_config().accel_noise_q);
  again.predict_to(t2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig2(again.covariance().topLeftCorner<3, 3>() + kR);
  const Eigen::Vector3d offset = 2.0 * (eig2.eigenvectors() * eig2.eigenvalues().cwiseSqrt());
  EXPECT_NEAR(again.mahalanobis2(flight.position(t2) + offset, kR), 12.0, 1e-6);
  const Step inlier = run(m, t2, {point(flight.position(t2) + offset, t2)});
  EXPECT_EQ(m.trajectory(0).measurements, before.measurements + 1);
  ASSERT_EQ(inlier.predictions.size(), 1u);
  EXPECT_EQ(inlier.predictions[0].track_id, 1);
}

TEST(TrajectoryManager, StaticFalseDetectionBeforeTheDartDoesNotStopIt) {
  // The false point sits 20 cm behind the dart's first position: a plausible two-point start
  // (10 m/s toward the board), so it initialises a wrong trajectory with the dart's first point.
  Flight flight;
  flight.t0_ns = 2 * kStepNs;
  const Eigen::Vector3d clutter = flight.p0 + Eigen::Vector3d(0.05, 0.0, 0.2);
  TrajectoryManager m(exact_config());
  int good = 0;
  int wrong = 0;
  std::vector<TrackPrediction> last;
  for (int k = 0; k < 12; ++k) {
    const std::int64_t t = k * kStepNs;
    std::vector<Measurement3d> ms;
    if (k < 3) ms.push_back(point(clutter, t));
    if (t >= flight.t0_ns) ms.push_back(measure(flight, t));
    const Step out = run(m, t, ms);
    for (const TrackPrediction& p : out.predictions) {
      if ((p.hit.xy - flight.impact_xy()).norm() < 1e-3) {
        ++good;
      } else {
        ++wrong;
      }
    }
    if (!out.predictions.empty()) last = out.predictions;
  }
  EXPECT_GT(wrong, 0);  // the scenario really did start a false trajectory with the dart
  EXPECT_GE(good, 4);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_NEAR((last[0].hit.xy - flight.impact_xy()).norm(), 0.0, 1e-3);
  EXPECT_GE(last[0].measurements, 5);
}

TEST(TrajectoryManager, RandomFalseDetectionsBeforeTheDartDoNotStopIt) {
  Flight flight;
  flight.t0_ns = 2 * kStepNs;
  TrajectoryManager m(exact_config());
  std::vector<TrackPrediction> last;
  for (int k = 0; k < 12; ++k) {
    const std::int64_t t = k * kStepNs;
    std::vector<Measurement3d> ms;
    if (k == 0) ms.push_back(point({0.6, -0.4, 1.1}, t));
    if (k == 1) ms.push_back(point({-0.3, 0.9, 2.9}, t));
    if (t >= flight.t0_ns) ms.push_back(measure(flight, t));
    const Step out = run(m, t, ms);
    if (!out.predictions.empty()) last = out.predictions;
  }
  ASSERT_EQ(last.size(), 1u);
  EXPECT_NEAR((last[0].hit.xy - flight.impact_xy()).norm(), 0.0, 1e-3);
  EXPECT_EQ(last[0].measurements, 10);  // the dart's track lost nothing to the clutter
}

TEST(TrajectoryManager, TwoDartsFarApartAreTwoTracks) {
  Flight left;
  left.p0 = {-0.5, 0.1, 2.3};
  Flight right;
  right.p0 = {0.6, 0.0, 2.5};
  right.v0 = {-0.2, 1.1, -7.0};
  TrajectoryManager m(exact_config());
  std::vector<TrackPrediction> last;
  for (int k = 0; k < 10; ++k) {
    const std::int64_t t = k * kStepNs;
    const Step out = run(m, t, {measure(left, t), measure(right, t)});
    if (k >= 1) {
      ASSERT_EQ(out.predictions.size(), 2u) << "step " << k;
    }
    last = out.predictions;
  }
  ASSERT_EQ(m.trajectory_count(), 2u);
  EXPECT_EQ(ids(m), (std::vector<int>{1, 2}));
  EXPECT_EQ(last[0].track_id, 1);
  EXPECT_EQ(last[1].track_id, 2);
  EXPECT_NEAR((last[0].hit.xy - left.impact_xy()).norm(), 0.0, 1e-3);
  EXPECT_NEAR((last[1].hit.xy - right.impact_xy()).norm(), 0.0, 1e-3);
  EXPECT_EQ(last[0].measurements, 10);
  EXPECT_EQ(last[1].measurements, 10);
}

TEST(TrajectoryManager, SilentTrajectoriesAreDroppedAfterMaxSilence) {
  const Flight flight;
  TrackerConfig c = exact_config();
  c.max_silence_ns = 60'000'000;
  TrajectoryManager m(c);
  for (int k = 0; k < 4; ++k) run(m, k * kStepNs, {measure(flight, k * kStepNs)});
  run(m, 4 * kStepNs, {point({1.0, 1.0, 3.0}, 4 * kStepNs)});  // clutter, far away: new tentative
  ASSERT_EQ(m.trajectory_count(), 2u);
  // Last update at 60 ms: still there at 120 ms (60 ms of silence), gone at 140 ms.
  run(m, 6 * kStepNs, {});
  EXPECT_EQ(ids(m), (std::vector<int>{1, 2}));
  run(m, 7 * kStepNs, {});
  EXPECT_EQ(ids(m), (std::vector<int>{2}));
  run(m, 8 * kStepNs, {});  // the clutter's 80 ms of silence
  EXPECT_EQ(m.trajectory_count(), 0u);
}

TEST(TrajectoryManager, TrajectoriesPastTheBoardAreDropped) {
  const Flight flight;  // hits the board at about 369 ms
  TrackerConfig c = exact_config();
  c.max_silence_ns = 1'000'000'000;
  TrajectoryManager m(c);
  for (int k = 0; k < 17; ++k) run(m, k * kStepNs, {measure(flight, k * kStepNs)});  // last at 320 ms
  run(m, 17 * kStepNs, {});  // predicted z = -0.005 at 340 ms... still kept
  ASSERT_EQ(m.trajectory_count(), 1u);
  run(m, 19 * kStepNs, {});  // 380 ms: z ≈ -0.07, past the board
  EXPECT_EQ(m.trajectory_count(), 0u);
}

TEST(TrajectoryManager, CapacityOverflowReplacesTheOldestTentativeFirst) {
  TrackerConfig c = exact_config();
  c.max_silence_ns = 10'000'000'000;
  TrajectoryManager m(c);
  // One established dart track, then a stream of isolated clutter points at equal z (never a
  // plausible start: not moving toward the board).
  Flight flight;
  flight.p0 = {0.0, 0.0, 3.4};
  flight.v0 = {0.0, 0.5, -2.5};
  run(m, 0, {measure(flight, 0)});
  run(m, kStepNs, {measure(flight, kStepNs)});
  ASSERT_TRUE(m.trajectory(0).initialised);
  for (int k = 2; k < 17; ++k) {
    const std::int64_t t = k * kStepNs;
    run(m, t, {point({-1.0 + 0.13 * k, 1.5, 3.0}, t)});
  }
  ASSERT_EQ(m.trajectory_count(), kMaxTrajectories);
  EXPECT_EQ(m.trajectories_started(), 16u);
  // The 17th start replaces the oldest tentative (id 2), not the older established track.
  run(m, 17 * kStepNs, {point({1.3, 1.5, 3.0}, 17 * kStepNs)});
  ASSERT_EQ(m.trajectory_count(), kMaxTrajectories);
  std::vector<int> expected = {1, 17};
  for (int id = 3; id <= 16; ++id) expected.push_back(id);
  EXPECT_EQ(ids(m), expected);
  // Two more: ids 3 and 4 go, in that order of age; slot order stays stable.
  run(m, 18 * kStepNs, {point({1.3, 1.0, 3.0}, 18 * kStepNs), point({-1.3, 1.0, 3.0}, 18 * kStepNs)});
  expected[2] = 18;
  expected[3] = 19;
  EXPECT_EQ(ids(m), expected);
}

TEST(TrajectoryManager, CapacityOverflowReplacesTheStalestWhenAllAreEstablished) {
  TrackerConfig c = exact_config();
  c.max_silence_ns = 10'000'000'000;
  c.min_approach_speed = 0.0;
  TrajectoryManager m(c);
  // 16 darts side by side, all established; dart k is last seen at step 2 + k / 8.
  std::vector<Flight> darts(kMaxTrajectories);
  for (std::size_t i = 0; i < darts.size(); ++i) {
    darts[i].p0 = {-1.2 + 0.16 * static_cast<double>(i), 0.0, 3.0};
    darts[i].v0 = {0.0, 0.0, -2.5};
  }
  for (int k = 0; k < 3; ++k) {
    std::vector<Measurement3d> ms;
    for (std::size_t i = 0; i < darts.size(); ++i) {
      if (k == 2 && i % 2 == 0) continue;  // the even ones go silent after step 1
      ms.push_back(measure(darts[i], k * kStepNs));
    }
    run(m, k * kStepNs, ms);
  }
  ASSERT_EQ(m.trajectory_count(), kMaxTrajectories);
  for (std::size_t i = 0; i < kMaxTrajectories; ++i) ASSERT_TRUE(m.trajectory(i).initialised);
  run(m, 3 * kStepNs, {point({0.0, 1.8, 3.3}, 3 * kStepNs)});
  // The stalest ones are the even ones (last at step 1); the first in slot order goes.
  EXPECT_EQ(m.trajectory(0).id, 17);
  EXPECT_FALSE(m.trajectory(0).initialised);
  EXPECT_EQ(m.trajectory(1).id, 2);
}

TEST(TrajectoryManager, DuplicateTrackWithFewerMeasurementsIsDropped) {
  const Flight flight;
  TrajectoryManager m(exact_config());
  const Eigen::Vector3d offset(0.08, 0.0, 0.0);
  for (int k = 0; k < 3; ++k) run(m, k * kStepNs, {measure(flight, k * kStepNs)});
  // A second trajectory forms from two clutter points that lead onto the dart's next position.
  run(m, 3 * kStepNs, {measure(flight, 3 * kStepNs), point(flight.position(3 * kStepNs) + offset, 3 * kStepNs)});
  run(m, 4 * kStepNs,
      {measure(flight, 4 * kStepNs), point(flight.position(4 * kStepNs) + 0.5 * offset, 4 * kStepNs)});
  ASSERT_EQ(m.trajectory_count(), 2u);
  ASSERT_TRUE(m.trajectory(1).initialised);
  EXPECT_EQ(m.trajectory(1).id, 2);
  // Both take the dart's next point; the younger track (3 measurements) must go, silently.
  const Step out = run(m, 5 * kStepNs, {measure(flight, 5 * kStepNs)});
  EXPECT_EQ(ids(m), (std::vector<int>{1}));
  ASSERT_EQ(out.predictions.size(), 1u);
  EXPECT_EQ(out.predictions[0].track_id, 1);
  EXPECT_EQ(out.predictions[0].measurements, 6);
}

TEST(TrajectoryManager, DuplicateTieKeepsTheLowerId) {
  // Two nearly identical first points (one dart, two candidate pairs), then one second point:
  // both tentatives take it; equal evidence, so the higher id goes.
  const Flight flight;
  TrajectoryManager m(exact_config());
  run(m, 0, {measure(flight, 0), point(flight.position(0) + Eigen::Vector3d(0.002, 0.0, 0.0), 0)});
  ASSERT_EQ(ids(m), (std::vector<int>{1, 2}));
  const Step out = run(m, kStepNs, {measure(flight, kStepNs)});
  EXPECT_EQ(ids(m), (std::vector<int>{1}));
  ASSERT_EQ(out.predictions.size(), 1u);
  EXPECT_EQ(out.predictions[0].track_id, 1);
}

TEST(TrajectoryManager, ExcessMeasurementsAreIgnoredAndCounted) {
  TrajectoryManager m(exact_config());
  std::vector<Measurement3d> many;
  for (int i = 0; i < 20; ++i) many.push_back(point({-1.0 + 0.1 * i, 0.5, 2.0}, 0));
  run(m, 0, many);
  EXPECT_EQ(m.measurements_ignored(), 4u);
  EXPECT_EQ(m.trajectory_count(), kMaxMeasurementsPerStep);
}

TEST(TrajectoryManager, MeasurementFloorWidensTheGate) {
  // A 5 cm jump of a settled track (σ ≈ 8 mm): rejected without a floor, accepted with 2 cm.
  const Flight flight;
  for (const double floor : {0.0, 0.02}) {
    TrackerConfig c = exact_config();
    c.measurement_floor_m = floor;
    TrajectoryManager m(c);
    for (int k = 0; k < 8; ++k) run(m, k * kStepNs, {measure(flight, k * kStepNs)});
    const int before = m.trajectory(0).measurements;
    run(m, 8 * kStepNs, {point(flight.position(8 * kStepNs) + Eigen::Vector3d(0.05, 0.0, 0.0), 8 * kStepNs)});
    EXPECT_EQ(m.trajectory(0).measurements, floor > 0.0 ? before + 1 : before) << "floor " << floor;
  }
}

TEST(TrajectoryManager, IdsAndPredictionsAreDeterministic) {
  auto scenario = [] {
    Flight a;
    Flight b;
    b.p0 = {0.5, 0.3, 2.2};
    b.t0_ns = 3 * kStepNs;
    TrajectoryManager m(TrackerConfig{});
    std::vector<std::pair<int, double>> out;
    for (int k = 0; k < 14; ++k) {
      const std::int64_t t = k * kStepNs;
      std::vector<Measurement3d> ms = {measure(a, t), point({-0.4, 0.2 + 0.01 * k, 1.0}, t)};
      if (t >= b.t0_ns) ms.push_back(measure(b, t));
      for (const TrackPrediction& p : m.process(t, ms)) out.emplace_back(p.track_id, p.hit.xy.x());
    }
    out.emplace_back(static_cast<int>(m.trajectories_started()), 0.0);
    return out;
  };
  const auto first = scenario();
  EXPECT_EQ(first, scenario());
  EXPECT_FALSE(first.empty());
}

}  // namespace
}  // namespace dartcatch::rt
