// The live pipeline on the simulated cell, in real time: nothing lost, every throw tracked, ROI
// readout engaged within two frames of a track start with far fewer pixels, and the faults of
// issue 5 — a late partner frame, a missing frame, an incomplete frame — each handled as
// docs/pipeline.md says, with every frame processed or counted.
#include <gtest/gtest.h>

#include <cstdio>

#include "dartcatch/rt/runtime/allocation_probe.hpp"  // counts hot-path allocations: this file only
#include "dartcatch/tools/live_run.hpp"
#include "shm_test_names.hpp"

namespace dartcatch {
namespace {

// Under a sanitizer the cameras' rendering and the detector run several times slower: a lower
// frame rate and a longer pairing wait keep the run real-time, so what a sanitizer checks is
// the pipeline's memory and threads, not its speed.
// At 10 fps a throw gives too few frames to track and window it, so those checks are the
// plain build's; a sanitizer build checks the accounting (and reports races and memory errors).
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr double kFps = 10.0;
constexpr std::int64_t kPairingWaitNs = 300'000'000;
constexpr bool kRealRate = false;
#else
constexpr double kFps = 100.0;
constexpr std::int64_t kPairingWaitNs = rt::PairingConfig{}.max_wait_ns;
constexpr bool kRealRate = true;
#endif

tools::RunConfig cell(double seconds, int throws, std::uint64_t seed) {
  tools::RunConfig config;
  config.sim.scene.fps = kFps;
  config.pipeline.pairing.max_wait_ns = kPairingWaitNs;
  config.duration_s = seconds;
  config.sim.scene.seed = seed;
  config.sim.scene.throws = throws;
  config.sim.scene.gap_between_throws_s = 0.5;
  config.pipeline.shm_prefix = test::unique_shm_name();
  return config;
}

tools::LiveRunResult run(const tools::RunConfig& config) {
  auto result = tools::run_live(config);
  EXPECT_TRUE(result) << result.error().message;
  if (!result) return {};
  std::printf("%s", tools::format_summary(result->summary).c_str());
  return *result;
}

// Every frame a camera was triggered for is accounted for: delivered and processed, or counted
// where it was lost.
void expect_every_frame_accounted_for(const tools::RunSummary& s) {
  EXPECT_EQ(s.camera_frames, s.frames + s.camera_drops + s.camera_underruns + s.discarded_at_stop);
  // What other processes see in the shm segments' camera counters is what the cameras counted.
  EXPECT_EQ(s.stream.frames, s.frames);
  EXPECT_EQ(s.stream.incomplete, s.frames_incomplete);
  EXPECT_EQ(s.stream.sensor_drops, s.camera_drops);
  EXPECT_EQ(s.stream.underruns, s.camera_underruns);
  // Every processed trigger is matched with the trigger source's event for it (the simulated
  // line's pulses, drained by dc-trigger), at the same time as its frames say.
  EXPECT_TRUE(s.trigger_source);
  EXPECT_EQ(s.trigger_events_matched, s.triggers_processed);
  EXPECT_EQ(s.triggers_without_event, 0u);
  EXPECT_EQ(s.trigger_time_mismatches, 0u);
  EXPECT_EQ(s.frames, s.frames_paired + s.frames_late + s.frames_pairing_overflow + s.transport_lost);
  EXPECT_EQ(s.frames_detected + s.frames_incomplete, s.frames_paired + s.frames_late + s.frames_pairing_overflow + s.transport_lost);
}

// Frames this VM's scheduler made late (a thread stalled past the pairing wait): real-time
// noise of the machine, not a defect, but it must stay rare; docs/pipeline.md, "Latency".
void expect_scheduling_losses_rare(const tools::RunSummary& s) {
  EXPECT_LE(s.frames_late * 200, s.frames) << "more than 0.5 % of the frames late";
}

TEST(LivePipeline, SimulatedCellLosesNothingTracksEveryThrowAndEngagesRoi) {
  const tools::LiveRunResult r = run(cell(8.0, 6, 31));
  const tools::RunSummary& s = r.summary;
  expect_every_frame_accounted_for(s);
  EXPECT_EQ(s.camera_drops + s.camera_underruns + s.transport_lost, 0u) << "nothing lost by design";
  expect_scheduling_losses_rare(s);
  EXPECT_LE(s.triggers_partial, s.frames_late) << "a trigger goes on alone only when its partner is late";
  if (!kRealRate) GTEST_SKIP() << "tracking and ROI need the real frame rate (sanitizer build)";
  ASSERT_GE(s.throws, 5);
  EXPECT_EQ(s.throws_tracked, s.throws);
  EXPECT_GT(s.catches, 0);
  EXPECT_GE(s.roi_engagements, static_cast<std::uint64_t>(s.throws));
  EXPECT_LE(s.roi_engage_frames_max, 2);
  ASSERT_GT(s.pixels_per_frame_roi, 0.0);
  EXPECT_GE(s.pixels_per_frame_full / s.pixels_per_frame_roi, 10.0);
  EXPECT_GT(s.complete_to_setpoint.count, 0u);
}

TEST(LivePipeline, ALatePartnerFrameIsWaitedForWithinTheBoundAndDroppedBeyondIt) {
  tools::RunConfig within = cell(3.0, 3, 32);
  within.sim.late_probability = 0.1;
  within.sim.late_ns = kPairingWaitNs / 8;  // well under the pairing wait
  const tools::RunSummary a = run(within).summary;
  expect_every_frame_accounted_for(a);
  expect_scheduling_losses_rare(a);
  EXPECT_LE(a.triggers_partial, a.frames_late) << "a partner this late is paired";

  tools::RunConfig beyond = cell(3.0, 3, 33);
  beyond.sim.late_probability = 0.1;
  beyond.sim.late_ns = kPairingWaitNs * 3;  // far beyond the wait: the lone frame goes on, the late one is counted
  const tools::RunSummary b = run(beyond).summary;
  expect_every_frame_accounted_for(b);
  EXPECT_GT(b.frames_late, 0u);
  EXPECT_GT(b.triggers_partial, 0u);
  EXPECT_EQ(b.frames_dropped, b.frames_late) << "late frames are the only losses";
  if (kRealRate) {
    EXPECT_EQ(b.throws_tracked, b.throws);
  }
}

TEST(LivePipeline, AMissingFrameLeavesItsPartnerAloneAndIsCounted) {
  tools::RunConfig config = cell(3.0, 3, 34);
  config.sim.scene.drop_probability = 0.05;
  const tools::RunSummary s = run(config).summary;
  expect_every_frame_accounted_for(s);
  EXPECT_GT(s.camera_drops, 0u);
  EXPECT_EQ(s.frames_dropped, s.camera_drops + s.frames_late);
  expect_scheduling_losses_rare(s);
  EXPECT_GT(s.triggers_partial, 0u);
  EXPECT_LE(s.triggers_partial, s.camera_drops + s.frames_late);
  // A trigger both cameras lost is an event without frames; none can exceed the lost frames.
  EXPECT_LE(s.trigger_events_without_frames * 2, s.camera_drops + s.frames_late);
  if (kRealRate) {
    EXPECT_EQ(s.throws_tracked, s.throws);
  }
}

TEST(LivePipeline, AnIncompleteFrameIsCountedAndNotDetected) {
  tools::RunConfig config = cell(3.0, 3, 35);
  config.sim.scene.incomplete_probability = 0.05;
  const tools::RunSummary s = run(config).summary;
  expect_every_frame_accounted_for(s);
  EXPECT_GT(s.frames_incomplete, 0u);
  EXPECT_EQ(s.frames_dropped, s.frames_late) << "incomplete frames are delivered, paired and counted, not lost";
  expect_scheduling_losses_rare(s);
  if (kRealRate) {
    EXPECT_EQ(s.throws_tracked, s.throws);
  }
}

}  // namespace
}  // namespace dartcatch
