#include "live_gige_cell.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "dartcatch/drivers/aravis/private_network.hpp"
#include "dartcatch/rt/runtime/clock.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"
#include "trigger_sources.hpp"

namespace dartcatch::tools {

namespace {

// Opening and configuring two cameras over GVCP takes a few hundred ms (more on a loaded
// machine): the first trigger comes this long after the usual start margin.
constexpr std::int64_t kOpenMarginNs = 1'500'000'000;

std::string count(std::uint64_t n) { return std::to_string(n); }

}  // namespace

Result<std::unique_ptr<LiveGigeCell>> LiveGigeCell::create(const RunConfig& config, std::int64_t start_margin_ns) {
  std::unique_ptr<LiveGigeCell> cell(new LiveGigeCell);
  LiveGigeCell& c = *cell;
  const AravisRunConfig& a = config.aravis;
  c.fake_ = config.cameras == "aravis-fake";
  c.trigger_source_ = a.trigger_source;
  c.scene_ = config.sim.scene;
  c.scene_.throws = throws_for_run(config);
  c.rig_ = sim::default_rig(c.scene_);
  c.throws_ = live_cell_throws(config);  // the same scene as the simulated cell and robot-sim
  // Real cameras do not see the simulated scene: no throws to judge the robot by.
  if (!c.fake_) c.throws_.clear();
  c.renderer_ = std::make_unique<sim::Renderer>(c.scene_, c.geometry_, c.rig_, c.throws_);
  c.epoch_ns_ = rt::monotonic_ns() + start_margin_ns + kOpenMarginNs;
  c.clock_ = std::make_unique<sim::TriggerClock>(c.scene_, c.epoch_ns_);
  c.timeline_ = std::make_unique<sim::ClockTimeline>(*c.clock_);
  c.timeline_known_ = c.fake_ || a.trigger_source == "Software";
  if (!c.fake_ && config.trigger.source != "sim") {
    // A hardware trigger source pulses the cameras' trigger inputs; its events, drained into
    // the log by the run's pump, number and time the frames (docs/trigger.md).
    TriggerSourceOptions o;
    o.source = config.trigger.source;
    o.chip = config.trigger.gpio_chip;
    o.output_line = config.trigger.gpio_output_line;
    o.input_line = config.trigger.gpio_input_line;
    o.priority = config.trigger.gpio_priority;
    o.vid_pid = config.trigger.usb_vid_pid;
    o.serial = config.trigger.usb_serial;
    o.ping_rate_hz = config.trigger.usb_ping_rate_hz;
    auto source = open_trigger_source(o);
    if (!source) return std::unexpected(source.error());
    c.hardware_trigger_ = std::move(*source);
    c.hardware_log_ = std::make_unique<trigger::TriggerEventLog>(kTriggerLogCapacity, c.clock_->period_ns());
    c.hardware_settings_.rate_hz = c.scene_.fps;
    c.hardware_settings_.pulse_width_ns = std::llround(config.trigger.pulse_width_us * 1e3);
    c.timeline_known_ = true;
  }
  c.exposure_ns_ = c.fake_ ? c.scene_.exposure_ns : static_cast<std::int64_t>(a.exposure_us * 1000.0);

  c.ids_ = {a.camera0, a.camera1};
  const std::vector<std::string>& ids = c.ids_;
  if (c.fake_) {
    // Before any thread of this process starts: the namespace is per thread, inherited by
    // the threads started after it (the simulators', Aravis's and the pipeline's).
    if (auto net = aravis::enter_private_network({"127.0.0.2"}); !net) {
      return fail("cameras: aravis-fake: " + net.error().message);
    }
    const char* addresses[2] = {"127.0.0.1", "127.0.0.2"};
    for (int i = 0; i < 2; ++i) {
      aravis::FakeGigeConfig f;
      f.address = addresses[i];
      f.serial = "DC" + std::to_string(i);
      f.camera = i;
      f.thread_priority = config.sim.sensor_thread.priority;  // the simulators stand in for camera hardware
      c.fakes_.push_back(std::make_unique<aravis::FakeGigeCamera>(*c.renderer_, c.throws_, *c.clock_, c.scene_, f));
      if (auto started = c.fakes_.back()->start(); !started) return std::unexpected(started.error());
    }
  }
  for (int i = 0; i < 2; ++i) {
    aravis::AravisCameraConfig k;
    k.name = "cam" + std::to_string(i);
    k.id = c.fake_ ? c.fakes_[static_cast<std::size_t>(i)]->config().address : ids[static_cast<std::size_t>(i)];
    k.width = c.scene_.width;
    k.height = c.scene_.height;
    k.pixel_format = a.pixel_format;
    k.exposure_us = a.exposure_us;
    k.gain = a.gain;
    k.packet_size = a.packet_size;
    k.frame_rate = a.frame_rate;
    k.trigger = true;
    k.trigger_source = a.trigger_source;
    k.trigger_activation = a.trigger_activation;
    // The trigger times: the hardware trigger source's events (trigger.source gpio/usb), the
    // simulated line into the simulators' Line0, or the driver's own Software trigger at sim.fps.
    // A real camera on a hardware line the host does not drive has no timeline: its frames are
    // counted by block id.
    if (c.hardware_log_) {
      k.timeline = c.hardware_log_.get();
    } else if (c.fake_ || a.trigger_source == "Software") {
      k.timeline = c.timeline_.get();
    }
    if (config.duration_s > 0.0) k.last_sequence = static_cast<std::int64_t>(config.duration_s * c.scene_.fps) - 1;
    k.clock = a.clock == "host_realtime" ? aravis::CameraClock::host_realtime : aravis::CameraClock::own;
    k.max_buffers = static_cast<std::uint32_t>(config.pipeline.pool_slots);
    k.socket_buffer_bytes = a.socket_buffer_bytes;
    k.frame_retention_ns = a.frame_retention_ns;
    k.reconnect_interval_ns = a.reconnect_interval_ns;
    rt::ThreadPlacement placement = a.stream_thread;
    placement.name += std::to_string(i);
    LiveGigeCell* self = &c;
    // The driver makes the thread SCHED_FIFO itself only when asked (stream_priority); here the
    // placement (priority and CPUs, with warnings when refused) does it.
    k.on_stream_thread_start = [self, placement] {
      for (const std::string& w : rt::place_this_thread(placement).warnings) self->say(w);
    };
    k.on_event = [self](const std::string& what) { self->say(what); };
    auto opened = aravis::AravisCamera::open(k);
    if (!opened) return std::unexpected(opened.error());
    c.cameras_.push_back(std::move(*opened));
  }
  sim::SimRobotThreadConfig robot_thread;
  const rt::ThreadPlacement placement = config.robot_thread;
  LiveGigeCell* self = &c;
  robot_thread.on_thread_start = [self, placement] {
    for (const std::string& w : rt::place_this_thread(placement).warnings) self->say(w);
  };
  c.robot_ = std::make_unique<sim::SimRobotThread>(config.robot, c.throws_, c.epoch_ns_, c.sink_, robot_thread);
  return cell;
}

LiveGigeCell::~LiveGigeCell() {
  cameras_.clear();  // before the simulators they talk to
  fakes_.clear();
}

void LiveGigeCell::say(const std::string& what) {
  const std::lock_guard lock(warnings_mutex_);
  warnings_.push_back(what);
}

std::vector<std::string> LiveGigeCell::take_warnings() {
  const std::lock_guard lock(warnings_mutex_);
  return std::exchange(warnings_, {});
}

std::vector<camera::Camera*> LiveGigeCell::cameras() {
  std::vector<camera::Camera*> out;
  for (auto& c : cameras_) out.push_back(c.get());
  return out;
}

std::vector<CameraModel> LiveGigeCell::camera_models() const {
  std::vector<CameraModel> out;
  for (const CameraCalibration& c : rig_) out.emplace_back(c);
  return out;
}

int LiveGigeCell::throws_landed_by(std::int64_t now_ns) const {
  return static_cast<int>(std::count_if(throws_.begin(), throws_.end(),
                                        [&](const sim::Throw& t) { return epoch_ns_ + t.impact_ns <= now_ns; }));
}

camera::CameraCounters LiveGigeCell::camera_counters() const {
  std::vector<camera::Camera*> all;
  for (const auto& c : cameras_) all.push_back(c.get());
  return sum_counters(all);
}

std::uint64_t LiveGigeCell::camera_frames_finished() const {
  std::uint64_t n = 0;
  if (fake_) {
    for (const auto& f : fakes_) n += f->line_counters().pulses;
  } else {
    for (const auto& c : cameras_) n += static_cast<std::uint64_t>(c->last_sequence_done() + 1);
  }
  return n;
}

std::int64_t LiveGigeCell::trigger_ns(std::int64_t seq) const {
  if (hardware_log_) return hardware_log_->trigger_ns(seq);
  return timeline_known_ ? clock_->trigger_ns(seq) : -1;
}

std::string LiveGigeCell::description() const {
  std::string what = fake_ ? "simulated GigE cell: 2 simulated GigE Vision cameras (127.0.0.1, 127.0.0.2, private network "
                             "namespace) serving the simulated scene"
                           : "GigE cell: 2 Aravis cameras";
  what += ", trigger " + (hardware_trigger_ ? hardware_trigger_->name() + " into " + trigger_source_ : trigger_source_) + " at " +
          std::to_string(static_cast<int>(scene_.fps)) + " fps";
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    what += "; " + cameras_[i]->info().name + " = " + (fake_ ? fakes_[i]->device_id() : ids_[i]);
  }
  return what;
}

std::vector<std::string> LiveGigeCell::camera_report() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    const aravis::AravisCamera& c = *cameras_[i];
    const camera::CameraCounters k = c.counters();
    const aravis::AravisHealth h = c.health();
    std::string line = c.info().name + ": " + count(k.frames) + " frames, " + count(k.incomplete) +
                       " incomplete (missing packets " + count(h.status_missing_packets) + ", timeouts " +
                       count(h.status_timeout) + ", other " + count(h.status_other) + ", unplaced " + count(h.unplaced) +
                       "), lost by the camera " + count(k.sensor_drops) + ", no buffer " + count(k.underruns) +
                       ", discarded at stop " + count(k.discarded_at_stop) + "; stream: missing packets " +
                       count(h.missing_packets) + ", resent " + count(h.resent_packets) + ", packets without a buffer " +
                       count(h.underrun_packets) + "; control lost " +
                       count(h.control_lost) + ", reconnects " + count(h.reconnects);
    if (fake_) {
      const aravis::FakeLineCounters l = fakes_[i]->line_counters();
      line += "; trigger line pulses " + count(l.pulses) + " (missed by the simulator " + count(l.overlaps) + ")";
    }
    out.push_back(line);
  }
  return out;
}

}  // namespace dartcatch::tools
