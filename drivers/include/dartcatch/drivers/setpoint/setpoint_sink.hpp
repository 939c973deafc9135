#pragma once
// Where setpoints go: the simulated robot in-process, the CAN bus (can/can_sink.hpp). offer() is called
// on the tracker's real-time thread: it never blocks, allocates or throws. A newer setpoint
// replaces one still waiting — it never queues behind it.
#include <atomic>
#include <cstdint>
#include <optional>

#include "dartcatch/drivers/setpoint/setpoint.hpp"
#include "dartcatch/drivers/setpoint/transmit_listener.hpp"

namespace dartcatch::setpoint {

struct SinkCounters {
  std::uint64_t offered = 0;   // setpoints handed to the sink
  std::uint64_t replaced = 0;  // replaced by a newer one before being taken
  std::uint64_t failed = 0;    // the backend refused them (bus off, ...)
};

class SetpointSink {
 public:
  virtual ~SetpointSink() = default;
  virtual void offer(const Setpoint& setpoint) noexcept = 0;
  virtual SinkCounters counters() const noexcept = 0;
  // Where to report when setpoints left the host (nullptr: nowhere). Returns whether this sink
  // reports transmit times at all (the in-process sink does not). Not on the real-time path:
  // once the call returns, the previous listener is no longer called and may be destroyed.
  virtual bool set_transmit_listener(TransmitListener* listener) noexcept {
    (void)listener;
    return false;
  }
};

// A latest-value mailbox for a consumer in the same process (the simulated robot's thread):
// the writer never waits (seqlock); the reader takes the newest setpoint once.
class InProcessSink final : public SetpointSink {
 public:
  void offer(const Setpoint& setpoint) noexcept override;
  SinkCounters counters() const noexcept override;
  // Consumer side: the newest setpoint not taken yet, if any.
  std::optional<Setpoint> take() noexcept;
  // A setpoint is waiting that nobody has taken (or replaced) yet.
  bool pending() const noexcept { return unclaimed_version_.load(std::memory_order_acquire) != 0; }

 private:
  // Implementation (setpoint/in_process_sink.cpp): a seqlock over a copy of the setpoint.
  std::atomic<std::uint64_t> version_{0};    // odd while being written
  // The version of the stored setpoint while nobody has claimed it, 0 once claimed: the writer
  // (replaced) and the reader (taken) each try to claim it with one atomic operation, so every
  // setpoint is counted exactly once as taken or replaced.
  std::atomic<std::uint64_t> unclaimed_version_{0};
  std::atomic<std::uint64_t> words_[sizeof(Setpoint) / 8]{};
  std::atomic<std::uint64_t> offered_{0}, replaced_{0};
  static_assert(sizeof(Setpoint) % 8 == 0);
};

}  // namespace dartcatch::setpoint
