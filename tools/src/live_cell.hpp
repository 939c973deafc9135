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
#include "dartcatch/drivers/sim/sim_trigger_source.hpp"
#include "dartcatch/drivers/trigger/trigger_event_log.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"
#include "dartcatch/drivers/sim/clock_timeline.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"
#include "dartcatch/drivers/trigger/replay_trigger_source.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"
#include "dartcatch/tools/can_robot_sim.hpp"  // live_cell_throws
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

// What `dartcatch run` needs of a cell: cameras for the pipeline, their models, the setpoint
// sink (the simulated robot) and the accounting. The simulated cell (below) and the GigE cell
// (live_gige_cell.hpp: Aravis cameras, real or simulated) are the two.
class LiveCell {
 public:
  virtual ~LiveCell() = default;
  virtual std::vector<camera::Camera*> cameras() = 0;
  virtual std::size_t camera_count() const = 0;
  virtual std::vector<CameraModel> camera_models() const = 0;
  virtual setpoint::InProcessSink& sink() = 0;
  virtual sim::SimRobotThread& robot() = 0;
  virtual const std::vector<sim::Throw>& throws() const = 0;
  virtual std::int64_t epoch_ns() const = 0;
  virtual int throws_landed_by(std::int64_t now_ns) const = 0;
  virtual camera::CameraCounters camera_counters() const = 0;
  virtual std::uint64_t camera_frames_finished() const = 0;
  virtual std::vector<std::string> take_warnings() = 0;
  // One line for `dartcatch run`'s start message.
  virtual std::string description() const = 0;
  // For recordings (`dartcatch record`): the cameras' calibrations, the host time of trigger
  // `seq` (-1: the host does not know the trigger line's times), the exposure.
  virtual std::vector<CameraCalibration> calibrations() const = 0;
  virtual std::int64_t trigger_ns(std::int64_t seq) const = 0;
  virtual std::int64_t exposure_ns() const = 0;
  // The cameras' own counters in words, for the end of the run (empty: nothing beyond the summary).
  virtual std::vector<std::string> camera_report() const { return {}; }
  // The trigger line's source, the settings it runs with, and the log of its events that the
  // cameras number frames by and the pipeline matches frames against; the run starts the source
  // and drains it into the log (docs/trigger.md). Null: the host has no source of its own.
  virtual trigger::TriggerSource* trigger_source() { return nullptr; }
  virtual trigger::TriggerEventLog* trigger_log() { return nullptr; }
  virtual trigger::TriggerSettings trigger_settings() const { return {}; }
  // Triggers the cameras will expose on (a finite run on the simulated cell); -1: not known.
  virtual std::int64_t planned_triggers() const { return -1; }
};

// Recent trigger events a cell's log keeps: 4 s at 250 Hz, far beyond the pairing wait.
inline constexpr std::size_t kTriggerLogCapacity = 1024;

// The throws a run of this configuration gets (sim.throws, or as many as its duration holds).
int throws_for_run(const RunConfig& config);

// The simulated cell's scene for a run of `config`: its configuration (with the run's number of
// throws), the rig and the throws. The live cell renders it; the offline replay of a live run
// (live_replay.cpp) renders it again, with the same renderer.
struct SimCellScene {
  sim::SceneConfig scene;
  std::vector<CameraCalibration> rig;
  std::vector<sim::Throw> throws;
};
SimCellScene sim_cell_scene(const RunConfig& config);
camera::CameraCounters sum_counters(const std::vector<camera::Camera*>& cameras);

// A cell from the configuration's `cameras` key: "sim" or "aravis"/"aravis-fake".
Result<std::unique_ptr<LiveCell>> make_live_cell(const RunConfig& config, std::int64_t start_margin_ns);

class LiveSimCell final : public LiveCell {
 public:
  // Scene time 0 (the first trigger) is `start_margin_ns` after the cell is built — after the
  // slow part (painting the backgrounds), so the cameras never start behind their triggers.
  // With duration_s > 0 the cameras stop after the last trigger of that duration, and the
  // scene holds the throws that land within it.
  // With `replay_log` (sim.trigger_log, read) the cameras expose at the log's times and the
  // trigger source replays its events.
  LiveSimCell(const RunConfig& config, std::int64_t start_margin_ns, std::vector<trigger::TriggerEvent> replay_log = {});

  std::vector<camera::Camera*> cameras() override;
  std::size_t camera_count() const override { return cameras_.size(); }
  std::vector<CameraModel> camera_models() const override;
  setpoint::InProcessSink& sink() override { return sink_; }
  sim::SimRobotThread& robot() override { return *robot_; }
  const std::vector<sim::Throw>& throws() const override { return throws_; }
  std::int64_t epoch_ns() const override { return epoch_ns_; }
  // Throws whose impact time lies before host time `now_ns`.
  int throws_landed_by(std::int64_t now_ns) const override;
  camera::CameraCounters camera_counters() const override;  // summed over the cameras
  // Camera frames whose trigger the sensors have finished with (delivered, dropped or lost),
  // summed over the cameras: what the accounting must add up to.
  std::uint64_t camera_frames_finished() const override;
  // What the cell's own threads (sensors, robot) could not set up as configured (real-time
  // priority, CPUs), since the last call. They report when they start, so ask again later.
  std::vector<std::string> take_warnings() override;
  std::string description() const override;
  std::vector<CameraCalibration> calibrations() const override { return rig_; }
  std::int64_t trigger_ns(std::int64_t seq) const override { return timeline().trigger_ns(seq); }
  std::int64_t exposure_ns() const override { return scene_.exposure_ns; }
  trigger::TriggerSource* trigger_source() override { return trigger_source_.get(); }
  trigger::TriggerEventLog* trigger_log() override { return trigger_log_.get(); }
  trigger::TriggerSettings trigger_settings() const override;
  std::int64_t planned_triggers() const override { return last_sequence_ >= 0 ? last_sequence_ + 1 : -1; }

 private:
  sim::SceneConfig scene_;
  sim::DartGeometry geometry_;
  std::vector<CameraCalibration> rig_;
  std::vector<sim::Throw> throws_;
  std::int64_t epoch_ns_;
  std::int64_t last_sequence_ = -1;  // the cameras' last trigger (-1: until stopped)
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::TriggerClock> clock_;
  std::vector<std::unique_ptr<sim::SimulatedCamera>> cameras_;
  std::unique_ptr<sim::ClockTimeline> clock_timeline_;
  std::unique_ptr<trigger::ReplayTimeline> replay_timeline_;  // sim.trigger_log: replaces the clock
  std::unique_ptr<trigger::TriggerSource> trigger_source_;  // the clock's pulses (or the log's) as events
  const camera::TriggerTimeline& timeline() const {
    return replay_timeline_ ? static_cast<const camera::TriggerTimeline&>(*replay_timeline_) : *clock_timeline_;
  }
  std::unique_ptr<trigger::TriggerEventLog> trigger_log_;
  setpoint::InProcessSink sink_;
  std::unique_ptr<sim::SimRobotThread> robot_;
  std::mutex warnings_mutex_;  // the threads' start-up only
  std::vector<std::string> warnings_;

  void note_warnings(const rt::SetupOutcome& outcome);
};

}  // namespace dartcatch::tools
