#pragma once
// The GigE cell of `dartcatch run`: the pipeline's cameras are Aravis cameras (real ones named
// by aravis.camera0/camera1, or, with `cameras: aravis-fake`, two simulated GigE cameras on
// 127.0.0.1 and 127.0.0.2 in a private network namespace, serving the simulated scene through
// real GVCP/GVSP). The simulated scene, its trigger clock and the simulated robot (the sink)
// are as in the simulated cell. docs/cameras.md, "dartcatch run on GigE cameras".
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dartcatch/drivers/aravis/aravis_camera.hpp"
#include "dartcatch/drivers/aravis/fake_gige_camera.hpp"
#include "dartcatch/drivers/sim/clock_timeline.hpp"
#include "live_cell.hpp"

namespace dartcatch::tools {

class LiveGigeCell final : public LiveCell {
 public:
  // Opens (and for aravis-fake first starts) the cameras: set-up, blocks on the network. A
  // camera that cannot be opened or configured is an error naming it and the feature.
  static Result<std::unique_ptr<LiveGigeCell>> create(const RunConfig& config, std::int64_t start_margin_ns);
  ~LiveGigeCell() override;

  std::vector<camera::Camera*> cameras() override;
  std::size_t camera_count() const override { return cameras_.size(); }
  std::vector<CameraModel> camera_models() const override;
  setpoint::InProcessSink& sink() override { return sink_; }
  sim::SimRobotThread& robot() override { return *robot_; }
  const std::vector<sim::Throw>& throws() const override { return throws_; }
  std::int64_t epoch_ns() const override { return epoch_ns_; }
  int throws_landed_by(std::int64_t now_ns) const override;
  camera::CameraCounters camera_counters() const override;
  // aravis-fake: the pulses the trigger line gave each camera while it was acquiring; real
  // cameras: the last trigger each camera is done with, + 1.
  std::uint64_t camera_frames_finished() const override;
  std::vector<std::string> take_warnings() override;
  std::string description() const override;
  std::vector<std::string> camera_report() const override;
  std::vector<CameraCalibration> calibrations() const override { return rig_; }
  // aravis-fake and Software triggers: the trigger clock's; a real camera's hardware line: -1.
  std::int64_t trigger_ns(std::int64_t seq) const override;
  std::int64_t exposure_ns() const override { return exposure_ns_; }
  // With trigger.source gpio or usb: the hardware source and the log its events go into.
  trigger::TriggerSource* trigger_source() override { return hardware_trigger_.get(); }
  trigger::TriggerEventLog* trigger_log() override { return hardware_trigger_ ? hardware_log_.get() : nullptr; }
  trigger::TriggerSettings trigger_settings() const override { return hardware_settings_; }

 private:
  LiveGigeCell() = default;
  void say(const std::string& what);

  bool fake_ = false;
  std::string trigger_source_;
  std::vector<std::string> ids_;
  bool timeline_known_ = false;
  std::int64_t exposure_ns_ = 0;
  sim::SceneConfig scene_;
  sim::DartGeometry geometry_;
  std::vector<CameraCalibration> rig_;
  std::vector<sim::Throw> throws_;
  std::int64_t epoch_ns_ = 0;
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::TriggerClock> clock_;
  std::unique_ptr<sim::ClockTimeline> timeline_;
  // Declared before the cameras: they read the log until they are gone.
  std::unique_ptr<trigger::TriggerSource> hardware_trigger_;
  std::unique_ptr<trigger::TriggerEventLog> hardware_log_;
  trigger::TriggerSettings hardware_settings_;
  // Declared before the cameras: destroyed after them, so a camera never loses its simulator
  // while it shuts down.
  std::vector<std::unique_ptr<aravis::FakeGigeCamera>> fakes_;
  std::vector<std::unique_ptr<aravis::AravisCamera>> cameras_;
  setpoint::InProcessSink sink_;
  std::unique_ptr<sim::SimRobotThread> robot_;
  std::mutex warnings_mutex_;  // the cameras' control threads and start-up, never per frame
  std::vector<std::string> warnings_;
};

}  // namespace dartcatch::tools
