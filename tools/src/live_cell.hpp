#pragma once
// The simulated stereo cell of `dartcatch run`, live: the scene's throws, the rig, a renderer,
// the hardware trigger line, two simulated cameras on it, the setpoint mailbox and the
// simulated robot's thread. Owns them all; the pipeline borrows the cameras and the sink.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/sim_camera.hpp"
#include "dartcatch/drivers/sim/sim_robot_thread.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"
#include "dartcatch/tools/can_robot_sim.hpp"  // live_cell_throws
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

class LiveSimCell {
 public:
  // Scene time 0 (the first trigger) is `start_margin_ns` after the cell is built — after the
  // slow part (painting the backgrounds), so the cameras never start behind their triggers.
  // With duration_s > 0 the cameras stop after the last trigger of that duration, and the
  // scene holds the throws that land within it.
  LiveSimCell(const RunConfig& config, std::int64_t start_margin_ns);

  std::vector<camera::Camera*> cameras();
  std::size_t camera_count() const { return cameras_.size(); }
  std::vector<CameraModel> camera_models() const;
  setpoint::InProcessSink& sink() { return sink_; }
  sim::SimRobotThread& robot() { return *robot_; }
  const std::vector<sim::Throw>& throws() const { return throws_; }
  std::int64_t epoch_ns() const { return epoch_ns_; }
  // Throws whose impact time lies before host time `now_ns`.
  int throws_landed_by(std::int64_t now_ns) const;
  camera::CameraCounters camera_counters() const;  // summed over the cameras
  // Camera frames whose trigger the sensors have finished with (delivered, dropped or lost),
  // summed over the cameras: what the accounting must add up to.
  std::uint64_t camera_frames_finished() const;
  // What the cell's own threads (sensors, robot) could not set up as configured (real-time
  // priority, CPUs), since the last call. They report when they start, so ask again later.
  std::vector<std::string> take_warnings();

 private:
  sim::SceneConfig scene_;
  sim::DartGeometry geometry_;
  std::vector<CameraCalibration> rig_;
  std::vector<sim::Throw> throws_;
  std::int64_t epoch_ns_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::TriggerClock> clock_;
  std::vector<std::unique_ptr<sim::SimulatedCamera>> cameras_;
  setpoint::InProcessSink sink_;
  std::unique_ptr<sim::SimRobotThread> robot_;
  std::mutex warnings_mutex_;  // the threads' start-up only
  std::vector<std::string> warnings_;

  void note_warnings(const rt::SetupOutcome& outcome);
};

}  // namespace dartcatch::tools
