// A live run on the simulated cell: build the cell and the pipeline, run for the configured
// duration (or until asked to stop), report status, and collect the summary.
#include "dartcatch/tools/live_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <thread>

#include "dartcatch/drivers/setpoint/recording_sink.hpp"
#include "dartcatch/drivers/trigger/trigger_event_log.hpp"
#include "dartcatch/drivers/trigger/trigger_pump.hpp"
#include "dartcatch/rt/pipeline/live_pipeline.hpp"
#include "dartcatch/rt/runtime/clock.hpp"
#include "dartcatch/rt/runtime/hot_path.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"
#include "can_setpoints.hpp"
#include "dartcatch/drivers/can/can_sink.hpp"
#include "live_cell.hpp"

namespace dartcatch::tools {

namespace {

std::int64_t now_ns() { return rt::monotonic_ns(); }

// Allocations before this much run time are start-up (first frames, first track).
constexpr std::int64_t kWarmupNs = 1'000'000'000;
// Time between building the cell and its first trigger: the pipeline's set-up (shared memory
// pre-faulted and locked, buffers, threads) takes a few hundred ms; with 300 ms the first
// frames were rendered late, back to back, and ran out of buffers.
constexpr std::int64_t kStartMarginNs = 1'500'000'000;

// Frames lost anywhere: by the camera, for want of a free buffer, in transport, or late.
std::uint64_t frames_dropped(const camera::CameraCounters& cams, const rt::PipelineCounters& c) {
  return cams.underruns + cams.sensor_drops + c.frames_lost_in_transport + c.frames_late + c.frames_pairing_overflow;
}

// Triggers the run's record must hold: the cell's own count for a finite run on the simulated
// cell, else the duration at sim.fps with room for a faster trigger source; 0 for an open run.
std::size_t record_triggers(const RunConfig& config, const LiveCell& cell) {
  if (const std::int64_t planned = cell.planned_triggers(); planned >= 0) return static_cast<std::size_t>(planned);
  if (config.duration_s <= 0.0) return 0;
  return static_cast<std::size_t>(std::ceil(config.duration_s * config.sim.scene.fps * 2.0)) + 16;
}

void say(const std::function<void(const std::string&)>& to, const std::string& what) {
  if (to) to(what);
}

RunSummary summarise_run(double seconds, const LiveCell& cell, const rt::LivePipeline& live,
                         const std::vector<sim::ThrowOutcome>& outcomes, bool allocations_counted,
                         std::uint64_t allocations) {
  const camera::CameraCounters cams = cell.camera_counters();
  const rt::PipelineCounters c = live.counters();
  const rt::StageLatencies& lat = live.latencies();
  RunSummary s;
  s.seconds = seconds;
  s.frames = cams.frames;
  s.camera_underruns = cams.underruns;
  s.camera_drops = cams.sensor_drops;
  s.discarded_at_stop = cams.discarded_at_stop;
  s.transport_lost = c.frames_lost_in_transport;
  s.trigger_events_matched = c.trigger_events_matched;
  s.trigger_events_matched_late = c.trigger_events_matched_late;
  s.triggers_without_event = c.triggers_without_event;
  s.trigger_events_without_frames = c.trigger_events_without_frames;
  s.trigger_time_mismatches = c.trigger_time_mismatches;
  for (std::size_t i = 0; i < cell.camera_count(); ++i) s.stream += live.camera_stream_counters(i);
  s.frames_late = c.frames_late;
  s.frames_pairing_overflow = c.frames_pairing_overflow;
  s.camera_frames = cell.camera_frames_finished();
  s.triggers = s.camera_frames / std::max<std::size_t>(cell.camera_count(), 1);
  s.frames_dropped = frames_dropped(cams, c);
  s.frames_incomplete = c.frames_incomplete;
  s.triggers_processed = c.triggers_processed;
  s.triggers_partial = c.triggers_partial;
  s.frames_paired = c.frames_paired;
  s.frames_detected = c.frames_detected;
  s.throws = static_cast<int>(outcomes.size());
  for (const auto& o : outcomes) {
    s.throws_tracked += o.had_setpoint ? 1 : 0;
    s.catches += o.caught ? 1 : 0;
  }
  s.setpoints = c.setpoints;
  s.allocations_counted = allocations_counted;
  s.allocations_after_warmup = allocations;
  s.pixels_per_frame_roi =
      c.windowed_frames == 0 ? 0.0 : static_cast<double>(c.windowed_pixels) / static_cast<double>(c.windowed_frames);
  s.pixels_per_frame_full =
      c.full_frames == 0 ? 0.0 : static_cast<double>(c.full_pixels) / static_cast<double>(c.full_frames);
  const std::uint64_t seen = c.windowed_frames + c.full_frames;
  s.roi_fraction = seen == 0 ? 0.0 : static_cast<double>(c.windowed_frames) / static_cast<double>(seen);
  s.roi_engagements = c.roi_engagements;
  s.roi_engage_frames_max = static_cast<int>(c.roi_engage_frames_max);
  s.complete_to_worker = summarise(lat.complete_to_worker);
  s.complete_to_detection = summarise(lat.complete_to_detection);
  s.detection_to_track = summarise(lat.detection_to_track);
  s.track_to_setpoint = summarise(lat.track_to_setpoint);
  s.complete_to_setpoint = summarise(lat.complete_to_setpoint);
  s.complete_to_setpoint_roi = summarise(lat.complete_to_setpoint_windowed);
  s.trigger_to_setpoint = summarise(lat.trigger_to_setpoint);
  return s;
}

// With setpoints on CAN the robot is elsewhere: throws are the cell's, catches what it reports.
void add_can_summary(RunSummary& s, const can::CanSink& sink, int throws_landed) {
  const can::CanSinkStats st = sink.stats();
  const setpoint::SinkCounters c = sink.counters();
  const can::RobotStatusSnapshot robot = sink.robot_status();
  s.robot_over_can = true;
  s.throws = throws_landed;
  s.throws_tracked = 0;
  s.catches = robot.valid ? robot.fields.catches : 0;
  s.can_sent = st.sent;
  s.can_queue_full = st.queue_full;
  s.can_replaced = c.replaced;
  s.can_failed = c.failed;
  s.can_expired = st.expired;
  s.can_heartbeats = st.heartbeats_sent;
  s.can_robot_status = st.robot_status_received;
  s.can_robot_status_rejected = st.robot_status_rejected;
  s.can_error_frames = st.error_frames;
  s.robot_reported_throws = robot.valid ? robot.fields.throws : 0;
  s.robot_reported_catches = robot.valid ? robot.fields.catches : 0;
  s.trigger_to_can_tx = summarise_ns(sink.trigger_to_tx_ns());
}

}  // namespace

Result<LiveRunResult> run_live(const RunConfig& config, const LiveRunHooks& hooks) {
  if (auto valid = validate_run_config(config); !valid) return std::unexpected(valid.error());
  for (const std::string& w : rt::lock_and_prefault_memory(512 * 1024, 64 << 20).warnings) say(hooks.warning, w);

  auto made = make_live_cell(config, kStartMarginNs);
  if (!made) return std::unexpected(made.error());
  LiveCell& cell = **made;
  for (const std::string& w : cell.take_warnings()) say(hooks.warning, w);
  const std::int64_t epoch = cell.epoch_ns();
  setpoint::SetpointSink* sink = &cell.sink();
  std::unique_ptr<can::CanSink> can_sink;
  if (config.setpoints == "can") {
    can_sink = std::make_unique<can::CanSink>(can_sink_config(config, epoch));
    auto opened = can_sink->start();
    if (!opened) return std::unexpected(opened.error());
    if (*opened) {
      say(hooks.warning, "setpoints: " + **opened + "; retrying every " +
                             std::to_string(config.can.reopen_ns / 1'000'000) + " ms");
    }
    sink = can_sink.get();
  }
  // What the robot is told, kept for the run's record.
  const std::size_t triggers = record_triggers(config, cell);
  setpoint::RecordingSink recorded(*sink, triggers);
  // The trigger source's events, drained into the log the pipeline matches frames against.
  rt::LivePipelineConfig pipeline_config = config.pipeline;
  pipeline_config.frame_log_capacity = 2 * triggers * cell.camera_count();
  std::unique_ptr<trigger::TriggerPump> trigger_pump;
  trigger::TriggerSource* trigger_source = cell.trigger_source();
  trigger::TriggerEventLog* trigger_log = cell.trigger_log();
  if (trigger_source != nullptr && trigger_log != nullptr) {
    const trigger::TriggerSettings settings = cell.trigger_settings();
    if (auto on = trigger_source->start(settings); !on) return fail("trigger " + trigger_source->name() + ": " + on.error().message);
    trigger_pump = std::make_unique<trigger::TriggerPump>(
        *trigger_source, *trigger_log, trigger::TriggerPumpConfig{500'000, config.trigger_thread.priority, config.trigger_thread.cpus, "dc-trigger", {}});
    for (const std::string& w : trigger_pump->start()) say(hooks.warning, w);
    pipeline_config.trigger_log = trigger_log;
  }
  auto pipeline = rt::LivePipeline::create(pipeline_config, cell.cameras(), cell.camera_models(), recorded);
  if (!pipeline) return std::unexpected(pipeline.error());
  rt::LivePipeline& live = **pipeline;
  auto started = live.start();
  if (!started) return std::unexpected(started.error());
  for (const std::string& w : started->warnings) say(hooks.warning, w);
  if (!can_sink) {
    if (auto robot = cell.robot().start(); !robot) {
      live.stop();
      return fail("simulated robot: " + robot.error().message);
    }
  }
  say(hooks.started, cell.description() + ", " +
                         (can_sink ? "setpoints on CAN " + config.can.interface + ", " : std::string()) +
                         std::to_string(cell.throws().size()) + " throws scheduled, " +
                         (config.duration_s > 0 ? "for " + std::to_string(config.duration_s) + " s"
                                                : std::string("until SIGINT/SIGTERM")));

  const std::int64_t end_ns = config.duration_s > 0
                                  ? epoch + static_cast<std::int64_t>(config.duration_s * 1e9) + 100'000'000
                                  : INT64_MAX;
  const auto status_step = static_cast<std::int64_t>(config.status_interval_s * 1e9);
  std::int64_t next_status = epoch + status_step;
  std::uint64_t allocations_at_warmup = 0;
  bool warmed_up = false;
  while (!(hooks.stop != nullptr && hooks.stop->load()) && now_ns() < end_ns) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (const std::string& w : cell.take_warnings()) say(hooks.warning, w);
    const std::int64_t now = now_ns();
    if (!warmed_up && now >= epoch + kWarmupNs) {
      allocations_at_warmup = rt::hot_path::allocations();
      warmed_up = true;
    }
    if (hooks.status && status_step > 0 && now >= next_status) {
      next_status += status_step;
      const camera::CameraCounters cams = cell.camera_counters();
      const rt::PipelineCounters c = live.counters();
      hooks.status(format_status_line(1e-9 * static_cast<double>(now - epoch), cell.throws_landed_by(now),
                                      can_sink ? can_sink->robot_status().fields.catches : cell.robot().catches(), c, frames_dropped(cams, c), live.live_complete_to_setpoint_p50_us(),
                                      live.live_complete_to_setpoint_p99_us()));
    }
  }
  const std::int64_t stopped_at = now_ns();
  live.stop();
  if (trigger_pump) {
    trigger_pump->stop();
    trigger_source->stop();
  }
  cell.robot().stop();
  if (can_sink) can_sink->stop();  // after the pipeline: nothing offers any more
  const std::uint64_t allocations = rt::hot_path::allocations() - allocations_at_warmup;
  LiveRunResult result;
  result.outcomes = cell.robot().outcomes();
  for (const std::string& w : cell.take_warnings()) say(hooks.warning, w);
  result.camera_report = cell.camera_report();
  result.summary = summarise_run(1e-9 * static_cast<double>(stopped_at - epoch), cell, live, result.outcomes,
                                 rt::hot_path::counting_enabled() && warmed_up, allocations);
  result.summary.trigger_source = trigger_pump != nullptr;
  LiveRunRecord& record = result.record;
  record.simulated_cell = config.cameras == "sim";
  record.epoch_ns = epoch;
  record.setpoints.assign(recorded.recorded().begin(), recorded.recorded().end());
  record.setpoints_not_kept = recorded.not_kept();
  record.frames.assign(live.frame_log().entries().begin(), live.frame_log().entries().end());
  record.frames_not_kept = live.frame_log().overflowed();
  if (can_sink) add_can_summary(result.summary, *can_sink, cell.throws_landed_by(stopped_at));
  return result;
}

}  // namespace dartcatch::tools
