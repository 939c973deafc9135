// Hardware-in-the-loop with recorded trigger timestamps (docs/trigger.md "Trigger log"): the
// live pipeline on the simulated cell, its cameras exposing at a shipped log's exact times and
// its trigger source replaying the log's events (sim.trigger_log). What must hold whatever the
// machine's speed: every pulse of the log exposed by every camera and each frame processed or
// counted where it was lost; every processed trigger paired with the log's event for it at the
// same time, the pulses whose events the log lacks counted as triggers without an event, none
// mismatched. And the setpoints equal those of an offline replay of the same scene
// (tools/live_replay.hpp): the run keeps what its setpoint sink was offered and, per processed
// trigger and camera, what the tracker saw (exposure time, window read, used / incomplete /
// missing, and the frames that came late); the same scene is rendered again by the simulated
// cameras' renderer at those times in those windows, the unused frames marked missing or
// incomplete, and run through the replay engine's detector -> stereo tracker -> setpoint
// formation. Same count, same order, every field bit for bit (doubles by their bits) except the
// hand-off's wall-clock time made_ns: the in-process sink passes setpoints on as they are, no
// quantisation between them. Shown able to fail on a real record: replayed with the scene 1 us
// later it differs. One more run adds camera faults (drops, incomplete frames, frames late
// beyond the pairing wait), so the comparison covers triggers processed with one camera and
// frames the live run did not use. A log that ends before the scene's first throw compares two
// empty sequences (said so in its line). The latency percentiles are printed, not asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "dartcatch/drivers/trigger/trigger_log.hpp"
#include "dartcatch/rt/runtime/allocation_probe.hpp"  // counts hot-path allocations: this file only
#include "dartcatch/tools/can_robot_sim.hpp"  // live_cell_throws
#include "dartcatch/tools/live_replay.hpp"
#include "dartcatch/tools/live_run.hpp"
#include "shm_test_names.hpp"
#include "source_tree.hpp"

namespace dartcatch {
namespace {

namespace fs = std::filesystem;
const fs::path kLogs = dartcatch::test::source_root() / "tests" / "data" / "trigger_logs";

struct LogFacts {
  std::uint64_t events = 0, pulses = 0;  // pulses: the log's sequence span (events + lost ones)
  double seconds = 0;
};

LogFacts facts_of(const fs::path& log) {
  auto events = trigger::read_trigger_log(log);
  EXPECT_TRUE(events.has_value()) << events.error().message;
  if (!events) return {};
  LogFacts f;
  f.events = events->size();
  f.pulses = static_cast<std::uint64_t>(events->back().sequence - events->front().sequence + 1);
  f.seconds = 1e-9 * static_cast<double>(events->back().host_ns - events->front().host_ns);
  return f;
}

struct Variant {
  // Whether the live/offline check can fail on a real run, not only on made-up sequences: the
  // same record replayed with the scene 1 us later (the dart a few µm further along its path)
  // must give different setpoints.
  bool also_perturbed = false;
  // Camera faults (per frame, deterministic from the seed): dropped, incomplete, and late
  // beyond the pairing wait, so the live run processes triggers with one camera's frame and
  // drops late ones, and the offline replay must mark exactly those missing or incomplete.
  bool faults = false;
};

void replay_log(const std::string& name, Variant variant = {}) {
  const fs::path log = kLogs / name;
  const LogFacts facts = facts_of(log);
  ASSERT_GT(facts.events, 0u);
  tools::RunConfig config;
  config.sim.trigger_log = log.string();
  config.duration_s = facts.seconds + 0.5;  // the cameras stop with the log; a little more to finish
  config.sim.scene.seed = 4242;
  config.sim.scene.gap_between_throws_s = 0.5;
  if (variant.faults) {
    config.sim.scene.drop_probability = 0.04;
    config.sim.scene.incomplete_probability = 0.04;
    config.sim.late_probability = 0.04;
    config.sim.late_ns = 2 * config.pipeline.pairing.max_wait_ns;
  }
  config.pipeline.shm_prefix = test::unique_shm_name();
  auto result = tools::run_live(config);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const tools::RunSummary& s = result->summary;
  std::printf("%s", tools::format_summary(s).c_str());

  // Every pulse of the log exposed by both cameras; each frame delivered or counted lost.
  EXPECT_EQ(s.camera_frames, 2 * facts.pulses);
  EXPECT_EQ(s.camera_frames, s.frames + s.camera_drops + s.camera_underruns + s.discarded_at_stop);
  EXPECT_EQ(s.frames, s.frames_paired + s.frames_late + s.frames_pairing_overflow + s.transport_lost);
  EXPECT_EQ(s.frames_detected + s.frames_incomplete, s.frames_paired + s.frames_late + s.frames_pairing_overflow + s.transport_lost);
  EXPECT_EQ(s.stream.frames, s.frames);

  // Pairing with the log's events, under its jitter, bursts, rate changes and gaps.
  ASSERT_TRUE(s.trigger_source);
  EXPECT_EQ(s.trigger_time_mismatches, 0u);
  EXPECT_EQ(s.trigger_events_without_frames + s.trigger_events_matched, facts.events)
      << "every event of the log matched by frames or counted without frames";
  EXPECT_EQ(s.triggers_without_event, s.triggers_processed - s.trigger_events_matched);
  EXPECT_LE(s.triggers_without_event, facts.pulses - facts.events) << "only the pulses the log has no event for";
  if (s.frames_dropped == 0) {
    EXPECT_EQ(s.triggers_processed, facts.pulses);
    EXPECT_EQ(s.triggers_without_event, facts.pulses - facts.events);
    EXPECT_EQ(s.triggers_partial, 0u);
  }

  // The live setpoints against an offline replay of the same scene.
  const tools::LiveRunRecord& record = result->record;
  EXPECT_EQ(record.frames_not_kept, 0u);
  EXPECT_EQ(record.setpoints_not_kept, 0u);
  EXPECT_EQ(record.setpoints.size(), s.setpoints);
  const tools::LiveFrameUse use = tools::count_frame_use(record);
  EXPECT_EQ(use.triggers, s.triggers_processed);
  EXPECT_EQ(use.used + use.incomplete, s.frames_paired);
  EXPECT_EQ(use.used + use.incomplete + use.missing, 2 * s.triggers_processed);
  EXPECT_EQ(use.late, s.frames_late);
  const auto offline_start = std::chrono::steady_clock::now();
  auto offline = tools::replay_live_run(config, record);
  const double offline_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - offline_start).count();
  ASSERT_TRUE(offline.has_value()) << offline.error().message;
  EXPECT_EQ(offline->counts.triggers, use.triggers);
  EXPECT_EQ(offline->counts.frames_missing, use.missing);
  EXPECT_EQ(offline->counts.frames_incomplete, use.incomplete);
  // A log that ends before the scene's first throw is released (gpio-monitor-100hz.csv: 1 s;
  // the first release is at 1.035 s) can only compare two empty sequences; any other must
  // compare setpoints, or the check proves nothing.
  const std::vector<sim::Throw> throws = tools::live_cell_throws(config);
  const bool a_dart_flies = std::any_of(throws.begin(), throws.end(), [&](const sim::Throw& t) {
    return static_cast<double>(t.release_ns) < 1e9 * facts.seconds - 1e8;
  });
  if (a_dart_flies) {
    EXPECT_GT(record.setpoints.size(), 0u) << "no setpoints: the comparison would prove nothing";
  }
  const auto difference = tools::first_setpoint_difference(record.setpoints, offline->setpoints);
  EXPECT_FALSE(difference.has_value()) << name << ": " << difference.value_or("");
  if (variant.faults) {
    EXPECT_GT(use.missing, 0u);
    EXPECT_GT(use.incomplete, 0u);
    EXPECT_GT(use.late, 0u);
  }
  if (variant.also_perturbed) {
    tools::LiveRunRecord later = record;
    later.epoch_ns -= 1000;  // every exposure 1 us later in scene time
    auto moved = tools::replay_live_run(config, later);
    ASSERT_TRUE(moved.has_value()) << moved.error().message;
    const auto seen = tools::first_setpoint_difference(record.setpoints, moved->setpoints);
    EXPECT_TRUE(seen.has_value()) << "a scene 1 us later gave the same setpoints: the comparison cannot see a change";
    std::printf("HIL %s: the scene 1 us later: %s\n", name.c_str(), seen.value_or("no difference").c_str());
  }
  std::printf("HIL %s: setpoints compared: %zu live, %zu offline; %llu triggers, frames %llu used, %llu incomplete, "
              "%llu missing, %llu late; %llu offline candidates; offline replay %.2f s%s\n",
              name.c_str(), record.setpoints.size(), offline->setpoints.size(), static_cast<unsigned long long>(use.triggers),
              static_cast<unsigned long long>(use.used), static_cast<unsigned long long>(use.incomplete),
              static_cast<unsigned long long>(use.missing), static_cast<unsigned long long>(use.late),
              static_cast<unsigned long long>(offline->counts.detections), offline_s,
              a_dart_flies ? "" : " (the log ends before the first throw: two empty sequences)");

  std::printf("HIL %s: %llu pulses, %llu events; frame complete -> setpoint median %.1f us, p99 %.1f us, max %.1f us (%llu); "
              "trigger -> setpoint median %.1f us, p99 %.1f us (not asserted)\n",
              name.c_str(), static_cast<unsigned long long>(facts.pulses), static_cast<unsigned long long>(facts.events),
              s.complete_to_setpoint.median_us, s.complete_to_setpoint.p99_us, s.complete_to_setpoint.max_us,
              static_cast<unsigned long long>(s.complete_to_setpoint.count), s.trigger_to_setpoint.median_us, s.trigger_to_setpoint.p99_us);
}

TEST(HilTriggerLog, JitterAndLatePulses) { replay_log("jitter-100hz.csv", {.also_perturbed = true}); }
TEST(HilTriggerLog, JitterWithDroppedIncompleteAndLateFrames) { replay_log("jitter-100hz.csv", {.faults = true}); }
TEST(HilTriggerLog, Bursts) { replay_log("bursts-100hz.csv"); }
TEST(HilTriggerLog, DoubleRate) { replay_log("rate-2x.csv"); }
TEST(HilTriggerLog, FiftyMillisecondGapAndLostEvents) { replay_log("gap-50ms.csv"); }
TEST(HilTriggerLog, RecordedFromTheSimulatedSource) { replay_log("sim-monitor-100hz.csv"); }
TEST(HilTriggerLog, RecordedFromAGpioLineInTheKernelVm) { replay_log("gpio-monitor-100hz.csv"); }
TEST(HilTriggerLog, RecordedFromTheUsbControllerEmulator) { replay_log("usb-monitor-200hz.csv"); }

}  // namespace
}  // namespace dartcatch
