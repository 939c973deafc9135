// The USB trigger controller behind trigger::TriggerSource. One event thread owns everything
// libusb: the bulk IN transfers (always in flight while connected), the pings of the clock-sync
// fit, the start/stop requests the caller's thread hands over (so no callback ever races the
// fit), and unplug/replug. The caller's thread only sees the SPSC event queue and atomics.
#include <libusb.h>
#include <pthread.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "dartcatch/drivers/spsc_queue.hpp"
#include "dartcatch/firmware_host/usb_trigger.hpp"
#include "published.hpp"
#include "usb_link.hpp"

namespace dartcatch::firmware_host {
namespace {

namespace proto = protocol;
using detail::UsbContext;
using detail::UsbLink;
using detail::UsbMatch;
using detail::monotonic_ns;

constexpr std::size_t kQueueCapacity = 8192;   // events: 8 s at 1 kHz for a stalled reader
constexpr std::size_t kTransfers = 8;          // bulk IN transfers in flight, one packet each
constexpr int kBurstPings = 8;                 // at connect: an offset before the first event
constexpr std::int64_t kRetryNs = 200'000'000; // reconnect polling
constexpr auto kCommandTimeout = std::chrono::seconds(20);

Result<std::unique_ptr<UsbLink>> find_and_open(const UsbMatch& match) {
  auto context = UsbContext::create();
  if (!context) return fail(context.error().message);
  const auto seen = (*context)->scan(match);
  if (seen.empty()) return fail("usb trigger: no device " + detail::describe(match) + " present");
  if (seen.size() > 1) {
    std::string names;
    for (const auto& s : seen) names += (names.empty() ? "" : ", ") + ("serial '" + s.serial + "' at " + s.bus_port);
    return fail("usb trigger: " + std::to_string(seen.size()) + " devices " + detail::describe(match) + " present (" + names +
                "): name one by its serial");
  }
  return UsbLink::open(*context, seen[0]);
}

class UsbTrigger final : public trigger::TriggerSource {
 public:
  UsbTrigger(const UsbTriggerConfig& config, std::unique_ptr<UsbLink> link)
      : match_{config.vendor_id, config.product_id, config.serial}, queue_(kQueueCapacity),
        ping_period_ns_(static_cast<std::int64_t>(1e9 / config.ping_rate_hz)) {
    if (match_.serial.empty()) match_.serial = serial_of(link->where());
    name_ = "usb " + detail::describe(match_);
    // Arrivals by hotplug where libusb has it (a context of its own: a connection's context
    // dies with the connection), else by polling; both run while disconnected.
    if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
      if (auto watch = UsbContext::create()) {
        watch_ = *watch;
        if (libusb_hotplug_register_callback(watch_->get(), LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED, LIBUSB_HOTPLUG_NO_FLAGS,
                                             match_.vendor_id, match_.product_id, LIBUSB_HOTPLUG_MATCH_ANY, &UsbTrigger::on_arrived,
                                             this, nullptr) != LIBUSB_SUCCESS)
          watch_.reset();
      }
    }
    adopt(std::move(link));
    thread_ = std::thread([this] { run(); });
  }

  ~UsbTrigger() override {
    quit_.store(true);
    thread_.join();
  }

  const std::string& name() const override { return name_; }
  trigger::TriggerSourceKind kind() const override { return trigger::TriggerSourceKind::usb_controller; }

  Result<void> start(const trigger::TriggerSettings& settings) override {
    if (auto ok = trigger::validate(settings); !ok) return fail(name_ + ": " + ok.error().message);
    return hand_over(Command::start, settings);
  }

  void stop() override { (void)hand_over(Command::stop, {}); }

  bool poll_event(trigger::TriggerEvent& out) override {
    const auto e = queue_.pop();
    if (!e) return false;
    out = *e;
    events_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  trigger::TriggerStatus status() const override {
    trigger::TriggerStatus s;
    s.state = state_.load(std::memory_order_acquire);
    s.counters.events = events_.load(std::memory_order_relaxed);
    s.counters.overflow_dropped = overflow_dropped_.load(std::memory_order_relaxed);
    s.counters.sequence_gaps = sequence_gaps_.load(std::memory_order_relaxed);
    s.counters.late_pulses = late_pulses_.load(std::memory_order_relaxed);
    s.counters.disconnects = disconnects_.load(std::memory_order_relaxed);
    s.counters.reconnects = reconnects_.load(std::memory_order_relaxed);
    s.clock_sync = clock_.load();
    s.last_error = last_error_.load(std::memory_order_acquire);
    return s;
  }

 private:
  enum class Command { none, start, stop };

  static std::string serial_of(const std::string& where) {  // "1209:0001 serial X at 1-1"
    const auto a = where.find(" serial ");
    const auto b = where.rfind(" at ");
    return a == std::string::npos || b == std::string::npos || b < a + 8 ? "" : where.substr(a + 8, b - a - 8);
  }

  // --- caller's thread -----------------------------------------------------------------------
  Result<void> hand_over(Command command, const trigger::TriggerSettings& settings) {
    std::unique_lock lock(command_mutex_);
    command_ = command;
    command_settings_ = settings;
    command_result_.reset();
    if (!command_done_.wait_for(lock, kCommandTimeout, [&] { return command_result_.has_value(); })) {
      command_ = Command::none;
      return fail(name_ + ": the event thread did not answer within 20 s");
    }
    return *command_result_;
  }

  // --- event thread --------------------------------------------------------------------------
  void run() {
    pthread_setname_np(pthread_self(), "dc-usbtrg");
    std::int64_t next_ping = monotonic_ns();
    std::int64_t next_retry = 0;
    while (!quit_.load()) {
      serve_command();
      if (link_ && lost_) drop_link();
      if (!link_) {
        const std::int64_t now = monotonic_ns();
        if ((now >= next_retry || arrived_) && !failed_) {
          arrived_ = false;
          next_retry = now + kRetryNs;
          reconnect();
        } else if (watch_) {
          timeval tv{0, 10'000};
          libusb_handle_events_timeout_completed(watch_->get(), &tv, nullptr);
        } else {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        continue;
      }
      timeval tv{0, 5000};
      libusb_handle_events_timeout_completed(link_->context(), &tv, nullptr);
      const std::int64_t now = monotonic_ns();
      if (now >= next_ping) {
        ping_once();
        next_ping = std::max(next_ping + ping_period_ns_, now);
      }
    }
    drop_link();
  }

  void serve_command() {
    std::lock_guard lock(command_mutex_);
    if (command_ == Command::none) return;
    if (command_ == Command::start) {
      command_result_ = do_start(command_settings_, /*resume=*/false);
    } else {
      want_running_ = false;
      if (link_) {
        auto ok = link_->command(proto::Request::stop, stop_message());
        if (!ok) last_error_.store("usb trigger: the device refused STOP");
        state_.store(trigger::TriggerState::stopped, std::memory_order_release);
      }
      command_result_ = Result<void>{};
    }
    command_ = Command::none;
    command_done_.notify_all();
  }

  std::span<const std::uint8_t> stop_message() {
    const std::size_t n = proto::encode(proto::Stop{}, proto::Out(message_));
    return {message_.data(), n};
  }

  Result<void> do_start(const trigger::TriggerSettings& s, bool resume) {
    if (!link_) return fail(name_ + ": the device is disconnected");
    const proto::VersionReply& v = link_->version();
    proto::Configure c;
    const double period = std::round(1e9 / s.rate_hz);
    c.period_ns = static_cast<std::uint64_t>(period);
    if (s.pulse_width_ns > 0xFFFFFFFFll) return fail(name_ + ": pulse width " + std::to_string(s.pulse_width_ns) + " ns is above the protocol's 32-bit field");
    c.pulse_width_ns = static_cast<std::uint32_t>(s.pulse_width_ns);
    c.count = s.count;
    if (v.max_rate_hz != 0 && s.rate_hz > v.max_rate_hz)
      return fail(name_ + ": rate " + std::to_string(s.rate_hz) + " Hz is above the device's maximum of " + std::to_string(v.max_rate_hz) + " Hz");
    for (std::size_t i = 0; i < s.outputs.size(); ++i) {
      if (!s.outputs[i].enabled) continue;
      if (i >= v.outputs)
        return fail(name_ + ": output " + std::to_string(i) + " is enabled but the device has " + std::to_string(v.outputs) + " output(s)");
      if (s.outputs[i].offset_ns > 0xFFFFFFFFll || s.outputs[i].width_ns > 0xFFFFFFFFll)
        return fail(name_ + ": output " + std::to_string(i) + ": offset or width above the protocol's 32-bit field");
      c.enable_mask = static_cast<std::uint8_t>(c.enable_mask | (1u << i));
      c.outputs[i] = {static_cast<std::uint32_t>(s.outputs[i].offset_ns), static_cast<std::uint32_t>(s.outputs[i].width_ns)};
    }
    if (const auto e = proto::check(c); e != proto::ProtocolError::ok) return fail(name_ + ": " + proto::to_string(e));
    auto st = link_->status();
    if (!st) return fail(name_ + ": " + st.error().message);
    if (st->state == proto::DeviceState::running) {
      if (auto ok = link_->command(proto::Request::stop, stop_message()); !ok) return fail(name_ + ": " + ok.error().message);
    }
    std::size_t n = proto::encode(c, proto::Out(message_));
    if (auto ok = link_->command(proto::Request::configure, {message_.data(), n}); !ok) return fail(name_ + ": " + ok.error().message);
    // A new session per run: records of an earlier run still in a FIFO are recognised and skipped.
    session_ = static_cast<std::uint32_t>(monotonic_ns()) ^ (++runs_ << 24);
    expected_device_sequence_ = 0;
    if (!resume) next_sequence_ = 0;
    sequence_base_ = next_sequence_;
    session_open_ = true;
    n = proto::encode(proto::Start{session_}, proto::Out(message_));
    if (auto ok = link_->command(proto::Request::start, {message_.data(), n}); !ok) return fail(name_ + ": " + ok.error().message);
    settings_ = s;
    want_running_ = true;
    state_.store(trigger::TriggerState::running, std::memory_order_release);
    return {};
  }

  void ping_once() {
    auto x = link_->ping(ping_id_++);
    if (!x) {
      lost_ = true;  // a device that does not answer a ping is gone (or hung)
      return;
    }
    sync_.add(*x);
    publish_clock(x->host_recv_ns - x->host_send_ns);
  }

  void publish_clock(std::int64_t last_rtt) {
    const ClockFit& f = sync_.fit();
    trigger::ClockSyncStatus c;
    c.converged = f.converged;
    c.pings = f.exchanges;
    c.outliers = f.outliers;
    c.offset_ns = f.offset_ns;
    c.drift_ppm = f.drift * 1e6;
    c.residual_ns = f.residual_ns;
    c.last_ping_round_trip_ns = last_rtt;
    c.mapping_bound_ns = f.offset_bound_ns + f.drift_bound * static_cast<double>(f.window_ns);
    c.drift_bound_ppm = f.drift_bound * 1e6;
    clock_.store(c);
    uncertainty_ns_ = std::max<std::int64_t>(1, std::llround(f.residual_ns));
  }

  // A new link: transfers in flight, a burst of pings for a first offset.
  void adopt(std::unique_ptr<UsbLink> link) {
    link_ = std::move(link);
    lost_ = false;
    // Departures by hotplug where libusb has it; failing transfers and pings say it anyway.
    left_callback_registered_ =
        libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) &&
        libusb_hotplug_register_callback(link_->context(), LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT, LIBUSB_HOTPLUG_NO_FLAGS, match_.vendor_id,
                                         match_.product_id, LIBUSB_HOTPLUG_MATCH_ANY, &UsbTrigger::on_left, this,
                                         &left_callback_) == LIBUSB_SUCCESS;
    sync_.reset();
    for (int i = 0; i < kBurstPings && !lost_; ++i) ping_once();
    const int packet = link_->max_packet();
    for (std::size_t i = 0; i < kTransfers; ++i) {
      libusb_transfer* t = libusb_alloc_transfer(0);
      buffers_[i].assign(static_cast<std::size_t>(packet), 0);
      libusb_fill_bulk_transfer(t, link_->handle(), link_->endpoint_in(), buffers_[i].data(), packet, &UsbTrigger::on_transfer, this, 0);
      transfers_[i] = t;
      if (libusb_submit_transfer(t) == 0) {
        ++in_flight_;
      } else {
        lost_ = true;
      }
    }
  }

  void drop_link() {
    if (!link_) return;
    for (libusb_transfer* t : transfers_)
      if (t != nullptr) libusb_cancel_transfer(t);
    // Let every callback run (cancelled or failed) before the transfers are freed.
    const std::int64_t give_up = monotonic_ns() + 2'000'000'000;
    while (in_flight_ > 0 && monotonic_ns() < give_up) {
      timeval tv{0, 10'000};
      libusb_handle_events_timeout_completed(link_->context(), &tv, nullptr);
    }
    for (libusb_transfer*& t : transfers_) {
      if (t != nullptr && in_flight_ == 0) libusb_free_transfer(t);
      t = nullptr;  // on a time-out the transfer is leaked rather than freed under libusb
    }
    in_flight_ = 0;
    if (left_callback_registered_) libusb_hotplug_deregister_callback(link_->context(), left_callback_);
    left_callback_registered_ = false;
    link_.reset();
    session_open_ = false;  // until the next START on the next connection
    if (!quit_.load()) {
      disconnects_.fetch_add(1, std::memory_order_relaxed);
      state_.store(trigger::TriggerState::disconnected, std::memory_order_release);
      last_error_.store("usb trigger: the device went away; reconnecting", std::memory_order_release);
    }
  }

  void reconnect() {
    auto link = find_and_open(match_);
    if (!link) {
      if (link.error().message.find("protocol version") != std::string::npos) {
        failed_ = true;
        state_.store(trigger::TriggerState::failed, std::memory_order_release);
        last_error_.store("usb trigger: the replugged device speaks another protocol version", std::memory_order_release);
      }
      return;
    }
    adopt(std::move(*link));
    if (lost_) return;
    reconnects_.fetch_add(1, std::memory_order_relaxed);
    if (!want_running_) {
      state_.store(trigger::TriggerState::stopped, std::memory_order_release);
      last_error_.store("", std::memory_order_release);
      return;
    }
    if (auto ok = do_start(settings_, /*resume=*/true); !ok) {
      lost_ = true;  // try again on the next round
      last_error_.store("usb trigger: the replugged device refused the restart", std::memory_order_release);
      return;
    }
    last_error_.store("", std::memory_order_release);
  }

  static int LIBUSB_CALL on_left(libusb_context*, libusb_device* device, libusb_hotplug_event, void* user) {
    auto* self = static_cast<UsbTrigger*>(user);
    if (self->link_ && device == libusb_get_device(self->link_->handle())) self->lost_ = true;
    return 0;
  }

  static int LIBUSB_CALL on_arrived(libusb_context*, libusb_device*, libusb_hotplug_event, void* user) {
    static_cast<UsbTrigger*>(user)->arrived_ = true;
    return 0;
  }

  static void LIBUSB_CALL on_transfer(libusb_transfer* t) {
    auto* self = static_cast<UsbTrigger*>(t->user_data);
    --self->in_flight_;
    if (t->status == LIBUSB_TRANSFER_COMPLETED) {
      self->on_records(t->buffer, static_cast<std::size_t>(t->actual_length));
      if (!self->lost_ && libusb_submit_transfer(t) == 0) {
        ++self->in_flight_;
        return;
      }
    }
    if (t->status != LIBUSB_TRANSFER_CANCELLED) self->lost_ = true;
  }

  void on_records(const std::uint8_t* data, std::size_t size) {
    for (std::size_t at = 0; at + proto::kEventRecordSize <= size; at += proto::kEventRecordSize) {
      proto::EventRecord r;
      if (proto::decode(proto::In(data + at, proto::kEventRecordSize), r) != proto::ProtocolError::ok) {
        last_error_.store("usb trigger: malformed event record (dropped; a sequence gap will count it)", std::memory_order_release);
        continue;
      }
      // Not of the current run: an earlier run's, or sent before this connection's START (a FIFO
      // the device filled before the unplug and flushed after the replug).
      if (!session_open_ || r.session != session_ || r.sequence < expected_device_sequence_) continue;
      if (r.sequence > expected_device_sequence_)
        sequence_gaps_.fetch_add(r.sequence - expected_device_sequence_, std::memory_order_relaxed);
      expected_device_sequence_ = r.sequence + 1;
      if (r.flags & proto::kEventLate) late_pulses_.fetch_add(1, std::memory_order_relaxed);
      trigger::TriggerEvent e;
      e.sequence = static_cast<std::int64_t>(sequence_base_ + r.sequence);
      e.device_ns = r.device_ns;
      e.host_ns = sync_.fit().to_host(r.device_ns);
      e.uncertainty_ns = uncertainty_ns_;
      e.source = trigger::TriggerSourceKind::usb_controller;
      e.quality = trigger::TimestampQuality::device_mapped;
      next_sequence_ = sequence_base_ + r.sequence + 1;
      if (!queue_.push(e)) overflow_dropped_.fetch_add(1, std::memory_order_relaxed);
      if (r.flags & proto::kEventLast) {
        want_running_ = false;
        state_.store(trigger::TriggerState::stopped, std::memory_order_release);
      }
    }
    if (size % proto::kEventRecordSize != 0)
      last_error_.store("usb trigger: a bulk packet was not whole event records", std::memory_order_release);
  }

  UsbMatch match_;
  std::string name_;
  dartcatch::detail::SpscQueue<trigger::TriggerEvent> queue_;
  std::int64_t ping_period_ns_;

  // Read by status() on any thread.
  std::atomic<trigger::TriggerState> state_{trigger::TriggerState::stopped};
  std::atomic<std::uint64_t> events_{0}, overflow_dropped_{0}, sequence_gaps_{0}, late_pulses_{0}, disconnects_{0}, reconnects_{0};
  detail::Published<trigger::ClockSyncStatus> clock_;
  std::atomic<const char*> last_error_{""};
  std::atomic<bool> quit_{false};

  // Hand-over of start/stop to the event thread.
  std::mutex command_mutex_;
  std::condition_variable command_done_;
  Command command_ = Command::none;
  trigger::TriggerSettings command_settings_;
  std::optional<Result<void>> command_result_;

  // Event thread only.
  std::unique_ptr<UsbLink> link_;
  std::shared_ptr<UsbContext> watch_;  // hotplug arrivals (null: libusb has no hotplug)
  libusb_hotplug_callback_handle left_callback_ = 0;
  bool left_callback_registered_ = false;
  bool arrived_ = false;
  bool lost_ = false;
  bool failed_ = false;
  bool want_running_ = false;
  trigger::TriggerSettings settings_;
  ClockSync sync_;
  std::int64_t uncertainty_ns_ = 1;
  std::uint16_t ping_id_ = 0;
  std::uint32_t session_ = 0;
  bool session_open_ = false;
  std::uint32_t runs_ = 0;
  std::uint64_t expected_device_sequence_ = 0;
  std::uint64_t sequence_base_ = 0;
  std::uint64_t next_sequence_ = 0;
  std::array<libusb_transfer*, kTransfers> transfers_{};
  std::array<std::vector<std::uint8_t>, kTransfers> buffers_;
  int in_flight_ = 0;
  std::array<std::uint8_t, proto::kMaxMessageSize> message_{};
  std::thread thread_;
};

}  // namespace

Result<std::unique_ptr<trigger::TriggerSource>> open_usb_trigger(const UsbTriggerConfig& config) {
  if (!std::isfinite(config.ping_rate_hz) || config.ping_rate_hz <= 0.0 || config.ping_rate_hz > 1000.0)
    return fail("usb trigger: ping rate " + std::to_string(config.ping_rate_hz) + " Hz must be in (0, 1000]");
  auto link = find_and_open(UsbMatch{config.vendor_id, config.product_id, config.serial});
  if (!link) return fail(link.error().message);
  return std::unique_ptr<trigger::TriggerSource>(new UsbTrigger(config, std::move(*link)));
}

Result<std::vector<UsbTriggerInfo>> list_usb_triggers(const UsbTriggerConfig& match) {
  auto context = UsbContext::create();
  if (!context) return fail(context.error().message);
  std::vector<UsbTriggerInfo> out;
  for (const auto& seen : (*context)->scan(UsbMatch{match.vendor_id, match.product_id, match.serial})) {
    UsbTriggerInfo info{match.vendor_id, match.product_id, seen.serial, seen.product, seen.bus_port, 0, seen.open_error};
    if (seen.open_error.empty()) {
      auto link = UsbLink::open(*context, seen);
      if (link) {
        info.protocol_version = (*link)->version().protocol_version;
        info.firmware = (*link)->version().firmware.data();
      } else {
        // Still say which version a refused device speaks: ask it without the version check.
        libusb_device_handle* h = nullptr;
        if (libusb_open(seen.device, &h) == 0) {
          for (int i = 0; i < 4 && info.protocol_version == 0; ++i) {
            if (libusb_claim_interface(h, i) != 0) continue;
            if (auto v = detail::read_version(h, i)) {
              info.protocol_version = v->protocol_version;
              info.firmware = v->firmware.data();
            }
            libusb_release_interface(h, i);
          }
          libusb_close(h);
        }
        if (info.protocol_version == 0) info.firmware = link.error().message;
      }
    }
    out.push_back(info);
  }
  return out;
}

}  // namespace dartcatch::firmware_host
