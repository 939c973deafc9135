// `dartcatch latency` against `dartcatch run`, two processes as a user runs them: the profiler
// waits for the appliance, observes its shared memory read-only while it runs the simulated cell
// at 100 fps, and ends when it stops. Its counts must be the appliance's own (run summary): every
// processed trigger, setpoint and frame seen once, none lost; its since-start percentiles of
// frame complete -> setpoint the same as the appliance's histogram (same values, same bins).
// Also: the report's trace validates as trace-event JSON; no appliance and another layout
// version give clear messages.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "dartcatch/shm/region.hpp"
#include "json_value.hpp"
#include "trace_event_check.hpp"
#include "run_command.hpp"

namespace dartcatch::test {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string unique_prefix(const char* tag) { return "/dctest-lat-" + std::to_string(getpid()) + "-" + tag; }

std::uint64_t u(const JsonValue& v) { return static_cast<std::uint64_t>(v.number()); }

TEST(LatencyProfiler, CountsMatchTheAppliancesRunSummary) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("latency-live-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string prefix = unique_prefix("live");
  std::ofstream(dir / "cell.yaml") << "shm:\n  prefix: " << prefix << "\n";
  const fs::path summary = dir / "summary.json", profile = dir / "latency.json", csv = dir / "latency.csv", report = dir / "report";

  // The profiler first: it waits for the appliance's segments to appear.
  const std::string profiler_command = std::string(DARTCATCH_BINARY) + " latency --prefix " + prefix + " --wait 60 --quiet --json " +
                                       profile.string() + " --csv " + csv.string() + " --report " + report.string() + " 2>&1";
  std::FILE* profiler = popen(profiler_command.c_str(), "r");
  ASSERT_NE(profiler, nullptr);
  int status = 0;
  const std::string run_output = run_command(std::string(DARTCATCH_BINARY) + " run --config " + (dir / "cell.yaml").string() +
                                                 " --duration 6 --summary-json " + summary.string(),
                                             &status);
  std::printf("%s", run_output.c_str());
  ASSERT_EQ(status, 0) << run_output;
  std::string profiler_output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, profiler) != nullptr) profiler_output += buffer;
  const int profiler_status = pclose(profiler);
  std::printf("profiler: %s", profiler_output.c_str());
  ASSERT_EQ(profiler_status, 0) << profiler_output;

  const JsonValue run = JsonParser::parse(slurp(summary));
  const JsonValue lat = JsonParser::parse(slurp(profile));
  std::printf("%s", slurp(profile).c_str());
  EXPECT_TRUE(std::get<bool>(lat["stopped"].v));  // it saw the appliance stop: final figures
  const JsonValue& c = lat["counts"];
  EXPECT_GT(u(run["triggers_processed"]), 500u);  // 6 s at 100 fps
  EXPECT_EQ(u(c["triggers"]), u(run["triggers_processed"]));
  EXPECT_EQ(u(c["setpoints"]), u(run["setpoints"]));
  EXPECT_EQ(u(c["frames"]), u(run["frames_paired"]));
  EXPECT_EQ(u(c["triggers_partial"]), u(run["triggers_partial"]));
  EXPECT_EQ(u(c["telemetry_lost"]), 0u);
  // The simulated robot in-process: no CAN TX stamps, so no CAN stages (tests/vm/groups/can has them).
  EXPECT_FALSE(std::get<bool>(lat["can"]["active"].v));
  EXPECT_EQ(u(lat["can"]["records"]), 0u);
  EXPECT_FALSE(lat["stages"].has("setpoint_to_can_tx"));
  EXPECT_FALSE(lat["stages"].has("trigger_to_can_tx"));
  std::uint64_t frames = 0, incomplete = 0;
  ASSERT_EQ(lat["cameras"].array().size(), 2u);
  for (const JsonValue& cam : lat["cameras"].array()) {
    frames += u(cam["frames"]);
    incomplete += u(cam["incomplete"]);
  }
  EXPECT_EQ(frames, u(run["stream"]["frames"]));
  EXPECT_EQ(incomplete, u(run["stream"]["incomplete"]));
  // The same values in the same bins as the tracker's own histograms.
  for (const auto& [mine, theirs] : {std::pair{"frame_complete_to_setpoint", "frame_complete_to_setpoint"},
                                     std::pair{"trigger_to_setpoint", "trigger_to_setpoint"}}) {
    const JsonValue& p = lat["stages"][mine]["since_start"];
    const JsonValue& r = run["latency_us"][theirs];
    EXPECT_EQ(u(p["count"]), u(r["count"])) << mine;
    EXPECT_NEAR(p["p50_us"].number(), r["median_us"].number(), 1e-3) << mine;
    EXPECT_NEAR(p["p99_us"].number(), r["p99_us"].number(), 1e-3) << mine;
    EXPECT_NEAR(p["max_us"].number(), r["max_us"].number(), 1e-3) << mine;
  }

  // The CSV: one row per processed trigger.
  std::ifstream rows(csv);
  std::string line;
  std::size_t lines = 0;
  while (std::getline(rows, line)) ++lines;
  EXPECT_EQ(lines, 1 + u(c["triggers"]));

  // The report: a picture and a trace, the trace valid trace-event JSON with one slice per stage
  // reached, per trigger.
  const std::string svg = slurp(report / "latency.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  TraceStats stats;
  const auto problems = check_trace_events(slurp(report / "latency-trace.json"), stats);
  for (const std::string& p : problems) ADD_FAILURE() << p;
  std::uint64_t slices = 0;
  for (const char* stage : {"trigger_to_exposure", "exposure_to_frame_complete", "frame_complete_to_detection", "detection_to_track_update",
                            "track_update_to_setpoint"})
    slices += u(lat["stages"][stage]["since_start"]["count"]);
  EXPECT_EQ(stats.complete, slices);
  EXPECT_EQ(stats.instant, u(c["deadline_misses"]));
  EXPECT_GE(stats.thread_names.size(), 5u);
}

TEST(LatencyProfiler, NoApplianceRunningSaysSo) {
  int status = 0;
  const std::string out = run_command(std::string(DARTCATCH_BINARY) + " latency --prefix " + unique_prefix("none"), &status);
  EXPECT_EQ(WEXITSTATUS(status), 3) << out;
  EXPECT_NE(out.find("no appliance is running"), std::string::npos) << out;
  EXPECT_NE(out.find(unique_prefix("none") + "-cam0"), std::string::npos) << out;
}

TEST(LatencyProfiler, OtherLayoutVersionIsNamed) {
  const std::string prefix = unique_prefix("version");
  shm::SegmentConfig config;
  config.slot_count = 2;
  config.max_frame_bytes = 4096;
  auto region = shm::Region::create(prefix + "-cam0", config);
  ASSERT_TRUE(region.has_value()) << region.error().message;
  region->header().layout_version = shm::layout_version + 1;
  int status = 0;
  const std::string out = run_command(std::string(DARTCATCH_BINARY) + " latency --prefix " + prefix, &status);
  EXPECT_EQ(WEXITSTATUS(status), 3) << out;
  EXPECT_NE(out.find("layout_version: segment has " + std::to_string(shm::layout_version + 1) + ", this process expects " +
                     std::to_string(shm::layout_version)),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("different builds"), std::string::npos) << out;
}

}  // namespace
}  // namespace dartcatch::test
