// The live simulated camera: trigger timing, partial readout bit for bit against the renderer,
// window requests, buffer underruns, fault injection, stop() and the hot path's allocations.
// Real time is involved: short runs at 200 fps, and no assertion on timings beyond causality.
#include <gtest/gtest.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <set>
#include <thread>

#include "allocation_counter.hpp"
#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/sim_camera.hpp"

namespace dartcatch::sim {
namespace {

using camera::CapturedFrame;
using camera::FrameBuffer;
using camera::FrameStatus;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

constexpr std::uint8_t kSentinel = 0xA5;

// A small sensor keeps the renders cheap; the triggers fall into the first throw's flight so the
// dart is in the frames.
struct Rig {
  SceneConfig scene;
  std::vector<Throw> throws;
  Renderer renderer;

  static SceneConfig make_scene() {
    SceneConfig s;
    s.seed = 42;
    s.fps = 200.0;
    s.throws = 1;
    s.width = 320;
    s.height = 240;
    return s;
  }
  Rig() : Rig(make_scene()) {}
  explicit Rig(const SceneConfig& s)
      : scene(s), throws(generate_throws(s, DartGeometry{})), renderer(s, DartGeometry{}, default_rig(s), throws) {}

  // Trigger 0 a little after now, at scene time 60 ms into the first flight.
  TriggerClock clock(std::int64_t delay_ns = 30'000'000) const {
    const std::int64_t first_scene = throws.front().release_ns + 60'000'000;
    return TriggerClock(scene, now_ns() + delay_ns - first_scene, first_scene);
  }
};

struct Pool {
  std::vector<std::vector<std::uint8_t>> memory;
  Pool(std::size_t count, std::size_t bytes) : memory(count, std::vector<std::uint8_t>(bytes, kSentinel)) {}
  FrameBuffer buffer(std::uint32_t id) { return {memory[id].data(), memory[id].size(), id}; }
};

struct Received {
  CapturedFrame frame;
  std::vector<std::uint8_t> pixels;  // the whole buffer, sentinel tail included
  std::int64_t returned_ns = 0;      // when wait_frame handed it over
};

// Queues the whole pool, starts, collects until the finite run is over, re-queuing every buffer
// (refilled with the sentinel) as a capture thread would. A loaded machine can starve the test
// thread for 100+ ms (seen), so the runs that expect every frame get a buffer per frame:
// finite_run() and a pool of frames_in(cfg).
std::vector<Received> run(SimulatedCamera& cam, Pool& pool, std::int64_t last_sequence,
                          const std::function<void(const Received&)>& on_frame = {}) {
  for (std::uint32_t i = 0; i < pool.memory.size(); ++i) EXPECT_TRUE(cam.queue_buffer(pool.buffer(i)));
  EXPECT_TRUE(cam.start().has_value());
  std::vector<Received> got;
  const std::int64_t give_up = now_ns() + 20'000'000'000;
  while (now_ns() < give_up) {
    const auto frame = cam.wait_frame(200'000'000);
    if (!frame) {
      if (cam.last_sequence_done() >= last_sequence) break;
      continue;
    }
    Received r{*frame, pool.memory[frame->buffer_id], now_ns()};
    std::fill(pool.memory[frame->buffer_id].begin(), pool.memory[frame->buffer_id].end(), kSentinel);
    EXPECT_TRUE(cam.queue_buffer(pool.buffer(frame->buffer_id)));
    if (on_frame) on_frame(r);
    got.push_back(std::move(r));
  }
  cam.stop();
  EXPECT_EQ(cam.last_sequence_done(), last_sequence);
  std::int64_t longest_gap = 0;
  for (std::size_t i = 1; i < got.size(); ++i)
    longest_gap = std::max(longest_gap, got[i].returned_ns - got[i - 1].returned_ns);
  EXPECT_EQ(cam.counters().underruns, 0u) << "the test thread did not re-queue buffers in time; longest gap "
                                           << longest_gap / 1000 << " us";
  return got;
}

BayerImage expected_pixels(const Rig& rig, const TriggerClock& clock, int camera, const CapturedFrame& f) {
  return rig.renderer.render(camera, f.trigger_sequence, clock.scene_ns(f.exposure_start_ns), f.exposure_ns,
                             Window{f.window.x, f.window.y, f.window.width, f.window.height}, rig.throws);
}

bool window_pixels_equal(const Received& r, const BayerImage& want) {
  return r.frame.bytes == want.pixels.size() &&
         std::equal(want.pixels.begin(), want.pixels.end(), r.pixels.begin());
}

bool tail_untouched(const Received& r) {
  return std::all_of(r.pixels.begin() + r.frame.bytes, r.pixels.end(), [](std::uint8_t v) { return v == kSentinel; });
}

const Rig& rig() {
  static const Rig instance;
  return instance;
}

const std::size_t kFullBytes = 320 * 240;

SimCameraConfig finite_run(std::int64_t last_sequence) {
  SimCameraConfig cfg;
  cfg.last_sequence = last_sequence;
  cfg.queue_capacity = 64;
  return cfg;
}
std::size_t frames_in(const SimCameraConfig& cfg) { return static_cast<std::size_t>(cfg.last_sequence + 1); }

TEST(SimCamera, DeliversEveryTriggerWithItsTimestampsAndTheRenderersPixels) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(39);
  cfg.camera = 1;
  cfg.link_bits_per_s = 1e9;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  EXPECT_EQ(cam.info().name, "sim1");
  EXPECT_EQ(cam.info().sensor_width, 320);
  EXPECT_EQ(cam.info().sensor_height, 240);
  Pool pool(frames_in(cfg), kFullBytes);
  const std::vector<Received> got = run(cam, pool, cfg.last_sequence);

  ASSERT_EQ(got.size(), 40u);
  int frames_with_dart = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const CapturedFrame& f = got[i].frame;
    SCOPED_TRACE(i);
    EXPECT_EQ(f.trigger_sequence, static_cast<std::int64_t>(i));
    EXPECT_EQ(f.trigger_ns, clock.trigger_ns(f.trigger_sequence));
    EXPECT_EQ(f.exposure_start_ns, exposure_start_ns(r.scene, 1, TriggerEvent{f.trigger_sequence, f.trigger_ns}));
    EXPECT_GT(f.exposure_start_ns, f.trigger_ns);
    EXPECT_EQ(f.exposure_ns, r.scene.exposure_ns);
    const std::int64_t transfer_ns = static_cast<std::int64_t>(kFullBytes) * 8;  // 1 Gbit/s: 8 ns a byte
    EXPECT_GE(f.complete_ns, f.exposure_start_ns + f.exposure_ns + transfer_ns);
    EXPECT_GE(got[i].returned_ns, f.complete_ns);  // never handed over before it was complete
    EXPECT_EQ(f.status, FrameStatus::complete);
    EXPECT_EQ(f.window, (SensorWindow{0, 0, 320, 240}));
    EXPECT_EQ(f.bytes, kFullBytes);
    const BayerImage want = expected_pixels(r, clock, 1, f);
    EXPECT_TRUE(window_pixels_equal(got[i], want));
    const BayerImage background =
        r.renderer.render(1, f.trigger_sequence, clock.scene_ns(f.exposure_start_ns), f.exposure_ns,
                          Window{0, 0, 320, 240}, {});
    if (background.pixels != want.pixels) ++frames_with_dart;
  }
  EXPECT_GT(frames_with_dart, 20);  // the frames are timed into the flight, not just background
  const auto c = cam.counters();
  EXPECT_EQ(c.frames, 40u);
  EXPECT_EQ(c.underruns, 0u);
  EXPECT_EQ(c.sensor_drops, 0u);
  EXPECT_EQ(c.incomplete, 0u);
  EXPECT_EQ(c.window_changes, 0u);
}

// With a frame handler the camera hands each frame over on its own (sensor) thread, at once,
// and wait_frame has nothing: the pipeline publishes from there without a thread hand-off.
TEST(SimCamera, AFrameHandlerGetsEveryFrameOnTheSensorThreadInsteadOfWaitFrame) {
  struct Recorder final : camera::FrameHandler {
    std::vector<CapturedFrame> frames;  // capacity reserved: no allocation on the sensor thread
    std::vector<std::vector<std::uint8_t>> pixels;
    std::vector<std::thread::id> threads;
    std::vector<std::int64_t> handed_ns;
    Pool* pool = nullptr;
    void on_frame(const CapturedFrame& f) noexcept override {
      frames.push_back(f);
      handed_ns.push_back(now_ns());
      threads.push_back(std::this_thread::get_id());
      pixels.push_back(pool->memory[f.buffer_id]);
    }
  };
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(29);
  std::thread::id started_on;
  cfg.on_sensor_thread_start = [&started_on] { started_on = std::this_thread::get_id(); };
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(frames_in(cfg), kFullBytes);
  Recorder recorder;
  recorder.pool = &pool;
  recorder.frames.reserve(64);
  recorder.pixels.reserve(64);
  recorder.threads.reserve(64);
  recorder.handed_ns.reserve(64);
  cam.set_frame_handler(&recorder);
  for (std::uint32_t i = 0; i < pool.memory.size(); ++i) ASSERT_TRUE(cam.queue_buffer(pool.buffer(i)));
  ASSERT_TRUE(cam.start().has_value());
  const std::int64_t give_up = now_ns() + 20'000'000'000;
  while (cam.last_sequence_done() < cfg.last_sequence && now_ns() < give_up) {
    EXPECT_FALSE(cam.wait_frame(20'000'000).has_value()) << "frames go to the handler only";
  }
  cam.stop();
  ASSERT_EQ(recorder.frames.size(), 30u);
  EXPECT_EQ(cam.counters().frames, 30u);
  for (std::size_t i = 0; i < recorder.frames.size(); ++i) {
    SCOPED_TRACE(i);
    const CapturedFrame& f = recorder.frames[i];
    EXPECT_EQ(f.trigger_sequence, static_cast<std::int64_t>(i));
    EXPECT_EQ(recorder.threads[i], started_on) << "handed over on the sensor thread";
    EXPECT_NE(recorder.threads[i], std::this_thread::get_id());
    EXPECT_GE(recorder.handed_ns[i], f.complete_ns) << "never before it is complete";
    const BayerImage want = expected_pixels(r, clock, 0, f);
    EXPECT_TRUE(std::equal(want.pixels.begin(), want.pixels.end(), recorder.pixels[i].begin()));
  }
}

TEST(SimCamera, PartialReadoutRendersOnlyTheRequestedWindowAndRequestsApplyLater) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(59);  // 55 frames after the request: slack for a starved test thread
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  // Odd offsets round down to even, growing the window so it still covers the request.
  ASSERT_TRUE(cam.request_window(SensorWindow{37, 51, 128, 128}));
  const SensorWindow first{36, 50, 129, 129};
  const SensorWindow clipped{250, 180, 70, 60};  // 128x128 at (250,180) clipped to 320x240
  std::int64_t requested_after = -1;
  Pool pool(frames_in(cfg), kFullBytes);
  const std::vector<Received> got = run(cam, pool, cfg.last_sequence, [&](const Received& rec) {
    if (rec.frame.trigger_sequence == 4) {
      EXPECT_TRUE(cam.request_window(SensorWindow{250, 180, 128, 128}));
      requested_after = now_ns();  // taken after the request: a bound however the thread is preempted
    }
  });
  ASSERT_EQ(got.size(), 60u);
  std::int64_t first_clipped = -1;
  for (const Received& rec : got) {
    const CapturedFrame& f = rec.frame;
    SCOPED_TRACE(f.trigger_sequence);
    if (f.trigger_sequence <= 4) {
      EXPECT_EQ(f.window, first);
    } else if (f.window == clipped) {
      if (first_clipped < 0) first_clipped = f.trigger_sequence;
    } else {
      // Still the old window: only an exposure that began before the request may read it.
      EXPECT_EQ(f.window, first);
      EXPECT_LT(first_clipped, 0);  // once applied, it stays
      EXPECT_LT(f.exposure_start_ns, requested_after);
    }
    EXPECT_EQ(f.bytes, static_cast<std::uint32_t>(f.window.width * f.window.height));
    EXPECT_TRUE(window_pixels_equal(rec, expected_pixels(r, clock, 0, f)));
    EXPECT_TRUE(tail_untouched(rec));  // no byte past the window was produced
  }
  EXPECT_GT(first_clipped, 4);
  EXPECT_EQ(cam.counters().window_changes, 2u);

  // The same window inside a full-frame render: partial readout is not a different picture.
  const CapturedFrame& last = got.back().frame;
  const BayerImage full = r.renderer.render(0, last.trigger_sequence, clock.scene_ns(last.exposure_start_ns),
                                            last.exposure_ns, Window{0, 0, 320, 240}, r.throws);
  for (int y = 0; y < clipped.height; ++y)
    for (int x = 0; x < clipped.width; ++x)
      ASSERT_EQ(got.back().pixels[static_cast<std::size_t>(y * clipped.width + x)],
                full.at(clipped.x + x, clipped.y + y));
}

TEST(SimCamera, EmptyOrOffSensorRequestsMeanTheFullFrame) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(3);
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  ASSERT_TRUE(cam.request_window(SensorWindow{400, 10, 64, 64}));  // wholly right of the sensor
  Pool pool(frames_in(cfg), kFullBytes);
  const std::vector<Received> got = run(cam, pool, cfg.last_sequence);
  ASSERT_EQ(got.size(), 4u);
  for (const Received& rec : got) EXPECT_EQ(rec.frame.window, (SensorWindow{0, 0, 320, 240}));
}

TEST(SimCamera, UnderrunsAreCountedAndBuffersComeBackAfterStop) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(9);
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  // Two buffers too small for a full frame: taken, rejected, the frames lost.
  std::vector<std::uint8_t> small(1000);
  ASSERT_TRUE(cam.queue_buffer({small.data(), small.size(), 7}));
  ASSERT_TRUE(cam.queue_buffer({small.data(), small.size(), 8}));
  ASSERT_TRUE(cam.start().has_value());
  EXPECT_FALSE(cam.take_back_buffer().has_value());  // not while the sensor runs
  const std::int64_t give_up = now_ns() + 20'000'000'000;
  while (cam.last_sequence_done() < 9 && now_ns() < give_up) EXPECT_FALSE(cam.wait_frame(50'000'000).has_value());
  cam.stop();
  const auto c = cam.counters();
  EXPECT_EQ(c.underruns, 10u);
  EXPECT_EQ(c.frames, 0u);
  std::set<std::uint32_t> back;
  while (auto b = cam.take_back_buffer()) back.insert(b->id);
  EXPECT_EQ(back, (std::set<std::uint32_t>{7, 8}));
}

TEST(SimCamera, QueueRefusesBeyondItsCapacity) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg;
  cfg.queue_capacity = 3;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(4, 16);
  EXPECT_TRUE(cam.queue_buffer(pool.buffer(0)));
  EXPECT_TRUE(cam.queue_buffer(pool.buffer(1)));
  EXPECT_TRUE(cam.queue_buffer(pool.buffer(2)));
  EXPECT_FALSE(cam.queue_buffer(pool.buffer(3)));
  EXPECT_EQ(cam.take_back_buffer()->id, 0u);
}

TEST(SimCamera, StopDuringALongSleepIsPromptAndReturnsEveryQueuedBuffer) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock(30'000'000'000);  // first trigger 30 s away
  SimCameraConfig cfg;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(5, kFullBytes);
  for (std::uint32_t i = 0; i < 5; ++i) ASSERT_TRUE(cam.queue_buffer(pool.buffer(i)));
  ASSERT_TRUE(cam.start().has_value());
  EXPECT_FALSE(cam.start().has_value());  // once only
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(cam.last_sequence_done(), -1);
  const std::int64_t before = now_ns();
  cam.stop();
  EXPECT_LT(now_ns() - before, 5'000'000'000);  // far sooner than the 30 s sleep
  cam.stop();                                   // idempotent
  std::set<std::uint32_t> back;
  while (auto b = cam.take_back_buffer()) back.insert(b->id);
  EXPECT_EQ(back.size(), 5u);
  EXPECT_FALSE(cam.wait_frame(10'000'000'000).has_value());  // stopped: at once, not after 10 s
}

TEST(SimCamera, DropsWithProbabilityOneNeverDeliver) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(9);
  cfg.drop_probability = 1.0;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(frames_in(cfg), kFullBytes);
  EXPECT_TRUE(run(cam, pool, cfg.last_sequence).empty());
  const auto c = cam.counters();
  EXPECT_EQ(c.sensor_drops, 10u);
  EXPECT_EQ(c.frames, 0u);
  EXPECT_EQ(c.underruns, 0u);  // a dropped frame takes no buffer
}

TEST(SimCamera, IncompleteFramesLoseTheirLastRows) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(9);
  cfg.incomplete_probability = 1.0;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(frames_in(cfg), kFullBytes);
  const std::vector<Received> got = run(cam, pool, cfg.last_sequence);
  ASSERT_EQ(got.size(), 10u);
  std::set<int> cut_rows;
  for (const Received& rec : got) {
    const CapturedFrame& f = rec.frame;
    SCOPED_TRACE(f.trigger_sequence);
    EXPECT_EQ(f.status, FrameStatus::incomplete);
    const BayerImage want = expected_pixels(r, clock, 0, f);
    // The buffer is the render up to some row, then zeros to its end.
    int cut = want.height;
    while (cut > 0 && std::all_of(rec.pixels.begin() + (cut - 1) * want.width, rec.pixels.begin() + cut * want.width,
                                  [](std::uint8_t v) { return v == 0; }))
      --cut;
    EXPECT_LT(cut, want.height);
    EXPECT_TRUE(std::equal(want.pixels.begin(), want.pixels.begin() + cut * want.width, rec.pixels.begin()));
    cut_rows.insert(cut);
  }
  EXPECT_GT(cut_rows.size(), 5u);  // the cut row is drawn per frame
  EXPECT_EQ(cam.counters().incomplete, 10u);
  EXPECT_EQ(cam.counters().frames, 10u);
}

TEST(SimCamera, LateFramesArriveLateNsAfterTheirTransfer) {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(9);
  cfg.late_probability = 1.0;
  cfg.late_ns = 20'000'000;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(frames_in(cfg), kFullBytes);
  const std::vector<Received> got = run(cam, pool, cfg.last_sequence);
  ASSERT_EQ(got.size(), 10u);
  for (const Received& rec : got) {
    const CapturedFrame& f = rec.frame;
    EXPECT_GE(f.complete_ns, f.exposure_start_ns + f.exposure_ns + cfg.late_ns);
    EXPECT_GE(rec.returned_ns, f.complete_ns);
    EXPECT_EQ(f.status, FrameStatus::complete);
  }
}

struct FaultRun {
  std::vector<std::int64_t> delivered, incomplete;
  bool out_of_order = false;
  camera::CameraCounters counters;
};

FaultRun run_mixed_faults() {
  const Rig& r = rig();
  const TriggerClock clock = r.clock();
  SimCameraConfig cfg = finite_run(59);
  cfg.drop_probability = 0.2;
  cfg.incomplete_probability = 0.2;
  cfg.late_probability = 0.2;
  cfg.late_ns = 20'000'000;
  SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
  Pool pool(frames_in(cfg), kFullBytes);
  FaultRun out;
  std::int64_t highest = -1;
  for (const Received& rec : run(cam, pool, cfg.last_sequence)) {
    out.delivered.push_back(rec.frame.trigger_sequence);
    if (rec.frame.status == FrameStatus::incomplete) out.incomplete.push_back(rec.frame.trigger_sequence);
    if (rec.frame.trigger_sequence < highest) out.out_of_order = true;
    highest = std::max(highest, rec.frame.trigger_sequence);
  }
  std::sort(out.delivered.begin(), out.delivered.end());
  std::sort(out.incomplete.begin(), out.incomplete.end());
  out.counters = cam.counters();
  return out;
}

TEST(SimCamera, MixedFaultsAreDeterministicAndCounted) {
  const FaultRun a = run_mixed_faults();
  const FaultRun b = run_mixed_faults();
  EXPECT_EQ(a.delivered, b.delivered);
  EXPECT_EQ(a.incomplete, b.incomplete);
  EXPECT_EQ(a.counters.frames + a.counters.sensor_drops, 60u);
  EXPECT_EQ(a.counters.frames, a.delivered.size());
  EXPECT_EQ(a.counters.incomplete, a.incomplete.size());
  EXPECT_EQ(a.counters.underruns, 0u);
  EXPECT_GT(a.counters.sensor_drops, 0u);
  EXPECT_GT(a.incomplete.size(), 0u);
  EXPECT_LT(a.incomplete.size(), a.delivered.size());
  EXPECT_TRUE(a.out_of_order);  // a late frame arrives after later triggers' frames
  EXPECT_EQ(std::set<std::int64_t>(a.delivered.begin(), a.delivered.end()).size(), a.delivered.size());
}

TEST(SimCamera, HotPathCallsDoNotAllocate) {
  const Rig& r = rig();
  {
    // The sensor sleeps (first trigger 30 s away), so every allocation counted is the caller's.
    const TriggerClock clock = r.clock(30'000'000'000);
    SimCameraConfig cfg;
    SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
    Pool pool(8, kFullBytes);
    ASSERT_TRUE(cam.start().has_value());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const long before = test::allocation_count();
    for (std::uint32_t i = 0; i < 8; ++i) EXPECT_TRUE(cam.queue_buffer(pool.buffer(i)));
    for (int i = 0; i < 50; ++i) {
      EXPECT_TRUE(cam.request_window(SensorWindow{2 * i, 2 * i, 64, 64}));
      EXPECT_FALSE(cam.wait_frame(i % 2 == 0 ? 0 : 1'000'000).has_value());
      EXPECT_EQ(cam.counters().frames, 0u);
      EXPECT_EQ(cam.last_sequence_done(), -1);
    }
    EXPECT_EQ(test::allocation_count(), before);
    cam.stop();
  }
  {
    // Frames handed over by wait_frame, counted once the finite run's sensor has finished.
    const TriggerClock clock = r.clock();
    SimCameraConfig cfg = finite_run(4);
    SimulatedCamera cam(r.renderer, r.throws, clock, r.scene, cfg);
    Pool pool(8, kFullBytes);
    for (std::uint32_t i = 0; i < 8; ++i) ASSERT_TRUE(cam.queue_buffer(pool.buffer(i)));
    ASSERT_TRUE(cam.start().has_value());
    const std::int64_t give_up = now_ns() + 20'000'000'000;
    while (cam.last_sequence_done() < 4 && now_ns() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const long before = test::allocation_count();
    int frames = 0;
    while (auto f = cam.wait_frame(1'000'000)) {
      ++frames;
      EXPECT_TRUE(cam.queue_buffer(pool.buffer(f->buffer_id)));
    }
    EXPECT_EQ(test::allocation_count(), before);
    EXPECT_EQ(frames, 5);
    cam.stop();
  }
}

}  // namespace
}  // namespace dartcatch::sim
