// The GPIO trigger's pulse thread: raises the output line at each slot of the schedule with an
// absolute CLOCK_MONOTONIC sleep, lowers it a pulse width later, and hands one event per pulse
// to poll_event(): the scheduled time, or with read-back the kernel's timestamp of the edge
// matched to the pulse (GpioEdgeMatcher). After its set-up it allocates nothing and takes no
// lock; between pulses it waits in ppoll() on the stop eventfd and the input line's event fd,
// and sleeps the last millisecond before a rise or a fall with clock_nanosleep(TIMER_ABSTIME).
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cstring>
#include <limits>

#include "dartcatch/drivers/trigger/gpio_pulse_schedule.hpp"
#include "dartcatch/drivers/monotonic_time.hpp"
#include "trigger/gpio_trigger_source.hpp"

namespace dartcatch::trigger::gpio {

namespace {

// The first pulse comes this long after the thread is ready.
constexpr std::int64_t kStartLeadNs = 1'000'000;
// The last stretch before a deadline is slept with clock_nanosleep, not ppoll (timer slack).
constexpr std::int64_t kFineSleepNs = 1'000'000;
constexpr int kEdgesPerRead = 16;

std::int64_t now_ns() noexcept { return dartcatch::detail::monotonic_now_ns(); }

}  // namespace

void GpioTriggerSource::set_up_thread() {
  pthread_setname_np(pthread_self(), "dc-gpio-trig");
  if (!config_.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    std::string list;
    for (int cpu : config_.cpus) {
      CPU_SET(static_cast<std::size_t>(cpu), &set);
      list += (list.empty() ? "" : ",") + std::to_string(cpu);
    }
    if (const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set); e != 0)
      warn(name_ + ": pulse thread: affinity to CPUs " + list + " refused (" + std::strerror(e) + "); it runs on any CPU");
  }
  if (config_.priority > 0) {
    sched_param param{};
    param.sched_priority = config_.priority;
    if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); e != 0)
      warn(name_ + ": pulse thread: SCHED_FIFO priority " + std::to_string(config_.priority) + " not permitted (" + std::strerror(e) +
           "; needs CAP_SYS_NICE or an rtprio limit); it runs at normal priority, so pulses may come late");
  }
}

void GpioTriggerSource::run(TriggerSettings settings) {
  set_up_thread();
  const TriggerOutput& out0 = settings.outputs[0];
  const std::int64_t width = out0.width_ns > 0 ? out0.width_ns : settings.pulse_width_ns;
  const GpioPulseSchedule schedule(settings.rate_hz, width, out0.offset_ns, now_ns() + kStartLeadNs);
  if (input_ != nullptr) matcher_.emplace(schedule.half_period_ns());
  thread_ready_.store(true);
  thread_ready_.notify_all();

  std::uint64_t next = 0;
  std::int64_t last_fall = std::numeric_limits<std::int64_t>::min() / 2;
  std::int64_t last_commanded = 0;
  std::int64_t last_host_ns = std::numeric_limits<std::int64_t>::min();
  bool stopped = false;
  for (;;) {
    const GpioPulseSchedule::Next n = schedule.next(next, now_ns(), last_fall);
    if (settings.count != 0 && n.slot >= settings.count) {
      if (next < settings.count) sequence_gaps_.fetch_add(settings.count - next);
      break;
    }
    if (n.skipped > 0) sequence_gaps_.fetch_add(n.skipped);
    if (!wait_until(n.wake_ns)) {
      stopped = true;
      break;
    }
    const std::int64_t before = now_ns();
    if (!set_line(1, "gpio: setting the output line high failed")) break;
    const std::int64_t after = now_ns();
    last_commanded = before;
    const bool late = schedule.late(n.slot, after);
    if (late) late_pulses_.fetch_add(1);
    if (matcher_) {
      matcher_->pulse(n.slot, before, *this);
    } else {
      // On time, the schedule's time is the trigger time, off by at most the wake and write
      // delay (its sigma here). A late pulse is stamped with the write itself; so is one whose
      // slot time would not come after the previous event's (it follows a late pulse), because
      // event times must increase with the sequence.
      const std::int64_t due = schedule.rise_ns(n.slot);
      const bool measured = late || due <= last_host_ns;
      TriggerEvent e;
      e.sequence = static_cast<std::int64_t>(n.slot);
      e.host_ns = measured ? before + (after - before) / 2 : due;
      e.uncertainty_ns = measured ? (after - before) / 2 : std::max<std::int64_t>(after - due, 0);
      e.source = TriggerSourceKind::gpio;
      e.quality = TimestampQuality::scheduled;
      last_host_ns = e.host_ns;
      push(e);
    }
    const bool full_width = wait_until(before + width);
    if (!set_line(0, "gpio: setting the output line low failed")) break;
    last_fall = now_ns();
    if (!full_width) {
      stopped = true;
      break;
    }
    next = n.slot + 1;
  }
  if (matcher_) {
    // The last pulse's edge may still come: wait out its window (unless stop() asked), read what
    // is there, and close every window.
    if (!stopped && state_.load() == TriggerState::running) wait_until(last_commanded + schedule.period_ns());
    pollfd fd{gpiod_line_event_get_fd(input_), POLLIN, 0};
    while (poll(&fd, 1, 0) > 0 && (fd.revents & POLLIN) != 0) read_edges();
    matcher_->flush(*this);
    matcher_.reset();
  }
  TriggerState running = TriggerState::running;
  state_.compare_exchange_strong(running, TriggerState::stopped);
}

bool GpioTriggerSource::set_line(int value, const char* failure) {
  if (gpiod_line_set_value(output_, value) == 0) return true;
  last_error_.store(failure);
  state_.store(TriggerState::failed);
  return false;
}

bool GpioTriggerSource::wait_until(std::int64_t deadline_ns) {
  pollfd fds[2] = {{stop_fd_, POLLIN, 0}, {input_ != nullptr ? gpiod_line_event_get_fd(input_) : -1, POLLIN, 0}};
  const nfds_t count = input_ != nullptr ? 2 : 1;
  for (;;) {
    const std::int64_t now = now_ns();
    if (matcher_) matcher_->expire(now, *this);
    const std::int64_t left = deadline_ns - now;
    if (left <= kFineSleepNs) {
      if (left > 0) {
        const timespec until = dartcatch::detail::to_timespec(deadline_ns);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr) == EINTR) {
        }
      }
      return !stop_requested_.load(std::memory_order_relaxed);
    }
    const timespec timeout = dartcatch::detail::to_timespec(left - kFineSleepNs);
    if (ppoll(fds, count, &timeout, nullptr) < 0 && errno != EINTR) {
      last_error_.store("gpio: waiting on the stop and edge-event descriptors failed");
      state_.store(TriggerState::failed);
      return false;
    }
    if (fds[0].revents != 0 || stop_requested_.load(std::memory_order_relaxed)) return false;
    if (count == 2 && (fds[1].revents & POLLIN) != 0) read_edges();
    if (count == 2 && (fds[1].revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
      last_error_.store("gpio: the input line's edge-event descriptor failed");
      state_.store(TriggerState::failed);
      return false;
    }
  }
}

void GpioTriggerSource::read_edges() {
  gpiod_line_event edges[kEdgesPerRead];
  const int n = gpiod_line_event_read_fd_multiple(gpiod_line_event_get_fd(input_), edges, kEdgesPerRead);
  for (int i = 0; i < n; ++i) {
    if (edges[i].event_type != GPIOD_LINE_EVENT_RISING_EDGE) continue;
    const std::int64_t t = static_cast<std::int64_t>(edges[i].ts.tv_sec) * 1'000'000'000 + edges[i].ts.tv_nsec;
    const std::uint64_t spurious_before = matcher_->spurious_edges();
    matcher_->edge(t, *this);
    if (matcher_->spurious_edges() != spurious_before) spurious_edges_.fetch_add(1);
  }
}

void GpioTriggerSource::push(const TriggerEvent& event) {
  if (queue_.push(event)) {
    events_.fetch_add(1);
  } else {
    overflow_dropped_.fetch_add(1);
  }
}

void GpioTriggerSource::matched(std::uint64_t sequence, std::int64_t edge_ns, std::int64_t) {
  TriggerEvent e;
  e.sequence = static_cast<std::int64_t>(sequence);
  e.host_ns = edge_ns;
  e.uncertainty_ns = kEdgeStampSigmaNs;
  e.source = TriggerSourceKind::gpio;
  e.quality = TimestampQuality::measured_edge;
  push(e);
}

void GpioTriggerSource::missing(std::uint64_t) { sequence_gaps_.fetch_add(1); }

}  // namespace dartcatch::trigger::gpio
