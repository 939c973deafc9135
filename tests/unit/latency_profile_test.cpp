// The latency profiler's arithmetic and files, on made-up telemetry: intervals per stage,
// window vs since-start percentiles, deadline misses, partial triggers, the per-trigger CSV
// (round trip; bad input named by file:line and column), and the report's trace-event JSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstring>
#include <fstream>
#include <sstream>

#include "dartcatch/tools/latency_output.hpp"
#include "dartcatch/tools/latency_profile.hpp"
#include "dartcatch/tools/latency_report.hpp"
#include "json_value.hpp"
#include "trace_event_check.hpp"

namespace dartcatch::tools {
namespace {

namespace fs = std::filesystem;

// Trigger n at n * 10 ms; complete -> setpoint takes `setpoint_us` (0: no setpoint).
shm::StageTimestamps record(std::uint64_t n, double setpoint_us, std::uint32_t cameras = 3) {
  shm::StageTimestamps t;
  t.frame_sequence = n;
  const std::uint64_t trigger = 1'000'000'000 + n * 10'000'000;
  t.t_ns[0] = trigger;
  t.t_ns[1] = trigger + 20'000;                // exposure start 20 us after the trigger
  t.t_ns[2] = trigger + 1'020'000 + 130'000;   // 1 ms exposure, 130 us readout
  t.t_ns[3] = t.t_ns[2] + 40'000;              // detection 40 us
  t.t_ns[4] = t.t_ns[3] + 5'000;               // track update 5 us
  if (setpoint_us > 0) {
    t.t_ns[5] = t.t_ns[2] + static_cast<std::uint64_t>(setpoint_us * 1000);
    t.flags |= shm::stage_flag_setpoint;
  }
  t.cameras_present = cameras;
  return t;
}

TEST(LatencyProfile, StagesAreTheIntervalsBetweenStamps) {
  const auto t = record(0, 60);
  const auto& s = latency_stages();
  EXPECT_EQ(stage_interval_ns(t, s[0]), 20'000);
  EXPECT_EQ(stage_interval_ns(t, s[1]), 1'130'000);
  EXPECT_EQ(stage_interval_ns(t, s[2]), 40'000);
  EXPECT_EQ(stage_interval_ns(t, s[3]), 5'000);
  EXPECT_EQ(stage_interval_ns(t, s[4]), 15'000);
  EXPECT_EQ(stage_interval_ns(t, s[kBudgetStage]), 60'000);
  EXPECT_EQ(stage_interval_ns(t, s[6]), 1'210'000);
  EXPECT_EQ(stage_interval_ns(record(0, 0), s[kBudgetStage]), -1);  // no setpoint: not reached
}

TEST(LatencyProfile, WindowAndSinceStartPercentilesDeadlinesAndCounts) {
  LatencyProfile profile(1.0, 100.0, 2);  // 1 s window = 100 triggers
  // 200 triggers: the first 100 take 500 us (deadline missed), the last 100 take 50..149 us.
  for (std::uint64_t n = 0; n < 100; ++n) profile.add(record(n, 500));
  for (std::uint64_t n = 100; n < 200; ++n) profile.add(record(n, 50 + static_cast<double>(n - 100)));
  profile.add(record(200, 0, 1));  // a partial trigger without a setpoint
  profile.add_lost(3);
  const LatencySnapshot s = profile.snapshot();
  EXPECT_EQ(s.counts.triggers, 201u);
  EXPECT_EQ(s.counts.setpoints, 200u);
  EXPECT_EQ(s.counts.frames, 401u);
  EXPECT_EQ(s.counts.triggers_partial, 1u);
  EXPECT_EQ(s.counts.telemetry_lost, 3u);
  EXPECT_EQ(s.counts.deadline_misses, 100u + 49u);  // 500 us x100, and 101..149 us
  // The window holds triggers 100..200 (trigger times within 1 s of the newest).
  const Percentiles& w = s.window[kBudgetStage];
  EXPECT_EQ(w.count, 100u);
  EXPECT_DOUBLE_EQ(w.p50_us, 99.0);
  EXPECT_DOUBLE_EQ(w.p90_us, 139.0);
  EXPECT_DOUBLE_EQ(w.p99_us, 148.0);
  EXPECT_DOUBLE_EQ(w.max_us, 149.0);
  EXPECT_EQ(s.counts.deadline_misses_window, 49u);
  const Percentiles& all = s.since_start[kBudgetStage];
  EXPECT_EQ(all.count, 200u);
  EXPECT_DOUBLE_EQ(all.p50_us, 150.0);  // upper edge of the 149 us bin
  EXPECT_DOUBLE_EQ(all.max_us, 500.0);
  std::uint64_t binned = 0;
  for (const auto n : s.window_histogram) binned += n;
  EXPECT_EQ(binned, w.count);
  EXPECT_EQ(s.window_histogram[2], 50u);  // [50, 100) us
}

TEST(LatencyStageCsv, RoundTripsAndNamesBadLines) {
  const fs::path dir = fs::path(::testing::TempDir()) / "latency-csv";
  fs::create_directories(dir);
  const fs::path file = dir / "ok.csv";
  {
    std::ofstream out(file);
    out << kStageCsvHeader << '\n';
    for (std::uint64_t n = 0; n < 5; ++n) out << stage_csv_row(record(n, n == 2 ? 0 : 70)) << '\n';
  }
  auto rows = read_stage_csv(file);
  ASSERT_TRUE(rows.has_value()) << rows.error().message;
  ASSERT_EQ(rows->size(), 5u);
  for (std::uint64_t n = 0; n < 5; ++n) {
    const auto want = record(n, n == 2 ? 0 : 70);
    EXPECT_EQ(std::memcmp(&(*rows)[n], &want, sizeof want), 0) << n;
  }
  const auto bad = [&](const std::string& body) {
    const fs::path f = dir / "bad.csv";
    std::ofstream(f) << body;
    auto r = read_stage_csv(f);
    return r ? std::string("accepted") : r.error().message;
  };
  const std::string h = std::string(kStageCsvHeader) + "\n";
  EXPECT_NE(bad("seq,x\n").find("bad.csv:1: header must be"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3\n").find("bad.csv:2: only 3 of 9 columns"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3,4,5,6,7,8,9,10\n").find("bad.csv:2: more than 9 columns"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3,4,x5,6,7,3,0\n").find("bad.csv:2: column detection_ns: 'x5'"), std::string::npos);
  EXPECT_NE(bad(h + "5,2,3,4,5,6,7,3,0\n4,2,3,4,5,6,7,3,0\n").find("bad.csv:3: seq 4 is not after"), std::string::npos);
  EXPECT_NE(bad("").find("empty"), std::string::npos);
}

TEST(LatencyReport, TraceIsValidTraceEventJsonWithATrackPerStageAndThread) {
  std::vector<shm::StageTimestamps> rows;
  for (std::uint64_t n = 0; n < 50; ++n) rows.push_back(record(n, n % 10 == 3 ? 2500 : 60));
  // A stall: trigger 50's detection finishes before 49's track update ended -> overlapping lane.
  auto late = record(50, 60);
  rows.back().t_ns[4] = late.t_ns[3] + 10'000'000;
  rows.back().t_ns[5] = rows.back().t_ns[4] + 1000;
  rows.push_back(late);
  LatencyProfile profile(10, 1000, 2);
  for (const auto& r : rows) profile.add(r);
  LatencyView view{"test", 1234, 1.0, 10, 1000, true, {}, profile.snapshot()};
  test::TraceStats stats;
  const auto problems = test::check_trace_events(latency_trace_json(rows, view), stats);
  for (const auto& p : problems) ADD_FAILURE() << p;
  EXPECT_EQ(stats.complete, 51u * 5u);
  EXPECT_EQ(stats.instant, 5u + 1u);  // triggers 3, 13, 23, 33, 43 and the stalled 49
  EXPECT_EQ(stats.thread_names.size(), 6u);  // five tracks and the overlap lane
  EXPECT_EQ(stats.slices_per_thread[std::make_pair(1234, 14)], 1u);  // the stalled track update's next one

  const std::string svg = latency_report_svg(rows, view);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("frame complete -&gt; setpoint sent"), std::string::npos);  // escaped in XML
}

TEST(LatencyJson, SnapshotIsValidJsonWithEveryStage) {
  LatencyProfile profile(10, 1000, 2);
  for (std::uint64_t n = 0; n < 20; ++n) profile.add(record(n, 80));
  LatencyView view{"/dartcatch \"q\"", 99, 2.5, 10, 1000, false, {CameraHealth{"/dartcatch-cam0", 40, 1, 0, 0, 40, 0, 0}}, profile.snapshot()};
  const test::JsonValue j = test::JsonParser::parse(format_latency_json(view));
  EXPECT_EQ(j["source"].string(), "/dartcatch \"q\"");
  EXPECT_EQ(j["counts"]["triggers"].number(), 20);
  EXPECT_EQ(j["cameras"].array().size(), 1u);
  for (const auto& s : latency_stages()) EXPECT_TRUE(j["stages"].has(s.key)) << s.key;
  EXPECT_NEAR(j["stages"]["frame_complete_to_setpoint"]["window"]["p50_us"].number(), 80.0, 1e-9);
}

}  // namespace
}  // namespace dartcatch::tools
