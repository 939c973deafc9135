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
    for (std::uint64_t n = 0; n < 5; ++n) {
      TriggerRow row{record(n, n == 2 ? 0 : 70), 0, 0};
      if (n == 3) row = {row.stages, row.stages.t_ns[5] - 2'000, row.stages.t_ns[5] + 30'000};
      out << stage_csv_row(row) << '\n';
    }
  }
  auto rows = read_stage_csv(file);
  ASSERT_TRUE(rows.has_value()) << rows.error().message;
  ASSERT_EQ(rows->size(), 5u);
  for (std::uint64_t n = 0; n < 5; ++n) {
    const auto want = record(n, n == 2 ? 0 : 70);
    EXPECT_EQ(std::memcmp(&(*rows)[n].stages, &want, sizeof want), 0) << n;
    EXPECT_EQ((*rows)[n].can_tx_ns, n == 3 ? want.t_ns[5] + 30'000 : 0u) << n;
    EXPECT_EQ((*rows)[n].setpoint_handed_ns, n == 3 ? want.t_ns[5] - 2'000 : 0u) << n;
  }
  {  // a file from before the CAN TX columns: still read, without CAN TX stamps
    const fs::path old = dir / "old.csv";
    std::ofstream(old) << kStageCsvHeaderWithoutCan << "\n1,2,3,4,5,6,7,3,2\n";
    auto old_rows = read_stage_csv(old);
    ASSERT_TRUE(old_rows.has_value()) << old_rows.error().message;
    ASSERT_EQ(old_rows->size(), 1u);
    EXPECT_EQ((*old_rows)[0].stages.t_ns[5], 7u);
    EXPECT_EQ((*old_rows)[0].can_tx_ns, 0u);
  }
  const auto bad = [&](const std::string& body) {
    const fs::path f = dir / "bad.csv";
    std::ofstream(f) << body;
    auto r = read_stage_csv(f);
    return r ? std::string("accepted") : r.error().message;
  };
  const std::string h = std::string(kStageCsvHeader) + "\n";
  EXPECT_NE(bad("seq,x\n").find("bad.csv:1: header must be"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3\n").find("bad.csv:2: only 3 of 11 columns"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3,4,5,6,7,8,9,10,11,12\n").find("bad.csv:2: more than 11 columns"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3,4,x5,6,7,3,0,0,0\n").find("bad.csv:2: column detection_ns: 'x5'"), std::string::npos);
  EXPECT_NE(bad(h + "1,2,3,4,5,6,7,3,0,0,-1\n").find("bad.csv:2: column can_tx_ns: '-1'"), std::string::npos);
  EXPECT_NE(bad(h + "5,2,3,4,5,6,7,3,0,0,0\n4,2,3,4,5,6,7,3,0,0,0\n").find("bad.csv:3: seq 4 is not after"), std::string::npos);
  EXPECT_NE(bad(std::string(kStageCsvHeaderWithoutCan) + "\n1,2,3,4,5,6,7,3,0,0,0\n").find("bad.csv:2: more than 9 columns"),
            std::string::npos);
  EXPECT_NE(bad("").find("empty"), std::string::npos);
}

TEST(LatencyReport, TraceIsValidTraceEventJsonWithATrackPerStageAndThread) {
  std::vector<TriggerRow> rows;
  for (std::uint64_t n = 0; n < 50; ++n) rows.push_back({record(n, n % 10 == 3 ? 2500 : 60), 0, 0});
  // A stall: trigger 50's detection finishes before 49's track update ended -> overlapping lane.
  auto late = record(50, 60);
  rows.back().stages.t_ns[4] = late.t_ns[3] + 10'000'000;
  rows.back().stages.t_ns[5] = rows.back().stages.t_ns[4] + 1000;
  rows.push_back({late, 0, 0});
  LatencyProfile profile(10, 1000, 2);
  for (const auto& r : rows) profile.add(r.stages);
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
  EXPECT_EQ(svg.find("CAN TX"), std::string::npos);  // no CAN: no CAN stages
}

// With setpoints on CAN: a CAN TX track (one slice per stamped setpoint, from handed to the
// stamp), the CAN histograms in the picture.
TEST(LatencyReport, CanTxStagesGetATrackAndHistograms) {
  std::vector<TriggerRow> rows;
  LatencyProfile profile(10, 1000, 2);
  for (std::uint64_t n = 0; n < 20; ++n) {
    TriggerRow row{record(n, n % 4 == 0 ? 0 : 60), 0, 0};
    if (n % 4 == 1 || n % 4 == 2) {  // stamped; n % 4 == 3: sent without a stamp
      row.setpoint_handed_ns = row.stages.t_ns[5] - 3'000;
      row.can_tx_ns = row.stages.t_ns[5] + 20'000;
      shm::CanTxStamp can{n, row.stages.t_ns[0], row.setpoint_handed_ns, row.can_tx_ns, static_cast<std::uint32_t>(n), 0};
      profile.add_can_tx(can);
    }
    profile.add(row.stages);
    rows.push_back(row);
  }
  profile.set_can_counts(true, 15, 10, 0);
  LatencyView view{"test", 1234, 1.0, 10, 1000, true, {}, profile.snapshot()};
  test::TraceStats stats;
  const auto problems = test::check_trace_events(latency_trace_json(rows, view), stats);
  for (const auto& p : problems) ADD_FAILURE() << p;
  EXPECT_EQ(stats.complete, 20u * 4u + 15u * 1u + 10u);  // 4 stages each, the setpoint stage 15 times, CAN TX 10
  EXPECT_EQ(stats.slices_per_thread[std::make_pair(1234, 6)], 10u);
  EXPECT_EQ(stats.thread_names.size(), 6u);
  const std::string svg = latency_report_svg(rows, view);
  EXPECT_NE(svg.find("setpoint sent -&gt; CAN TX"), std::string::npos);
  EXPECT_NE(svg.find("trigger -&gt; CAN TX"), std::string::npos);
}

TEST(LatencyJson, SnapshotIsValidJsonWithEveryStage) {
  LatencyProfile profile(10, 1000, 2);
  for (std::uint64_t n = 0; n < 20; ++n) profile.add(record(n, 80));
  LatencyView view{"/dartcatch \"q\"", 99, 2.5, 10, 1000, false, {CameraHealth{"/dartcatch-cam0", 40, 1, 0, 0, 40, 0, 0}}, profile.snapshot()};
  const test::JsonValue j = test::JsonParser::parse(format_latency_json(view));
  EXPECT_EQ(j["source"].string(), "/dartcatch \"q\"");
  EXPECT_EQ(j["counts"]["triggers"].number(), 20);
  EXPECT_EQ(j["cameras"].array().size(), 1u);
  for (std::size_t k = 0; k < kLatencyStageCount; ++k) {
    // Without CAN (the in-process sink) the CAN TX stages are absent.
    EXPECT_EQ(j["stages"].has(latency_stages()[k].key), !is_can_stage(k)) << latency_stages()[k].key;
  }
  EXPECT_FALSE(std::get<bool>(j["can"]["active"].v));
  EXPECT_EQ(j["can"]["records"].number(), 0);
  EXPECT_NEAR(j["stages"]["frame_complete_to_setpoint"]["window"]["p50_us"].number(), 80.0, 1e-9);
  EXPECT_EQ(format_latency_terminal(view).find("CAN TX"), std::string::npos);
}

// The CAN stages come from the CAN TX records alone: setpoint handed -> stamp, trigger ->
// stamp; the sink's counts are shown beside them, and "without a stamp" is sent - stamped.
TEST(LatencyProfile, CanTxStagesFromTheirRecordsWithTheSinksCounts) {
  LatencyProfile profile(1.0, 1000, 2);  // 1 s window = 100 triggers
  for (std::uint64_t n = 0; n < 200; ++n) {
    const auto t = record(n, 60);
    profile.add(t);
    if (n % 2 == 0) {  // every other setpoint stamped; handed 2 us before "sent", stamped 10 + n/10 us after
      const std::uint64_t handed = t.t_ns[5] - 2'000;
      profile.add_can_tx({n, t.t_ns[0], handed, t.t_ns[5] + 10'000 + (n / 10) * 1'000, static_cast<std::uint32_t>(n), 0});
    }
  }
  profile.add_can_tx_lost(2);
  profile.set_can_counts(true, 200, 100, 1);
  const LatencySnapshot s = profile.snapshot();
  EXPECT_TRUE(can_stages_present(s));
  EXPECT_EQ(s.counts.can_tx, 100u);
  EXPECT_EQ(s.counts.can_tx_lost, 2u);
  EXPECT_EQ(can_without_stamp(s.counts), 100u);
  const Percentiles& handed_to_tx = s.since_start[kFirstCanStage];
  const Percentiles& trigger_to_tx = s.since_start[kFirstCanStage + 1];
  EXPECT_EQ(handed_to_tx.count, 100u);
  EXPECT_EQ(trigger_to_tx.count, 100u);
  EXPECT_NEAR(handed_to_tx.max_us, 2.0 + 10.0 + 19.0, 1e-6);
  // trigger -> TX = trigger -> setpoint sent of the record, + 10 + n/10 us
  const double trigger_to_setpoint_us = 1e-3 * static_cast<double>(stage_interval_ns(record(0, 60), latency_stages()[6]));
  EXPECT_NEAR(trigger_to_tx.max_us, trigger_to_setpoint_us + 10.0 + 19.0, 1e-6);
  // The window (trigger times within 1 s of the newest: triggers 100..199) holds 50 of them.
  EXPECT_EQ(s.window[kFirstCanStage].count, 50u);
  EXPECT_NEAR(s.window[kFirstCanStage].p50_us, 2.0 + 10.0 + 14.0, 1e-6);  // n = 100..198: 10..19 us; the 25th of 50: n = 140..148

  LatencyView view{"/dartcatch", 99, 2.5, 1, 1000, true, {}, s};
  const test::JsonValue j = test::JsonParser::parse(format_latency_json(view));
  EXPECT_TRUE(std::get<bool>(j["can"]["active"].v));
  EXPECT_EQ(j["can"]["stamped"].number(), 100);
  EXPECT_EQ(j["can"]["without_stamp"].number(), 100);
  EXPECT_EQ(j["stages"]["trigger_to_can_tx"]["since_start"]["count"].number(), 100);
  EXPECT_EQ(j["stages"]["setpoint_to_can_tx"]["window"]["count"].number(), 50);
  const std::string terminal = format_latency_terminal(view);
  EXPECT_NE(terminal.find("setpoint sent -> CAN TX"), std::string::npos);
  EXPECT_NE(terminal.find("CAN TX: 200 setpoint frames sent, 100 stamped, 100 without a stamp"), std::string::npos);
}

}  // namespace
}  // namespace dartcatch::tools
