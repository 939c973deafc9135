#pragma once
// A simulated stereo scene served by two in-process GigE Vision simulators on 127.0.0.1 and
// 127.0.0.2, inside a private network namespace the test process enters first (each ctest
// process gets its own, so port 3956 never collides). Plus a buffer pool standing in for the
// shm frame pool, and the expected pixels of any frame for bit-exact checks.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/aravis/aravis_camera.hpp"
#include "dartcatch/drivers/aravis/fake_gige_camera.hpp"
#include "dartcatch/drivers/aravis/private_network.hpp"
#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/drivers/sim/clock_timeline.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"

namespace dartcatch::test {

inline std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// The calling thread at SCHED_FIFO 80 while it lives (the pipeline's capture and detector
// threads are real-time in the cell): at normal priority on a loaded machine it would keep the
// camera's buffers too long. Not permitted: stays as it is.
class ConsumerPriority {
 public:
  ConsumerPriority() {
    pthread_getschedparam(pthread_self(), &policy_, &param_);
    sched_param rt{};
    rt.sched_priority = 80;
    changed_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt) == 0;
  }
  ~ConsumerPriority() {
    if (changed_) pthread_setschedparam(pthread_self(), policy_, &param_);
  }
  ConsumerPriority(const ConsumerPriority&) = delete;
  ConsumerPriority& operator=(const ConsumerPriority&) = delete;

 private:
  int policy_ = SCHED_OTHER;
  sched_param param_{};
  bool changed_ = false;
};

class PrivateNetwork : public ::testing::Environment {
 public:
  void SetUp() override {
    const auto entered = aravis::enter_private_network({"127.0.0.2"});
    ASSERT_TRUE(entered.has_value()) << entered.error().message;
  }
};

struct GigeTestCell {
  sim::SceneConfig scene;
  sim::DartGeometry geometry;
  std::vector<CameraCalibration> rig;
  std::vector<sim::Throw> throws;
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<sim::TriggerClock> clock;
  std::unique_ptr<sim::ClockTimeline> timeline;
  std::vector<std::unique_ptr<aravis::FakeGigeCamera>> fakes;

  explicit GigeTestCell(double fps = 100.0, int throws_wanted = 6) {
    scene.fps = fps;
    scene.throws = throws_wanted;
    scene.gap_between_throws_s = 0.2;
    scene.seed = 606;
    rig = sim::default_rig(scene);
    throws = sim::generate_throws(scene, geometry);
    renderer = std::make_unique<sim::Renderer>(scene, geometry, rig, throws);
    // The first trigger after the cameras are set up.
    clock = std::make_unique<sim::TriggerClock>(scene, mono_ns() + 1'500'000'000);
    timeline = std::make_unique<sim::ClockTimeline>(*clock);
    const char* addresses[2] = {"127.0.0.1", "127.0.0.2"};
    for (int c = 0; c < 2; ++c) {
      aravis::FakeGigeConfig f;
      f.address = addresses[c];
      f.serial = "DC" + std::to_string(c);
      f.camera = c;
      f.thread_priority = 85;  // the camera is hardware: host load must not make it miss triggers
      fakes.push_back(std::make_unique<aravis::FakeGigeCamera>(*renderer, throws, *clock, scene, f));
    }
  }

  void start_fakes() {
    for (auto& f : fakes) {
      auto started = f->start();
      ASSERT_TRUE(started.has_value()) << started.error().message;
    }
  }

  aravis::AravisCameraConfig camera_config(int c) const {
    aravis::AravisCameraConfig a;
    a.name = "cam" + std::to_string(c);
    a.id = c == 0 ? "127.0.0.1" : "127.0.0.2";
    a.width = scene.width;
    a.height = scene.height;
    a.exposure_us = static_cast<double>(scene.exposure_ns) / 1000.0;
    a.packet_size = 8000;
    // The cell's trigger line into each simulator's Line0, as in the robot cell; tests of the
    // driver's own Software trigger line set "Software".
    a.trigger_source = "Line0";
    a.timeline = timeline.get();
    a.clock = aravis::CameraClock::host_realtime;  // the simulator stamps frames with the host's wall clock
    a.max_buffers = 16;
    // Aravis's receive thread as in the cell (SCHED_FIFO, above the simulators' 85): starved
    // at normal priority it would close frames by frame-retention while their packets wait.
    a.stream_priority = 86;
    a.socket_buffer_bytes = 4 << 20;
    a.reconnect_interval_ns = 200'000'000;
    return a;
  }

  // What the simulated camera renders for this trigger and window.
  BayerImage expected(int camera, std::int64_t seq, const SensorWindow& w) const {
    const std::int64_t start = sim::exposure_start_ns(scene, camera, sim::TriggerEvent{seq, clock->trigger_ns(seq)});
    return renderer->render(camera, seq, clock->scene_ns(start), scene.exposure_ns, sim::Window{w.x, w.y, w.width, w.height},
                            throws);
  }
};

// Slots of one "pool": fixed memory the camera writes into, filled with a marker before each
// queueing so a frame that was not written shows.
struct TestPool {
  static constexpr std::uint8_t kMarker = 0xEE;
  std::size_t slot_bytes;
  std::vector<std::uint8_t> memory;
  explicit TestPool(std::size_t slots, std::size_t bytes) : slot_bytes(bytes), memory(slots * bytes) {}
  std::uint8_t* slot(std::uint32_t id) { return memory.data() + id * slot_bytes; }
  camera::FrameBuffer buffer(std::uint32_t id) {
    std::memset(slot(id), kMarker, slot_bytes);
    return camera::FrameBuffer{slot(id), slot_bytes, id};
  }
  std::size_t slots() const { return memory.size() / slot_bytes; }
};

}  // namespace dartcatch::test
