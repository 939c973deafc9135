// The tracker thread: pairs each trigger's frames (bounded wait), runs the stereo tracker in
// trigger order, hands the best track's hit prediction to the setpoint sink, publishes the
// latest state and the frame's stage times into shm, and tells each camera what to read next.
#include <algorithm>
#include <ctime>

#include "pipeline/pipeline_state.hpp"

namespace dartcatch::rt {

namespace {

void store_trigger_accounting(const TriggerAccountingCounters& from, AtomicCounters& to) {
  to.trigger_events_matched.store(from.events_matched, std::memory_order_relaxed);
  to.trigger_events_matched_late.store(from.events_matched_late, std::memory_order_relaxed);
  to.triggers_without_event.store(from.triggers_without_event, std::memory_order_relaxed);
  to.trigger_events_without_frames.store(from.events_without_frames, std::memory_order_relaxed);
  to.trigger_time_mismatches.store(from.time_mismatches, std::memory_order_relaxed);
}

// Tells the core this is a spin-wait (frees the sibling hyper-thread, saves power).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

FrameLogEntry log_entry(const DetectionMessage& f, std::int64_t trigger_ns, std::int64_t shift_ns, FrameUse use) {
  FrameLogEntry e;
  e.trigger_sequence = f.trigger_sequence;
  e.trigger_ns = trigger_ns;
  e.exposure_start_ns = f.times.exposure_start_ns;
  e.time_shift_ns = shift_ns;
  e.exposure_ns = f.exposure_ns;
  e.window = f.window;
  e.camera = f.camera;
  e.use = use;
  return e;
}

}  // namespace

void LivePipeline::State::tracker_loop() {
  note_warnings(place_this_thread(config.tracker));
  std::array<CameraDetections, kMaxCameras> per_camera{};
  std::array<RoiObservation, kMaxCameras> seen{};
  std::array<SensorWindow, kMaxCameras> requested{};
  std::int64_t previous_trigger_ns = 0, previous_sequence = -1, period_ns = 10'000'000;
  std::uint32_t setpoint_sequence = 0;
  std::int64_t spin_until = 0;  // poll (not sleep) for a waiting trigger's partner until then
  std::uint64_t started_before = 0;
  std::int64_t searching_since_start = -1;  // sequence of the latest track start while searching
  const auto cameras_n = static_cast<std::size_t>(camera_count);
  // A frame into the pairing; one whose trigger is already processed is logged as late.
  auto arrive = [this](const DetectionMessage& m, std::int64_t at) {
    if (pairing->add(m, at) == PairingAdd::late) frame_log->append(log_entry(m, m.times.trigger_ns, 0, FrameUse::late));
  };
  threads_ready.fetch_add(1);
  hot_path::mark_this_thread_hot();

  while (running.load(std::memory_order_relaxed)) {
    std::int64_t timeout = kWaitSliceNs;
    if (const auto deadline = pairing->next_deadline()) timeout = std::clamp<std::int64_t>(*deadline - monotonic_ns(), 0, kWaitSliceNs);
    std::int64_t now = monotonic_ns();
    DetectionMessage message;
    bool got = false;
    // A trigger waiting for its partner: poll for it a short while instead of paying a wake-up.
    if (pairing->pending() > 0 && spin_until > now) {
      while (!got && now < spin_until) {
        for (auto& queue : to_tracker) {
          while (queue->pop(message)) {
            arrive(message, now);
            got = true;
          }
        }
        if (!got) {
          cpu_relax();
          now = monotonic_ns();
        }
      }
    }
    if (!got && timeout > 0) tracker_bell.wait(timeout);
    now = monotonic_ns();
    for (auto& queue : to_tracker) {
      while (queue->pop(message)) {
        if (pairing->pending() == 0) spin_until = now + config.pairing.spin_ns;  // a new trigger begins
        arrive(message, now);
      }
    }
    counters.frames_late.store(pairing->counters().late_frames_dropped, std::memory_order_relaxed);
    counters.frames_pairing_overflow.store(pairing->counters().overflow_frames_dropped, std::memory_order_relaxed);
    trigger_accounting.settle();
    if (config.trigger_log != nullptr) store_trigger_accounting(trigger_accounting.counters(), counters);

    while (const PairedTrigger* trigger = pairing->next_due(now)) {
      // The trigger source's own time for this pulse, where it reported one: the measurements'
      // time base (the cameras' mapping to trigger times is the fallback).
      const auto event = trigger_accounting.released(trigger->trigger_sequence, trigger->trigger_ns);
      const std::int64_t trigger_shift_ns = event ? event->host_ns - trigger->trigger_ns : 0;
      std::int64_t last_complete = 0, last_detection = 0;
      bool all_windowed = true;
      for (std::size_t c = 0; c < cameras_n; ++c) {
        const DetectionMessage& f = trigger->frames[c];
        const bool present = trigger->present[c];
        per_camera[c] = CameraDetections{};
        seen[c] = RoiObservation{};
        if (!present) {
          all_windowed = false;
          FrameLogEntry missing;
          missing.trigger_sequence = trigger->trigger_sequence;
          missing.trigger_ns = trigger->trigger_ns;
          missing.time_shift_ns = trigger_shift_ns;
          missing.camera = static_cast<int>(c);
          frame_log->append(missing);
          continue;
        }
        frame_log->append(log_entry(f, trigger->trigger_ns, trigger_shift_ns, f.usable ? FrameUse::used : FrameUse::incomplete));
        per_camera[c].candidates = {f.candidates.data(), static_cast<std::size_t>(f.candidate_count)};
        per_camera[c].mid_exposure_ns = f.times.exposure_start_ns + trigger_shift_ns + f.exposure_ns / 2;
        per_camera[c].usable = f.usable;
        const bool windowed = f.window != roi->full_frame(static_cast<int>(c));
        seen[c] = RoiObservation{f.usable, windowed, f.candidate_count > 0};
        all_windowed = all_windowed && windowed;
        (windowed ? counters.windowed_frames : counters.full_frames).fetch_add(1, std::memory_order_relaxed);
        (windowed ? counters.windowed_pixels : counters.full_pixels).fetch_add(f.pixels, std::memory_order_relaxed);
        last_complete = std::max(last_complete, f.times.frame_complete_ns);
        last_detection = std::max(last_detection, f.times.detection_done_ns);
        latencies.complete_to_detection.add(f.times.detection_done_ns - f.times.frame_complete_ns);
        latencies.complete_to_worker.add(f.times.captured_ns - f.times.frame_complete_ns);
      }

      const auto predictions = tracker->process(trigger->trigger_ns, {per_camera.data(), cameras_n});
      const std::int64_t tracker_done = monotonic_ns();
      latencies.detection_to_track.add(tracker_done - last_detection);
      const std::uint64_t started_total = tracker->trajectories().trajectories_started();
      counters.tracks_started.fetch_add(started_total - started_before, std::memory_order_relaxed);
      if (all_windowed && searching_since_start >= 0) {
        const auto frames = static_cast<std::uint64_t>(trigger->trigger_sequence - searching_since_start);
        counters.roi_engagements.fetch_add(1, std::memory_order_relaxed);
        if (frames > counters.roi_engage_frames_max.load(std::memory_order_relaxed)) {
          counters.roi_engage_frames_max.store(frames, std::memory_order_relaxed);
        }
        searching_since_start = -1;
      }
      // A track starts when a trajectory can first predict: its second measurement.
      if (!all_windowed) {
        const TrajectoryManager& tm = tracker->trajectories();
        for (std::size_t k = 0; k < tm.trajectory_count(); ++k) {
          const TrajectoryView v = tm.trajectory(k);
          if (v.initialised && v.measurements == 2 && v.last_update_ns >= trigger->trigger_ns - period_ns / 2) {
            searching_since_start = trigger->trigger_sequence;
          }
        }
      }
      started_before = started_total;

      std::int64_t setpoint_ns = 0;
      if (auto sp = form_setpoint(predictions, trigger->trigger_sequence, trigger->trigger_ns, setpoint_sequence)) {
        ++setpoint_sequence;
        sp->made_ns = monotonic_ns();
        sink->offer(*sp);
        setpoint_ns = monotonic_ns();
        counters.setpoints.fetch_add(1, std::memory_order_relaxed);
        latencies.track_to_setpoint.add(setpoint_ns - tracker_done);
        latencies.complete_to_setpoint.add(setpoint_ns - last_complete);
        if (all_windowed) latencies.complete_to_setpoint_windowed.add(setpoint_ns - last_complete);
        latencies.trigger_to_setpoint.add(setpoint_ns - trigger->trigger_ns);
        if (latencies.complete_to_setpoint.count() % 16 == 1) {
          live_p50_ns.store(static_cast<std::uint64_t>(1000.0 * latencies.complete_to_setpoint.percentile_us(0.5)));
          live_p99_ns.store(static_cast<std::uint64_t>(1000.0 * latencies.complete_to_setpoint.percentile_us(0.99)));
        }
      }

      // Per-frame stage times for the latency profiler, and the latest state for any viewer.
      shm::StageTimestamps stamps;
      stamps.frame_sequence = static_cast<std::uint64_t>(trigger->trigger_sequence);
      stamps.t_ns[static_cast<int>(shm::Stage::trigger)] = static_cast<std::uint64_t>(trigger->trigger_ns);
      stamps.t_ns[static_cast<int>(shm::Stage::frame_complete)] = static_cast<std::uint64_t>(last_complete);
      stamps.t_ns[static_cast<int>(shm::Stage::detection_done)] = static_cast<std::uint64_t>(last_detection);
      stamps.t_ns[static_cast<int>(shm::Stage::tracker_done)] = static_cast<std::uint64_t>(tracker_done);
      stamps.t_ns[static_cast<int>(shm::Stage::setpoint_sent)] = static_cast<std::uint64_t>(setpoint_ns);
      bool exposure_set = false;
      for (std::size_t c = 0; c < cameras_n; ++c) {
        if (!trigger->present[c]) continue;
        stamps.cameras_present |= 1u << c;
        if (!trigger->frames[c].usable) stamps.flags |= shm::stage_flag_unusable;
        if (!exposure_set) {
          stamps.t_ns[static_cast<int>(shm::Stage::exposure)] = static_cast<std::uint64_t>(trigger->frames[c].times.exposure_start_ns);
          exposure_set = true;
        }
      }
      if (all_windowed) stamps.flags |= shm::stage_flag_windowed;
      if (setpoint_ns != 0) stamps.flags |= shm::stage_flag_setpoint;
      publishers[0].telemetry().write(stamps);

      shm::LatestState latest;
      latest.frame_sequence = static_cast<std::uint64_t>(trigger->trigger_sequence);
      latest.t_ns = static_cast<std::uint64_t>(tracker_done);
      const TrajectoryManager& trajectories = tracker->trajectories();
      latest.track_count = static_cast<std::uint32_t>(std::min<std::size_t>(trajectories.trajectory_count(), shm::LatestState::max_tracks));
      for (std::uint32_t k = 0; k < latest.track_count; ++k) {
        const TrajectoryView v = trajectories.trajectory(k);
        shm::TrackSummary& t = latest.tracks[k];
        t.id = static_cast<std::uint32_t>(v.id);
        t.hypotheses = static_cast<std::uint32_t>(v.measurements);
        for (int a = 0; a < 3; ++a) {
          t.position_m[a] = static_cast<float>(v.state(a));
          t.velocity_mps[a] = static_cast<float>(v.state(3 + a));
        }
      }
      latest.frames_processed = counters.frames_detected.load(std::memory_order_relaxed);
      publishers[0].latest_state().write(latest);

      // The window each camera reads at the next trigger.
      if (previous_sequence >= 0 && trigger->trigger_sequence > previous_sequence) {
        period_ns = (trigger->trigger_ns - previous_trigger_ns) / (trigger->trigger_sequence - previous_sequence);
      }
      previous_trigger_ns = trigger->trigger_ns;
      previous_sequence = trigger->trigger_sequence;
      const auto windows = roi->update(tracker->trajectories(), {seen.data(), cameras_n}, trigger->trigger_ns + period_ns);
      for (std::size_t c = 0; c < cameras_n; ++c) {
        if (windows[c] != requested[c] && cameras[c]->request_window(windows[c])) requested[c] = windows[c];
      }

      counters.triggers_processed.fetch_add(1, std::memory_order_relaxed);
      counters.frames_paired.fetch_add(static_cast<std::uint64_t>(trigger->cameras_present), std::memory_order_relaxed);
      if (trigger->cameras_present < camera_count) counters.triggers_partial.fetch_add(1, std::memory_order_relaxed);
      pairing->pop();
      now = monotonic_ns();
    }
    if (config.trigger_log != nullptr) store_trigger_accounting(trigger_accounting.counters(), counters);
  }
  // Stopping: the last triggers' events may still be on their way into the log (the pump runs
  // until after the pipeline); give them a few milliseconds to be judged.
  for (int i = 0; i < 25 && trigger_accounting.unsettled() > 0; ++i) {
    const timespec pause{0, 200'000};
    nanosleep(&pause, nullptr);
    trigger_accounting.settle();
  }
  if (config.trigger_log != nullptr) store_trigger_accounting(trigger_accounting.counters(), counters);
}

}  // namespace dartcatch::rt
