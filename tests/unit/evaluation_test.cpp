#include "dartcatch/tools/evaluation.hpp"

#include <gtest/gtest.h>

namespace dartcatch::tools {
namespace {

constexpr std::int64_t kMs = 1'000'000;

PredictionRow estimate(int track, std::int64_t t_ns, double x, double y, std::int64_t impact, int n, double sigma = 0.01) {
  return {t_ns, track, x, y, sigma * sigma, 0.0, sigma * sigma, impact, n};
}

TEST(Evaluation, PercentilesInterpolateLikeNumpy) {
  const Percentiles p = percentiles({4.0, 1.0, 3.0, 2.0, 5.0});
  EXPECT_DOUBLE_EQ(p.median, 3.0);
  EXPECT_DOUBLE_EQ(p.p90, 4.6);
  EXPECT_EQ(p.count, 5);
  EXPECT_EQ(percentiles({}).count, 0);
}

TEST(Evaluation, ScoresTheTrackOfEachThrow) {
  const std::vector<ImpactRow> impacts = {{0, 1000 * kMs, 0.01, 0.02}, {1, 2000 * kMs, -0.05, 0.0}};
  std::vector<PredictionRow> p;
  // Throw 0: track 3, estimates 200, 120, 60 ms before impact; last one 1 cm off.
  p.push_back(estimate(3, 800 * kMs, 0.05, 0.02, 1001 * kMs, 2));
  p.push_back(estimate(3, 880 * kMs, 0.03, 0.02, 1001 * kMs, 3));
  p.push_back(estimate(3, 940 * kMs, 0.02, 0.02, 1000 * kMs, 4));
  // An estimate after the impact is not an estimate "before impact".
  p.push_back(estimate(3, 1010 * kMs, 0.5, 0.5, 1000 * kMs, 5));
  // A false track with an impact time near no throw.
  p.push_back(estimate(7, 1400 * kMs, 0.0, 0.0, 1500 * kMs, 2));
  const Evaluation ev = evaluate(impacts, p);
  ASSERT_EQ(ev.throws.size(), 2u);
  const ThrowEvaluation& t = ev.throws[0];
  EXPECT_EQ(t.track, 3);
  EXPECT_NEAR(*t.last_error_m, 0.01, 1e-12);
  EXPECT_NEAR(*t.error_100ms_m, 0.02, 1e-12);  // the estimate 120 ms before
  EXPECT_NEAR(*t.error_150ms_m, 0.04, 1e-12);  // the estimate 200 ms before
  EXPECT_NEAR(*t.first_lead_ms, 200.0, 1e-9);
  EXPECT_EQ(t.measurements, 4);
  EXPECT_NEAR(*t.last_time_error_ms, 0.0, 1e-9);  // predicted 1000 ms, true 1000 ms
  EXPECT_NEAR(*ev.throws[0].first_lead_ms - 200.0, 0.0, 1e-9);
  EXPECT_NEAR(*t.last_nees, 1.0, 1e-9);  // 1 cm off with sigma 1 cm
  EXPECT_EQ(ev.throws[1].track, 0);
  EXPECT_EQ(ev.summary.tracked, 1);
  EXPECT_EQ(ev.summary.false_tracks, 1);
  EXPECT_EQ(ev.false_track_ids, std::vector<int>{7});
  EXPECT_EQ(ev.summary.duplicate_tracks, 0);
}

TEST(Evaluation, DuplicateTracksOfOneThrowAreFalseTracks) {
  const std::vector<ImpactRow> impacts = {{0, 1000 * kMs, 0.0, 0.0}};
  std::vector<PredictionRow> p;
  for (int i = 0; i < 5; ++i) p.push_back(estimate(1, (800 + 20 * i) * kMs, 0.0, 0.0, 1000 * kMs, 2 + i));
  p.push_back(estimate(2, 900 * kMs, 0.1, 0.0, 1005 * kMs, 2));
  const Evaluation ev = evaluate(impacts, p);
  EXPECT_EQ(ev.throws[0].track, 1);
  EXPECT_EQ(ev.summary.false_tracks, 1);
  EXPECT_EQ(ev.summary.duplicate_tracks, 1);
  EXPECT_EQ(ev.duplicate_track_ids, std::vector<int>{2});
}

TEST(Evaluation, ABrokenThrowIsScoredByWhatTheRobotWasSentLast) {
  // Track 1 follows the throw until 900 ms and breaks; track 2 restarts at 880 ms and carries on
  // to 980 ms. The robot is sent, per step, the estimate with the most measurements: track 1's
  // while it lives (more measurements at 880 and 900 ms), then track 2's.
  const std::vector<ImpactRow> impacts = {{0, 1000 * kMs, 0.0, 0.0}};
  std::vector<PredictionRow> p;
  for (int i = 0; i < 6; ++i) p.push_back(estimate(1, (800 + 20 * i) * kMs, 0.05, 0.0, 1000 * kMs, 2 + i));
  p.push_back(estimate(2, 880 * kMs, 0.09, 0.0, 1000 * kMs, 2));
  p.push_back(estimate(2, 900 * kMs, 0.09, 0.0, 1000 * kMs, 3));
  p.push_back(estimate(2, 920 * kMs, 0.03, 0.0, 1000 * kMs, 4));
  p.push_back(estimate(2, 980 * kMs, 0.01, 0.0, 1000 * kMs, 5));
  const Evaluation ev = evaluate(impacts, p);
  const ThrowEvaluation& t = ev.throws[0];
  EXPECT_EQ(t.track, 1);  // the throw's main track: the most estimates
  EXPECT_EQ(ev.duplicate_track_ids, std::vector<int>{2});
  ASSERT_EQ(t.estimates.size(), 8u);  // 800..900 from track 1, then 920 and 980 from track 2
  EXPECT_EQ(t.estimates[4].track, 1);
  EXPECT_EQ(t.estimates[5].track, 1);
  EXPECT_EQ(t.estimates[6].track, 2);
  EXPECT_NEAR(*t.last_error_m, 0.01, 1e-12);
  EXPECT_NEAR(*t.last_lead_ms, 20.0, 1e-9);
  EXPECT_EQ(t.measurements, 5);
  EXPECT_NEAR(*t.error_100ms_m, 0.05, 1e-12);  // track 1's estimate at 900 ms
  EXPECT_NEAR(*t.first_lead_ms, 200.0, 1e-9);
}

TEST(Evaluation, TrackWhosePredictedImpactIsFarFromTruthIsNotMatched) {
  const std::vector<ImpactRow> impacts = {{0, 1000 * kMs, 0.0, 0.0}};
  const Evaluation ev = evaluate(impacts, {estimate(1, 900 * kMs, 0.0, 0.0, 1300 * kMs, 2)});
  EXPECT_EQ(ev.throws[0].track, 0);
  EXPECT_EQ(ev.summary.false_tracks, 1);
}

TEST(Evaluation, TableAndJsonNameTheFigures) {
  const std::vector<ImpactRow> impacts = {{0, 1000 * kMs, 0.0, 0.0}};
  const Evaluation ev = evaluate(impacts, {estimate(1, 900 * kMs, 0.003, 0.004, 1000 * kMs, 6)});
  const std::string table = format_evaluation_table(ev);
  EXPECT_NE(table.find("0.50"), std::string::npos) << table;  // 5 mm error in cm
  EXPECT_NE(table.find("throws tracked: 1 of 1    false tracks: 0 (0 of them"), std::string::npos) << table;
  const std::string json = summary_json(ev.summary);
  EXPECT_NE(json.find("\"last_error_cm\": {\"median\": 0.5"), std::string::npos) << json;
}

}  // namespace
}  // namespace dartcatch::tools
