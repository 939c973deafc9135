// The pieces of the HIL test's live-against-offline comparison that need no live run: the
// recording sink keeps what it passes on (without allocating, overflow counted); the frame
// log likewise; the setpoint comparison finds a one-ulp change, a swap, a missing setpoint and
// names the first that differs; a run's frame log becomes the recording the offline replay
// runs over, and a log no run writes is refused with the trigger and camera named.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "dartcatch/drivers/setpoint/recording_sink.hpp"
#include "dartcatch/rt/pipeline/frame_log.hpp"
#include "dartcatch/tools/live_replay.hpp"

namespace dartcatch {
namespace {

using setpoint::Setpoint;

std::vector<Setpoint> some_setpoints(int n) {
  std::vector<Setpoint> out;
  for (int i = 0; i < n; ++i) {
    Setpoint s;
    s.sequence = static_cast<std::uint32_t>(i);
    s.track_id = 1 + static_cast<std::uint32_t>(i / 4);
    s.trigger_sequence = 40 + i;
    s.trigger_ns = 1'000'000'000 + 10'000'000LL * i;
    s.made_ns = 17 + i;
    s.t_impact_ns = 1'300'000'000 - 1000LL * i;
    s.x_m = 0.01 * i - 0.03;
    s.y_m = 0.1 / (i + 1);
    s.cov_xx = 1e-4 / (i + 1);
    s.cov_xy = -1e-6 * i;
    s.cov_yy = 2e-4 / (i + 1);
    out.push_back(s);
  }
  return out;
}

TEST(SetpointDifference, EqualSequencesAreEqualWhateverTheirHandOffTimes) {
  const auto live = some_setpoints(9);
  auto offline = live;
  for (Setpoint& s : offline) s.made_ns = 0;  // an offline replay has no hand-off time
  EXPECT_FALSE(tools::first_setpoint_difference(live, offline).has_value());
  EXPECT_FALSE(tools::first_setpoint_difference({}, {}).has_value());
}

TEST(SetpointDifference, OneUlpNamesTheSetpointAndTheField) {
  const auto live = some_setpoints(9);
  auto offline = live;
  offline[5].y_m = std::nextafter(offline[5].y_m, 1.0);
  offline[7].x_m += 1.0;  // a later difference is not the first
  const auto diff = tools::first_setpoint_difference(live, offline);
  ASSERT_TRUE(diff.has_value());
  EXPECT_NE(diff->find("setpoint 5 (trigger 45, track 2)"), std::string::npos) << *diff;
  EXPECT_NE(diff->find("y_m"), std::string::npos) << *diff;
}

TEST(SetpointDifference, BitsNotValuesNegativeZeroDiffers) {
  auto live = some_setpoints(4);
  live[3].cov_xy = 0.0;
  auto offline = live;
  offline[3].cov_xy = -0.0;
  const auto diff = tools::first_setpoint_difference(live, offline);
  ASSERT_TRUE(diff.has_value());
  EXPECT_NE(diff->find("setpoint 3"), std::string::npos) << *diff;
  EXPECT_NE(diff->find("cov_xy"), std::string::npos) << *diff;
}

TEST(SetpointDifference, OrderCountsAndAMissingSetpointIsNamed) {
  const auto live = some_setpoints(6);
  auto swapped = live;
  std::swap(swapped[2], swapped[3]);
  auto diff = tools::first_setpoint_difference(live, swapped);
  ASSERT_TRUE(diff.has_value());
  EXPECT_NE(diff->find("setpoint 2 (trigger 42"), std::string::npos) << *diff;

  auto shorter = live;
  shorter.pop_back();
  diff = tools::first_setpoint_difference(live, shorter);
  ASSERT_TRUE(diff.has_value());
  EXPECT_NE(diff->find("6 live setpoints, 5 offline"), std::string::npos) << *diff;
  EXPECT_NE(diff->find("setpoint 5 (trigger 45"), std::string::npos) << *diff;
  diff = tools::first_setpoint_difference(shorter, live);
  ASSERT_TRUE(diff.has_value());
  EXPECT_NE(diff->find("offline one the live run lacks"), std::string::npos) << *diff;
}

class NullSink final : public setpoint::SetpointSink {
 public:
  void offer(const Setpoint&) noexcept override { ++offered; }
  setpoint::SinkCounters counters() const noexcept override { return {offered, 0, 0}; }
  std::uint64_t offered = 0;
};

TEST(RecordingSink, KeepsWhatItPassesOnWithoutAllocatingAndCountsTheRest) {
  NullSink next;
  setpoint::RecordingSink sink(next, 4);
  const auto sent = some_setpoints(6);
  const long before = test::allocation_count();
  for (const Setpoint& s : sent) sink.offer(s);
  EXPECT_EQ(test::allocation_count(), before);
  EXPECT_EQ(next.offered, 6u);
  EXPECT_EQ(sink.counters().offered, 6u);
  ASSERT_EQ(sink.recorded().size(), 4u);
  EXPECT_EQ(sink.not_kept(), 2u);
  EXPECT_FALSE(tools::first_setpoint_difference(sink.recorded(), std::span(sent).first(4)).has_value());
}

TEST(FrameLog, AppendsWithoutAllocatingAndCountsOverflow) {
  rt::FrameLog log(3);
  const long before = test::allocation_count();
  for (int i = 0; i < 5; ++i) {
    rt::FrameLogEntry e;
    e.trigger_sequence = i;
    log.append(e);
  }
  EXPECT_EQ(test::allocation_count(), before);
  ASSERT_EQ(log.entries().size(), 3u);
  EXPECT_EQ(log.entries()[2].trigger_sequence, 2);
  EXPECT_EQ(log.overflowed(), 2u);
}

// A run's record by hand: two cameras, triggers 7 (both used), 8 (camera 1 missing, then its
// frame late), 9 (camera 0 incomplete).
tools::LiveRunRecord hand_made_record() {
  tools::LiveRunRecord r;
  r.simulated_cell = true;
  r.epoch_ns = 5'000'000'000;
  auto entry = [](std::int64_t seq, int cam, rt::FrameUse use) {
    rt::FrameLogEntry e;
    e.trigger_sequence = seq;
    e.trigger_ns = 5'000'000'000 + seq * 10'000'000;
    e.camera = cam;
    e.use = use;
    if (use != rt::FrameUse::missing) {
      e.exposure_start_ns = e.trigger_ns + 15'000 + 20'000 * cam;
      e.exposure_ns = 1'000'000;
      e.window = {100 + 2 * cam, 50, 128, 128};
      e.time_shift_ns = seq == 9 ? 123 : 0;
    }
    return e;
  };
  r.frames = {entry(7, 0, rt::FrameUse::used),       entry(7, 1, rt::FrameUse::used),
              entry(8, 0, rt::FrameUse::used),       entry(8, 1, rt::FrameUse::missing),
              entry(8, 1, rt::FrameUse::late),       entry(9, 1, rt::FrameUse::used),
              entry(9, 0, rt::FrameUse::incomplete)};
  return r;
}

tools::RunConfig short_run() {
  tools::RunConfig config;
  config.duration_s = 1.0;
  return config;
}

TEST(LiveRunRecording, TheFrameLogBecomesTriggerAndFrameRows) {
  const tools::LiveRunRecord record = hand_made_record();
  const tools::LiveFrameUse use = tools::count_frame_use(record);
  EXPECT_EQ(use.triggers, 3u);
  EXPECT_EQ(use.used, 4u);
  EXPECT_EQ(use.incomplete, 1u);
  EXPECT_EQ(use.missing, 1u);
  EXPECT_EQ(use.late, 1u);

  auto rec = tools::recording_of_live_run(short_run(), record);
  ASSERT_TRUE(rec.has_value()) << rec.error().message;
  ASSERT_EQ(rec->triggers.size(), 3u);
  EXPECT_EQ(rec->triggers[1].seq, 8);
  EXPECT_EQ(rec->triggers[1].t_ns, 5'080'000'000);
  EXPECT_EQ(rec->exposure_ns, 1'000'000);
  ASSERT_EQ(rec->cameras.size(), 2u);
  ASSERT_EQ(rec->cameras[1].frames.size(), 3u);  // the late frame has no row
  EXPECT_EQ(rec->cameras[1].frames[1].status, FrameStatus::missing);
  const FrameRow& shifted = rec->cameras[1].frames[2];
  EXPECT_EQ(shifted.status, FrameStatus::ok);
  EXPECT_EQ(shifted.t_ns, 5'090'000'000 + 35'000 + 123);  // on the trigger source's time base
  EXPECT_EQ(shifted.roi_x, 102);
  EXPECT_EQ(shifted.width, 128);
  EXPECT_EQ(rec->cameras[0].frames[2].status, FrameStatus::incomplete);
}

TEST(LiveRunRecording, ALogNoRunWritesIsRefusedNamingWhere) {
  const tools::RunConfig config = short_run();
  auto expect_refused = [&](const tools::LiveRunRecord& r, const std::string& words) {
    const auto rec = tools::recording_of_live_run(config, r);
    ASSERT_FALSE(rec.has_value());
    EXPECT_NE(rec.error().message.find(words), std::string::npos) << rec.error().message;
  };
  tools::LiveRunRecord r = hand_made_record();
  r.frames.erase(r.frames.begin() + 1);
  expect_refused(r, "trigger 7 has no entry for camera 1");
  r = hand_made_record();
  r.frames.insert(r.frames.begin() + 1, r.frames[0]);
  expect_refused(r, "trigger 7, camera 0: twice");
  r = hand_made_record();
  std::swap(r.frames[0], r.frames[2]);
  std::swap(r.frames[1], r.frames[3]);
  expect_refused(r, "trigger 7, camera 0: out of order");
  r = hand_made_record();
  r.frames[5].exposure_ns = 2'000'000;
  expect_refused(r, "trigger 9, camera 1: exposure 2000000 ns");
  r = hand_made_record();
  r.frames_not_kept = 2;
  expect_refused(r, "2 frame-log entries");
  r = hand_made_record();
  r.simulated_cell = false;
  expect_refused(r, "cameras: sim");
}

}  // namespace
}  // namespace dartcatch
