// tools::AxisReporter (dartcatch replay --axes) and tools::TruthAxes (--truth-axes) on a
// recording made here (metadata only: two cameras and the truth of one straight dart): exact
// image axes give zero errors, perpendicular ones 90 degrees, and the truth rewrite gives
// candidates the true axis.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "dartcatch/tools/axis_report.hpp"
#include "test_rig.hpp"

namespace dartcatch::tools {
namespace {

// A dart flying straight (no gravity, so the flight direction is constant) with its axis tilted
// 20 degrees off it: the truth of triggers 1..5.
Recording make_recording() {
  Recording rec;
  for (int c = 0; c < 2; ++c) {
    rec.cameras.push_back({"cam" + std::to_string(c), test::looking_at(test::cell_lens(), test::rig_centre(c), test::rig_target()), {}});
  }
  const Eigen::Vector3d velocity(0.0, 0.5, -6.0);
  const Eigen::Vector3d axis =
      Eigen::AngleAxisd(20.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitX()) * velocity.normalized();
  for (int k = 1; k <= 5; ++k) {
    TruthRow r;
    r.throw_id = 1;
    r.seq = k;
    r.t_ns = k * 20'000'000;
    r.com = Eigen::Vector3d(0.02, 0.1, 2.0) + velocity * (0.02 * k);
    r.tip = r.com + 0.055 * axis;
    r.tail = r.com - 0.085 * axis;
    rec.truth.push_back(r);
    rec.triggers.push_back({k, r.t_ns});
  }
  return rec;
}

// One candidate per camera at the true flight centre's image, its axis the true one's image
// turned by `turn`.
std::vector<std::vector<rt::Candidate>> candidates_for(const Recording& rec, const TruthRow& r, double turn) {
  std::vector<std::vector<rt::Candidate>> out;
  for (const RecordingCamera& cam : rec.cameras) {
    const CameraModel model(cam.calibration);
    const Eigen::Vector3d axis = (r.tip - r.tail).normalized();
    const Eigen::Vector2d p = *model.project(r.tail);
    const Eigen::Vector2d d = *model.project(r.tail + 1e-5 * axis) - *model.project(r.tail - 1e-5 * axis);
    rt::Candidate c;
    c.x = p.x();
    c.y = p.y();
    c.cov_xx = c.cov_yy = 0.04;
    c.axis_angle = std::atan2(d.y(), d.x()) + turn;
    c.axis_sigma = 0.02;
    out.push_back({c});
  }
  return out;
}

AxisReport report_for(double turn) {
  const Recording rec = make_recording();
  AxisReporter reporter(0.25);
  for (std::size_t k = 0; k < rec.triggers.size(); ++k) {
    const auto cands = candidates_for(rec, rec.truth[k], turn);
    const std::vector<rt::CameraDetections> cams = {{cands[0], 0, true}, {cands[1], 0, true}};
    reporter.observe(rec, rec.triggers[k], cams);
  }
  return reporter.report();
}

TEST(AxisReport, ExactImageAxesGiveTheTrueAxis) {
  const AxisReport report = report_for(0.0);
  ASSERT_EQ(report.samples.size(), 5u);
  EXPECT_EQ(report.truth_rows, 5u);
  EXPECT_EQ(report.without_both_views, 0u);
  for (const AxisSample& s : report.samples) {
    EXPECT_NEAR(s.wobble_deg, 20.0, 1e-6);
    EXPECT_LT(s.image_error_deg[0], 1e-3);
    EXPECT_LT(s.image_error_deg[1], 1e-3);
    EXPECT_GE(s.two_view_deg, 0.0);
    EXPECT_LT(s.two_view_deg, 1e-3);
    // The prior pulls toward the flight direction, but views of sigma 0.02 rad dominate it.
    EXPECT_LT(s.with_prior_deg, 2.0);
  }
  EXPECT_NE(format_axis_report(report).find("two views, no prior"), std::string::npos);
}

TEST(AxisReport, PerpendicularImageAxesAreReportedAsSuch) {
  const AxisReport report = report_for(0.5 * std::numbers::pi);
  ASSERT_EQ(report.samples.size(), 5u);
  for (const AxisSample& s : report.samples) {
    EXPECT_NEAR(s.image_error_deg[0], 90.0, 1e-3);
    EXPECT_GT(s.two_view_deg, 10.0);
  }
}

TEST(AxisReport, CandidatesFarFromTheTruthAreNotMatched) {
  const Recording rec = make_recording();
  AxisReporter reporter(0.25);
  auto cands = candidates_for(rec, rec.truth[0], 0.0);
  cands[1][0].x += 40.0;  // beyond the 12 px match radius
  const std::vector<rt::CameraDetections> cams = {{cands[0], 0, true}, {cands[1], 0, true}};
  reporter.observe(rec, rec.triggers[0], cams);
  EXPECT_EQ(reporter.report().samples.size(), 0u);
  EXPECT_EQ(reporter.report().without_both_views, 1u);
}

TEST(AxisReport, TruthAxesRewriteTheMatchedCandidatesOnly) {
  const Recording rec = make_recording();
  auto cands = candidates_for(rec, rec.truth[2], 1.0);  // a wrong axis, 1 rad off
  rt::Candidate far = cands[0][0];
  far.x += 100.0;
  cands[0].push_back(far);
  TruthAxes truth(0.0);
  truth.rewrite(rec, rec.triggers[2], 0, cands[0]);
  const auto exact = candidates_for(rec, rec.truth[2], 0.0);
  EXPECT_NEAR(cands[0][0].axis_angle, exact[0][0].axis_angle, 1e-6);
  EXPECT_EQ(cands[0][0].axis_sigma, 0.0);
  EXPECT_EQ(cands[0][1].axis_angle, far.axis_angle) << "not near the truth: left alone";
}

}  // namespace
}  // namespace dartcatch::tools
