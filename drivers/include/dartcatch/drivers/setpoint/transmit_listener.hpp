#pragma once
// Told when a setpoint actually left the host: a sink whose backend learns that (the CAN sink:
// the kernel's transmit stamp of the setpoint's frame) reports each one here, on the sink's own
// service thread, and its counts once per service round. The pipeline implements it to put the
// stamps into shared memory for the latency profiler. Calls never come from the tracker's
// thread; an implementation must not block or allocate all the same (it runs beside the sink's
// sending).
#include <cstdint>

namespace dartcatch::setpoint {

struct TransmitStamp {
  std::int64_t trigger_sequence = 0;  // of the setpoint (Setpoint::trigger_sequence)
  std::int64_t trigger_ns = 0;        // Setpoint::trigger_ns
  std::int64_t handed_ns = 0;         // Setpoint::made_ns: when the tracker handed it to the sink
  std::int64_t transmit_ns = 0;       // host CLOCK_MONOTONIC when it left (kernel software stamp)
  std::uint32_t setpoint_sequence = 0;
  bool hardware_stamp = false;        // the adapter stamped it too (its own clock, not used here)
};

struct TransmitCounts {
  std::uint64_t sent = 0;       // setpoint frames the interface accepted
  std::uint64_t stamped = 0;    // of them with a transmit stamp (each one reported)
  std::uint64_t unmatched = 0;  // stamps whose frame was no longer on record (not reported)
};

class TransmitListener {
 public:
  virtual ~TransmitListener() = default;
  virtual void on_transmitted(const TransmitStamp& stamp) noexcept = 0;
  virtual void on_counts(const TransmitCounts& counts) noexcept = 0;
};

}  // namespace dartcatch::setpoint
