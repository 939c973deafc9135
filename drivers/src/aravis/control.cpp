// The driver's own threads. Control: applies ROI requests (offsets on the fly, stop/start for
// a size change), probes the camera, and on a lost camera closes the stream, keeps the caller's
// buffers, and reopens the camera until it answers again. Trigger: the Software trigger line.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <ctime>

#include "aravis/camera_state.hpp"
#include "aravis/glib_util.hpp"

namespace dartcatch::aravis {

namespace {

std::string seconds(std::int64_t ns) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f s", static_cast<double>(ns) * 1e-9);
  return buffer;
}

void sleep_until_ns(std::int64_t t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t % 1'000'000'000);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

}  // namespace

void AravisCamera::State::lose(const std::string& reason) {
  if (!connected.load()) return;
  say(who + ": control lost (" + reason + "); the pipeline goes on without it; reconnecting every " +
      seconds(config.reconnect_interval_ns));
  const std::lock_guard lock(camera_mutex);
  close_stream(false);
  disconnect();
  control_lost_count.fetch_add(1);
}

void AravisCamera::State::control_loop() {
  pthread_setname_np(pthread_self(), ("arv-ctl-" + config.name).substr(0, 15).c_str());
  std::int64_t next_probe = detail::now_ns() + config.liveness_interval_ns;
  std::int64_t lost_since = 0;
  std::uint64_t rejected = 0;  // the last window request the camera refused: not retried
  bool said_realtime = false;
  while (!stop_requested.load()) {
    const std::uint32_t seen = control_word.load(std::memory_order_acquire);
    if (!said_realtime && realtime_refused.load()) {
      said_realtime = true;
      say(who + ": stream thread: SCHED_FIFO priority " + std::to_string(config.stream_priority) +
          " not permitted (needs CAP_SYS_NICE); it runs at normal priority");
    }
    if (control_lost.exchange(false) && connected.load()) lose("no answer to the heartbeat");
    if (!connected.load()) {
      if (lost_since == 0) lost_since = detail::now_ns();
      {
        const std::lock_guard lock(camera_mutex);
        if (camera == nullptr) {
          if (auto c = connect(); !c) {
            disconnect();
          }
        }
        if (camera != nullptr) {
          if (auto o = open_stream(); !o) {
            close_stream(false);
            disconnect();
          }
        }
      }
      if (connected.load()) {
        reconnects.fetch_add(1);
        say(who + ": reconnected after " + seconds(detail::now_ns() - lost_since) + "; streaming resumes");
        lost_since = 0;
        next_probe = detail::now_ns() + config.liveness_interval_ns;
      } else {
        detail::futex_wait(control_word, seen, config.reconnect_interval_ns);
      }
      continue;
    }

    const std::uint64_t request = window_request.load(std::memory_order_acquire);
    if (request != window_applied.load() && request != rejected) {
      const SensorWindow w = detail::unpack(request);
      const std::lock_guard lock(camera_mutex);
      if (auto r = apply_region(w, config.resize == ResizeMode::restart); r) {
        window_changes.fetch_add(1, std::memory_order_relaxed);
        rejected = 0;
      } else {
        rejected = request;
        say(r.error().message);
      }
      continue;
    }

    const std::int64_t now = detail::now_ns();
    if (now >= next_probe) {
      next_probe = now + config.liveness_interval_ns;
      GError* e = nullptr;
      {
        const std::lock_guard lock(camera_mutex);
        // A raw register read: feature values may come from Aravis's cache without asking.
        // GigE Vision: the control channel privilege register; USB3 Vision: the GenCP version.
        guint32 value = 0;
        arv_device_read_register(arv_camera_get_device(camera), is_gv ? 0x0A00 : 0x0000, &value, &e);
      }
      if (e != nullptr) lose("no answer to a register read: " + detail::take_message(e));
      continue;
    }
    detail::futex_wait(control_word, seen, next_probe - now);
  }
}

void AravisCamera::State::trigger_loop() {
  pthread_setname_np(pthread_self(), ("arv-trg-" + config.name).substr(0, 15).c_str());
  if (config.stream_priority > 0) {
    sched_param param{};
    param.sched_priority = config.stream_priority;
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);  // refusal is reported for the stream thread
  }
  const camera::TriggerTimeline& line = *config.timeline;
  std::int64_t seq = std::max(config.first_sequence, line.sequence_at_or_before(detail::now_ns()) + 1);
  constexpr std::int64_t kSlice = 20'000'000;  // how soon stop() is noticed
  while (!stop_requested.load() && (config.last_sequence < 0 || seq <= config.last_sequence)) {
    const std::int64_t due = line.trigger_ns(seq);
    for (std::int64_t now = detail::now_ns(); now < due && !stop_requested.load(); now = detail::now_ns()) {
      sleep_until_ns(std::min(due, now + kSlice));
    }
    if (stop_requested.load()) break;
    bool sent = false;
    if (connected.load() && camera_mutex.try_lock()) {
      if (camera != nullptr) {
        GError* e = nullptr;
        arv_camera_software_trigger(camera, &e);
        sent = e == nullptr;
        detail::take_message(e);
      }
      camera_mutex.unlock();
    }
    (sent ? triggers_sent : triggers_skipped).fetch_add(1, std::memory_order_relaxed);
    ++seq;
  }
}

}  // namespace dartcatch::aravis
