#pragma once
// A GigE Vision camera simulated in-process by Aravis (arv_gv_fake_camera: real GVCP/GVSP over
// UDP) that serves the simulated scene: each triggered frame is what the SimulatedCamera would
// render for that trigger (same sequence, same exposure, same window), so frames that cross
// the network bit-exact give the same detections as the simulator and its recordings. The
// frame's timestamp is its exposure start (on the camera's clock, wall time like the
// simulator's own), so the driver's time mapping is tested for real. docs/cameras.md.
//
// Triggers: Software (TriggerSoftware over GVCP: the frame is the trigger at or before the
// moment the simulator took it), or Line0, which Aravis's simulator lacks: here the cell's
// trigger clock is wired to it (a thread pulses at each trigger time) and each frame is the
// trigger that pulsed, whenever the simulator gets round to it (docs/cameras.md).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"

namespace dartcatch::aravis {

// One frame the simulator rendered: which trigger it took it for, where, and a hash of the
// pixels, so a test can check what crossed the network without rendering it again.
struct RenderedFrame {
  std::int64_t sequence = -1;
  int x = 0, y = 0, width = 0, height = 0;
  std::uint64_t pixel_hash = 0;
};

// FNV-1a over the bytes: what RenderedFrame::pixel_hash holds.
std::uint64_t pixel_hash(const std::uint8_t* data, std::size_t bytes);

struct FakeGigeConfig {
  std::string address = "127.0.0.1";  // an address of a local interface; port 3956 must be free
  std::string serial = "DC0";          // device id becomes "Aravis-Fake-<serial>"
  int camera = 0;                      // index into the renderer's rig
  double trigger_poll_hz = 1000.0;     // how often the simulator looks at its trigger register
  double lost_packet_ratio = 0.0;      // GVSP packets it drops on purpose (0..1)
  std::string genicam_xml;             // its GenICam description from this file ("": the built-in one)
  // SCHED_FIFO priority of the simulator's threads (its trigger line and Aravis's simulator
  // thread, which renders and sends): the simulated camera is hardware, and host load must
  // not make it miss triggers. 0: normal priority; not permitted: normal priority.
  int thread_priority = 0;
};

// What the simulator's Line0 input saw (the cell's trigger line wired to it).
struct FakeLineCounters {
  std::uint64_t pulses = 0;    // triggers on the line while the camera was acquiring on Line0
  std::uint64_t overlaps = 0;  // pulses that found 16 still waiting to be exposed: missed
};

class FakeGigeCamera {
 public:
  // `renderer`, `throws` and `clock` must outlive the camera.
  FakeGigeCamera(const sim::Renderer& renderer, const std::vector<sim::Throw>& throws, const sim::TriggerClock& clock,
                 const sim::SceneConfig& scene, const FakeGigeConfig& config);
  ~FakeGigeCamera();
  FakeGigeCamera(const FakeGigeCamera&) = delete;
  FakeGigeCamera& operator=(const FakeGigeCamera&) = delete;

  Result<void> start();  // on the network (again: a restarted camera)
  void stop();           // gone: no answers, no frames
  bool running() const;
  void set_lost_packet_ratio(double ratio);
  std::string device_id() const { return "Aravis-Fake-" + config_.serial; }
  const FakeGigeConfig& config() const { return config_; }
  std::uint64_t frames_rendered() const;
  FakeLineCounters line_counters() const;
  // The last frames rendered (up to 4096 back), newest last; for tests.
  std::vector<RenderedFrame> rendered_log() const;
  // The built-in GenICam description (to write a modified one for tests of missing features).
  static std::string builtin_genicam_xml();

  struct Impl;

 private:
  FakeGigeConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dartcatch::aravis
