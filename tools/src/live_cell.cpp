#include "live_cell.hpp"

#include "live_gige_cell.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "dartcatch/drivers/trigger/trigger_log.hpp"
#include "dartcatch/rt/runtime/clock.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"

namespace dartcatch::tools {

// Enough throws for the run: a throw takes its flight plus the gap, well over 0.4 s; an open
// run gets an hour's worth.
int throws_for_run(const RunConfig& config) {
  const sim::SceneConfig& s = config.sim.scene;
  if (s.throws > 0) return s.throws;
  const double seconds = config.duration_s > 0.0 ? config.duration_s : 3600.0;
  return std::max(1, static_cast<int>(std::ceil(seconds / (0.4 + s.gap_between_throws_s))) + 1);
}

camera::CameraCounters sum_counters(const std::vector<camera::Camera*>& cameras) {
  camera::CameraCounters sum;
  for (const camera::Camera* c : cameras) {
    sum += c->counters();
  }
  return sum;
}

Result<std::unique_ptr<LiveCell>> make_live_cell(const RunConfig& config, std::int64_t start_margin_ns) {
  if (config.cameras == "aravis" || config.cameras == "aravis-fake") {
    auto cell = LiveGigeCell::create(config, start_margin_ns);
    if (!cell) return std::unexpected(cell.error());
    return std::unique_ptr<LiveCell>(std::move(*cell));
  }
  std::vector<trigger::TriggerEvent> replay;
  if (!config.sim.trigger_log.empty()) {
    auto log = trigger::read_trigger_log(config.sim.trigger_log);
    if (!log) return fail("sim.trigger_log: " + log.error().message);
    replay = std::move(*log);
  }
  return std::unique_ptr<LiveCell>(std::make_unique<LiveSimCell>(config, start_margin_ns, std::move(replay)));
}

std::vector<sim::Throw> live_cell_throws(const RunConfig& config) {
  sim::SceneConfig scene = config.sim.scene;
  scene.throws = throws_for_run(config);
  std::vector<sim::Throw> throws = sim::generate_throws(scene, sim::DartGeometry{});
  if (config.duration_s > 0.0) {
    const auto end = static_cast<std::int64_t>(config.duration_s * 1e9);
    std::erase_if(throws, [end](const sim::Throw& t) { return t.impact_ns > end; });
  }
  return throws;
}

SimCellScene sim_cell_scene(const RunConfig& config) {
  SimCellScene s;
  s.scene = config.sim.scene;
  s.scene.throws = throws_for_run(config);
  s.rig = sim::default_rig(s.scene);
  s.throws = live_cell_throws(config);
  return s;
}

LiveSimCell::LiveSimCell(const RunConfig& config, std::int64_t start_margin_ns, std::vector<trigger::TriggerEvent> replay_log)
    : epoch_ns_(0) {
  SimCellScene made = sim_cell_scene(config);
  scene_ = made.scene;
  rig_ = std::move(made.rig);
  throws_ = std::move(made.throws);
  renderer_ = std::make_unique<sim::Renderer>(scene_, geometry_, rig_, throws_);
  epoch_ns_ = rt::monotonic_ns() + start_margin_ns;
  clock_ = std::make_unique<sim::TriggerClock>(scene_, epoch_ns_);
  clock_timeline_ = std::make_unique<sim::ClockTimeline>(*clock_);
  std::int64_t last_sequence = config.duration_s > 0.0 ? static_cast<std::int64_t>(config.duration_s * scene_.fps) - 1 : -1;
  if (!replay_log.empty()) {
    // The log's first pulse at scene time 0; the run ends with the log (or duration_s).
    replay_timeline_ = std::make_unique<trigger::ReplayTimeline>(std::move(replay_log), epoch_ns_);
    last_sequence = replay_timeline_->last_sequence();
    if (config.duration_s > 0.0) {
      const std::int64_t end = epoch_ns_ + static_cast<std::int64_t>(config.duration_s * 1e9);
      last_sequence = std::min(last_sequence, replay_timeline_->sequence_at_or_before(end));
    }
    trigger_source_ = std::make_unique<trigger::ReplayTriggerSource>(*replay_timeline_, config.sim.trigger_log);
  } else {
    trigger_source_ = std::make_unique<sim::SimTriggerSource>(*clock_);
  }
  last_sequence_ = last_sequence;
  trigger_log_ = std::make_unique<trigger::TriggerEventLog>(kTriggerLogCapacity, timeline().period_ns());
  for (int c = 0; c < static_cast<int>(rig_.size()); ++c) {
    sim::SimCameraConfig cam;
    cam.camera = c;
    cam.link_bits_per_s = config.sim.link_bits_per_s;
    const bool may_drop = scene_.drop_camera < 0 || scene_.drop_camera == c;
    cam.drop_probability = may_drop ? scene_.drop_probability : 0.0;
    cam.incomplete_probability = scene_.incomplete_probability;
    cam.late_probability = config.sim.late_probability;
    cam.late_ns = config.sim.late_ns;
    rt::ThreadPlacement sensor = config.sim.sensor_thread;
    sensor.name += std::to_string(c);
    cam.on_sensor_thread_start = [this, sensor] { note_warnings(rt::place_this_thread(sensor)); };
    cam.last_sequence = last_sequence;
    cameras_.push_back(std::make_unique<sim::SimulatedCamera>(*renderer_, throws_, timeline(), epoch_ns_, scene_, cam));
  }
  sim::SimRobotThreadConfig robot_thread;
  const rt::ThreadPlacement placement = config.robot_thread;
  robot_thread.on_thread_start = [this, placement] { note_warnings(rt::place_this_thread(placement)); };
  robot_ = std::make_unique<sim::SimRobotThread>(config.robot, throws_, epoch_ns_, sink_, robot_thread);
}

void LiveSimCell::note_warnings(const rt::SetupOutcome& outcome) {
  const std::lock_guard lock(warnings_mutex_);
  warnings_.insert(warnings_.end(), outcome.warnings.begin(), outcome.warnings.end());
}

std::vector<std::string> LiveSimCell::take_warnings() {
  const std::lock_guard lock(warnings_mutex_);
  return std::exchange(warnings_, {});
}

std::vector<camera::Camera*> LiveSimCell::cameras() {
  std::vector<camera::Camera*> out;
  for (auto& c : cameras_) out.push_back(c.get());
  return out;
}

std::vector<CameraModel> LiveSimCell::camera_models() const {
  std::vector<CameraModel> out;
  for (const CameraCalibration& c : rig_) out.emplace_back(c);
  return out;
}

int LiveSimCell::throws_landed_by(std::int64_t now_ns) const {
  return static_cast<int>(std::count_if(throws_.begin(), throws_.end(),
                                        [&](const sim::Throw& t) { return epoch_ns_ + t.impact_ns <= now_ns; }));
}

std::uint64_t LiveSimCell::camera_frames_finished() const {
  std::uint64_t n = 0;
  for (const auto& c : cameras_) n += static_cast<std::uint64_t>(c->last_sequence_done() + 1);
  return n;
}

trigger::TriggerSettings LiveSimCell::trigger_settings() const {
  trigger::TriggerSettings t;
  t.rate_hz = 1e9 / static_cast<double>(timeline().period_ns());
  t.pulse_width_ns = std::min<std::int64_t>(100'000, timeline().period_ns() / 2);
  return t;
}

std::string LiveSimCell::description() const {
  if (replay_timeline_) {
    return "simulated stereo cell: " + std::to_string(cameras_.size()) + " cameras on the replayed trigger log " + trigger_source_->name() +
           " (" + std::to_string(replay_timeline_->event_count()) + " events)";
  }
  return "simulated stereo cell: " + std::to_string(cameras_.size()) + " cameras at " +
         std::to_string(static_cast<int>(scene_.fps)) + " fps";
}

camera::CameraCounters LiveSimCell::camera_counters() const {
  std::vector<camera::Camera*> all;
  for (const auto& c : cameras_) all.push_back(c.get());
  return sum_counters(all);
}

}  // namespace dartcatch::tools
