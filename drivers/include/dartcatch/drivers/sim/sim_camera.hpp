#pragma once
// A simulated camera with real-time behaviour: a "sensor" thread of its own (standing in for the
// camera's hardware) waits for each trigger of a trigger timeline with absolute-time sleeps,
// exposes, renders the scene's current window straight into the next queued buffer (partial
// readout: only the window's pixels are produced), and delivers it when the transfer over the
// simulated link would have finished. Fault injection: dropped, incomplete and late frames.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "dartcatch/drivers/camera/camera.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/drivers/camera/trigger_timeline.hpp"
#include "dartcatch/drivers/sim/clock_timeline.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"

namespace dartcatch::sim {

struct SimCameraConfig {
  int camera = 0;                   // index into the renderer's rig
  std::uint32_t queue_capacity = 16;   // buffers the camera can hold
  double link_bits_per_s = 1e9;     // transfer time = bytes * 8 / rate after exposure end
  std::int64_t first_sequence = 0;  // first trigger it exposes on
  std::int64_t last_sequence = -1;  // last one (-1: until stop())
  // Faults, per frame, deterministic from the scene seed, camera and sequence.
  double drop_probability = 0.0;        // never delivered (counted as sensor_drops)
  double incomplete_probability = 0.0;  // delivered with FrameStatus::incomplete
  double late_probability = 0.0;        // delivered late_ns after it would have been
  std::int64_t late_ns = 20'000'000;
  // Runs first on the sensor thread (e.g. to give it a real-time priority: it stands in for
  // the camera's hardware, which nothing on the host can delay).
  std::function<void()> on_sensor_thread_start;
};

class SimulatedCamera final : public camera::Camera {
 public:
  // Exposes on the triggers of `triggers` (the simulated line's TriggerClock, or a replayed
  // trigger log: trigger::ReplayTimeline); scene time 0 is host time `epoch_ns`. `renderer`,
  // `throws` and `triggers` must outlive the camera; several cameras may share them (rendering
  // is const and thread-safe).
  SimulatedCamera(const Renderer& renderer, const std::vector<Throw>& throws, const camera::TriggerTimeline& triggers,
                  std::int64_t epoch_ns, const SceneConfig& scene, const SimCameraConfig& config);
  // On the pulses of the cell's trigger clock (which must outlive the camera).
  SimulatedCamera(const Renderer& renderer, const std::vector<Throw>& throws, const TriggerClock& clock,
                  const SceneConfig& scene, const SimCameraConfig& config);
  ~SimulatedCamera() override;

  const camera::CameraInfo& info() const override;
  Result<void> start() override;
  void stop() override;
  void set_frame_handler(camera::FrameHandler* handler) override;
  bool queue_buffer(const camera::FrameBuffer& buffer) override;
  std::optional<camera::CapturedFrame> wait_frame(std::int64_t timeout_ns) override;
  std::optional<camera::FrameBuffer> take_back_buffer() override;
  bool request_window(const SensorWindow& window) override;
  camera::CameraCounters counters() const override;

  // The sequence of the last trigger the sensor has finished with (delivered, dropped or lost),
  // -1 before the first: lets a caller know when a finite run is over.
  std::int64_t last_sequence_done() const;

 private:
  struct State;  // queues, counters, the sensor thread (sim_camera.cpp)
  std::unique_ptr<ClockTimeline> own_timeline_;  // the clock as a timeline, for the second constructor
  std::unique_ptr<State> state_;
};

}  // namespace dartcatch::sim
