// CanSink: see can_sink.hpp for the policy. The service thread is not real-time: it may take
// the mutex, allocate for messages and sleep in poll(); offer() does none of that.
#include "dartcatch/drivers/can/can_sink.hpp"

#include <algorithm>
#include <chrono>

#include "dartcatch/drivers/can/setpoint_codec.hpp"
#include "dartcatch/drivers/can/socketcan.hpp"

namespace dartcatch::can {

namespace {

constexpr std::int64_t kTrackingHoldNs = 200'000'000;  // "tracking" while setpoints came this recently
constexpr std::int64_t kMaxWaitNs = 20'000'000;        // the service loop's longest sleep

std::uint64_t record_key(const CanFrame& f) noexcept {
  return (std::uint64_t{f.id} << 16) | (std::uint64_t{f.data[0]} << 8) | f.data[1] | (std::uint64_t{1} << 40);
}

}  // namespace

CanSink::CanSink(CanSinkConfig config, CanPortOpener opener) : config_(std::move(config)), opener_(std::move(opener)) {
  if (!opener_) {
    SocketCanOptions options;
    options.interface = config_.interface;
    options.receive_ids = {config_.ids.robot_status};
    options.fd = config_.fd;
    options.send_buffer_bytes = config_.send_buffer_bytes;
    opener_ = [options]() -> Result<std::unique_ptr<CanPort>> {
      auto port = SocketCanPort::open(options);
      if (!port) return std::unexpected(port.error());
      return std::unique_ptr<CanPort>(std::move(*port));
    };
  }
  latencies_.reserve(config_.latency_samples);
}

CanSink::~CanSink() { stop(); }

void CanSink::note_problem(std::string text) {
  std::lock_guard lock(mutex_);
  last_problem_ = std::move(text);
}

bool CanSink::open_port() {
  auto port = opener_();
  if (!port) {
    std::lock_guard lock(mutex_);
    ++stats_.open_failures;
    stats_.connected = false;
    last_problem_ = port.error().message;
    return false;
  }
  lock_tx();
  const bool again = lost_device_ || port_ != nullptr;
  port_ = std::move(*port);
  lost_device_ = false;
  unlock_tx();
  std::lock_guard lock(mutex_);
  if (again || stats_.open_failures > 0) ++stats_.reopened;
  stats_.connected = true;
  return true;
}

Result<std::optional<std::string>> CanSink::start() {
  if (started_) return fail("CAN sink: already started");
  std::optional<std::string> problem;
  if (!open_port()) problem = last_problem();
  stop_requested_.store(false);
  try {
    thread_ = std::thread([this] { run(); });
  } catch (const std::system_error& e) {
    return fail(std::string("CAN sink: cannot start its thread: ") + e.what());
  }
  started_ = true;
  return problem;
}

void CanSink::stop() noexcept {
  stop_requested_.store(true);
  if (thread_.joinable()) thread_.join();
}

void CanSink::lock_tx() noexcept {
  while (busy_.exchange(true, std::memory_order_seq_cst)) std::this_thread::yield();
}

// Letting go of the flag on the service thread: a setpoint offered meanwhile goes out now.
void CanSink::unlock_tx() noexcept {
  busy_.store(false, std::memory_order_seq_cst);
  if (kick_.load(std::memory_order_seq_cst)) try_drain();
}

void CanSink::offer(const setpoint::Setpoint& setpoint) noexcept {
  mailbox_.offer(setpoint);
  last_offer_ns_.store(setpoint.made_ns, std::memory_order_relaxed);
  kick_.store(true, std::memory_order_seq_cst);
  try_drain();
}

// Sequentially consistent on kick_ and busy_ (Dekker): if this thread finds the flag taken, the
// holder's release of it comes later in the single total order, so the holder's look at kick_
// after letting go sees this setpoint and sends it — it cannot be left waiting for a timeout.
void CanSink::try_drain() noexcept {
  for (int round = 0; round < 2; ++round) {
    if (busy_.exchange(true, std::memory_order_seq_cst)) return;
    kick_.store(false, std::memory_order_seq_cst);
    drain_locked();
    busy_.store(false, std::memory_order_seq_cst);
    if (!kick_.load(std::memory_order_seq_cst)) return;
  }
}

void CanSink::remember_sent(const CanFrame& frame, const setpoint::Setpoint& setpoint) noexcept {
  const std::size_t n = sent_next_.fetch_add(1, std::memory_order_relaxed);
  SentRecord& r = sent_records_[n % kSentRecords];
  r.key.store(0, std::memory_order_relaxed);
  r.order.store(n + 1, std::memory_order_release);
  r.trigger_ns.store(setpoint.trigger_ns, std::memory_order_release);
  r.trigger_sequence.store(setpoint.trigger_sequence, std::memory_order_release);
  r.handed_ns.store(setpoint.made_ns, std::memory_order_release);
  r.setpoint_sequence.store(setpoint.sequence, std::memory_order_release);
  r.key.store(record_key(frame), std::memory_order_release);
}

void CanSink::drain_locked() noexcept {
  for (;;) {
    if (std::optional<setpoint::Setpoint> next = mailbox_.take()) {
      if (held_) {
        replaced_held_.fetch_add(1, std::memory_order_relaxed);
        replaced_since_heartbeat_.fetch_add(1, std::memory_order_relaxed);
      }
      held_ = next;
    }
    if (!held_) return;
    if (!port_ || lost_device_) {
      held_.reset();
      failed_.fetch_add(1, std::memory_order_relaxed);
      link_errors_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const std::int64_t now = monotonic_now_ns();
    if (held_->t_impact_ns < now) {  // its dart has landed: worthless to the robot now
      held_.reset();
      failed_.fetch_add(1, std::memory_order_relaxed);
      expired_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const CanFrame frame = encode_setpoint(setpoint_fields(*held_, now, setpoint_counter_), config_.ids.setpoint, config_.fd);
    // On record before the send: the kernel queues the frame's TX stamp during send(), and the
    // service thread may read it before send() has even returned here.
    remember_sent(frame, *held_);
    const SendResult r = port_->send(frame);
    switch (r.status) {
      case SendStatus::sent:
        setpoint_counter_ = static_cast<std::uint8_t>((setpoint_counter_ + 1) & 0x0F);
        held_.reset();
        sent_.fetch_add(1, std::memory_order_relaxed);
        link_down_.store(false, std::memory_order_relaxed);
        ever_sent_.store(true, std::memory_order_relaxed);
        continue;  // a newer one may have come meanwhile
      case SendStatus::queue_full:
        queue_full_.fetch_add(1, std::memory_order_relaxed);
        replaced_since_heartbeat_.fetch_add(1, std::memory_order_relaxed);
        return;  // held: retried by the service thread, or replaced by the next offer
      case SendStatus::no_device:
        lost_device_ = true;
        [[fallthrough]];
      case SendStatus::link_down:
      case SendStatus::error:
        // Not held: by the time the link is back a newer setpoint (or none) is what counts.
        held_.reset();
        failed_.fetch_add(1, std::memory_order_relaxed);
        link_errors_.fetch_add(1, std::memory_order_relaxed);
        link_down_.store(true, std::memory_order_relaxed);
        return;
    }
  }
}

setpoint::SinkCounters CanSink::counters() const noexcept {
  setpoint::SinkCounters c = mailbox_.counters();
  c.replaced += replaced_held_.load(std::memory_order_relaxed);
  c.failed = failed_.load(std::memory_order_relaxed);
  return c;
}

std::uint8_t CanSink::current_faults(std::int64_t now) const noexcept {
  std::uint8_t f = 0;
  if (link_down_.load(std::memory_order_relaxed) || !port_ || lost_device_) f |= fault::kLinkDown;
  if (bus_off_) f |= fault::kBusOff;
  if (error_passive_) f |= fault::kErrorPassive;
  if (!robot_.valid || now - robot_.received_ns > config_.robot_timeout_ns) f |= fault::kRobotSilent;
  if (robot_.valid && robot_.fields.state == RobotState::fault) f |= fault::kRobotFault;
  if (replaced_since_heartbeat_.load(std::memory_order_relaxed) != 0) f |= fault::kTxOverrun;
  return f;
}

void CanSink::send_heartbeat_locked(std::int64_t now) {
  HeartbeatFields h;
  h.counter = heartbeat_counter_;
  h.faults = current_faults(now);
  replaced_since_heartbeat_.store(0, std::memory_order_relaxed);
  if ((h.faults & (fault::kLinkDown | fault::kBusOff)) != 0) {
    h.state = TrackerState::fault;
  } else if (!ever_sent_.load(std::memory_order_relaxed) && last_offer_ns_.load() == 0) {
    h.state = TrackerState::starting;
  } else if (now - last_offer_ns_.load(std::memory_order_relaxed) < kTrackingHoldNs) {
    h.state = TrackerState::tracking;
  } else {
    h.state = TrackerState::idle;
  }
  const setpoint::SinkCounters c = counters();
  h.setpoints_sent = static_cast<std::uint16_t>(sent_.load());
  h.setpoints_lost = static_cast<std::uint16_t>((c.replaced + c.failed) & 0x0FFF);
  {
    std::lock_guard lock(mutex_);
    h.bus_errors = static_cast<std::uint16_t>(stats_.error_frames & 0x0FFF);
    stats_.faults = h.faults;
  }
  if (!port_ || lost_device_) return;
  const SendResult r = port_->send(encode_heartbeat(h, config_.ids.heartbeat));
  if (r.status == SendStatus::sent) {
    heartbeat_counter_ = static_cast<std::uint8_t>((heartbeat_counter_ + 1) & 0x0F);
    link_down_.store(false, std::memory_order_relaxed);  // the link carries frames again
    std::lock_guard lock(mutex_);
    ++stats_.heartbeats_sent;
  } else if (r.status == SendStatus::link_down) {
    link_down_.store(true, std::memory_order_relaxed);
  } else if (r.status == SendStatus::no_device) {
    lost_device_ = true;
  }
}

void CanSink::send_sim_clock_locked(std::int64_t now) {
  if (!port_ || lost_device_) return;
  SimClockFields s;
  s.counter = sim_clock_counter_;
  s.seed_low = static_cast<std::uint8_t>(config_.sim_seed & 0xFF);
  const std::int64_t send_ns = monotonic_now_ns();
  s.scene_time_us = (send_ns - config_.sim_epoch_ns) / 1000;
  (void)now;
  if (port_->send(encode_sim_clock(s, config_.ids.sim_clock)).status == SendStatus::sent) {
    sim_clock_counter_ = static_cast<std::uint8_t>((sim_clock_counter_ + 1) & 0x0F);
    std::lock_guard lock(mutex_);
    ++stats_.sim_clocks_sent;
  }
}

void CanSink::handle_received(const Received& r) {
  std::lock_guard lock(mutex_);
  if (r.is_error) {
    ++stats_.error_frames;
    if (r.event.bus_off) {
      bus_off_ = true;
      ++stats_.bus_off_events;
      last_problem_ = "CAN interface '" + config_.interface + "': bus-off";
    }
    if (r.event.restarted) {
      bus_off_ = false;
      ++stats_.restarts;
    }
    if (r.event.error_passive) error_passive_ = true;
    if (r.event.error_active) error_passive_ = false;
    return;
  }
  if (r.frame.id != config_.ids.robot_status) return;
  const auto decoded = decode_robot_status(r.frame, config_.ids.robot_status);
  if (!decoded) {
    ++stats_.robot_status_rejected;
    last_problem_ = "robot status rejected: " + describe(decoded.error());
    return;
  }
  int lost = 0;
  if (robot_counter_.check(decoded->counter, &lost) == CounterVerdict::skipped) stats_.robot_counter_skips += static_cast<std::uint64_t>(lost);
  ++stats_.robot_status_received;
  robot_.valid = true;
  robot_.fields = *decoded;
  robot_.received_ns = r.rx_ns;
}

void CanSink::handle_stamp(const TxStamp& s) {
  if (s.frame.id != config_.ids.setpoint || s.software_ns == 0) return;
  const std::uint64_t key = record_key(s.frame);
  // The oldest record with this key sent after the last one matched (see SentRecord).
  for (;;) {
    SentRecord* best = nullptr;
    std::uint64_t best_order = 0;
    for (SentRecord& r : sent_records_) {
      if (r.key.load(std::memory_order_acquire) != key) continue;
      const std::uint64_t order = r.order.load(std::memory_order_acquire);
      if (order > last_matched_order_ && (best == nullptr || order < best_order)) {
        best = &r;
        best_order = order;
      }
    }
    if (best == nullptr) break;
    setpoint::TransmitStamp stamp;
    stamp.trigger_ns = best->trigger_ns.load(std::memory_order_acquire);
    stamp.trigger_sequence = best->trigger_sequence.load(std::memory_order_acquire);
    stamp.handed_ns = best->handed_ns.load(std::memory_order_acquire);
    stamp.setpoint_sequence = best->setpoint_sequence.load(std::memory_order_acquire);
    if (best->key.load(std::memory_order_relaxed) != key || best->order.load(std::memory_order_relaxed) != best_order) {
      continue;  // overwritten meanwhile: look again
    }
    last_matched_order_ = best_order;
    stamp.transmit_ns = s.software_ns;
    stamp.hardware_stamp = s.hardware_ns != 0;
    {
      std::lock_guard lock(mutex_);
      ++stats_.tx_stamps;
      if (s.hardware_ns != 0) ++stats_.tx_hardware_stamps;
      if (stamp.trigger_ns != 0 && latencies_.size() < latencies_.capacity()) latencies_.push_back(s.software_ns - stamp.trigger_ns);
    }
    std::lock_guard lock(listener_mutex_);
    if (listener_ != nullptr) listener_->on_transmitted(stamp);
    return;
  }
  std::lock_guard lock(mutex_);
  ++stats_.tx_stamps_unmatched;
}

bool CanSink::set_transmit_listener(setpoint::TransmitListener* listener) noexcept {
  std::lock_guard lock(listener_mutex_);
  listener_ = listener;
  return true;
}

void CanSink::report_counts() noexcept {
  setpoint::TransmitCounts counts;
  counts.sent = sent_.load(std::memory_order_relaxed);
  {
    std::lock_guard lock(mutex_);
    counts.stamped = stats_.tx_stamps;
    counts.unmatched = stats_.tx_stamps_unmatched;
  }
  std::lock_guard lock(listener_mutex_);
  if (listener_ != nullptr) listener_->on_counts(counts);
}

void CanSink::run() noexcept {
  if (config_.on_thread_start) config_.on_thread_start();
  std::int64_t now = monotonic_now_ns();
  std::int64_t next_heartbeat = now;
  std::int64_t next_sim_clock = now;
  std::int64_t next_open = now + config_.reopen_period_ns;
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    now = monotonic_now_ns();
    if (!port_ || lost_device_) {
      if (port_) {  // the interface went away: close, and open again from scratch
        lock_tx();
        port_.reset();
        unlock_tx();
        note_problem("CAN interface '" + config_.interface + "' disappeared; reopening");
        std::lock_guard lock(mutex_);
        stats_.connected = false;
        next_open = now;
      }
      if (now >= next_open) {
        next_open = now + config_.reopen_period_ns;
        open_port();
      }
      if (!port_) {
        try_drain();  // counts what was offered meanwhile as failed
        const std::int64_t sleep_ns = std::min(next_open - now, kMaxWaitNs);
        std::this_thread::sleep_for(std::chrono::nanoseconds(std::max<std::int64_t>(sleep_ns, 1'000'000)));
        continue;
      }
    }
    std::int64_t deadline = std::min(next_heartbeat, now + kMaxWaitNs);
    if (config_.sim_clock) deadline = std::min(deadline, next_sim_clock);
    lock_tx();
    const bool holding = held_.has_value();
    unlock_tx();
    if (holding) deadline = std::min(deadline, now + config_.resend_period_ns);
    port_->wait(deadline - now);

    ReceiveStatus why = ReceiveStatus::empty;
    while (auto r = port_->receive(&why)) handle_received(*r);
    if (why == ReceiveStatus::no_device) {
      lock_tx();
      lost_device_ = true;
      unlock_tx();
    }
    while (auto s = port_->tx_stamp()) handle_stamp(*s);

    now = monotonic_now_ns();
    lock_tx();
    if (now >= next_heartbeat) {
      send_heartbeat_locked(now);
      next_heartbeat += config_.heartbeat_period_ns;
      if (next_heartbeat <= now) next_heartbeat = now + config_.heartbeat_period_ns;
    }
    if (config_.sim_clock && now >= next_sim_clock) {
      send_sim_clock_locked(now);
      next_sim_clock = now + config_.sim_clock_period_ns;
    }
    drain_locked();
    unlock_tx();
    report_counts();
  }
  // What the last round sent may still be stamped: read the stamps once more before leaving.
  if (port_ && !lost_device_) {
    while (auto s = port_->tx_stamp()) handle_stamp(*s);
  }
  report_counts();
}

CanSinkStats CanSink::stats() const {
  CanSinkStats s;
  {
    std::lock_guard lock(mutex_);
    s = stats_;
  }
  s.sent = sent_.load();
  s.queue_full = queue_full_.load();
  s.expired = expired_.load();
  s.link_errors = link_errors_.load();
  return s;
}

RobotStatusSnapshot CanSink::robot_status() const {
  std::lock_guard lock(mutex_);
  return robot_;
}

std::vector<std::int64_t> CanSink::trigger_to_tx_ns() const {
  std::lock_guard lock(mutex_);
  return latencies_;
}

std::string CanSink::last_problem() const {
  std::lock_guard lock(mutex_);
  return last_problem_;
}

}  // namespace dartcatch::can
