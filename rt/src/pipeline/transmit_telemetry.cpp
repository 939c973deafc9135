#include "dartcatch/rt/pipeline/transmit_telemetry.hpp"

#include <ctime>

namespace dartcatch::rt {

namespace {

std::uint64_t as_stamp(std::int64_t ns) { return ns > 0 ? static_cast<std::uint64_t>(ns) : 0; }

}  // namespace

void TransmitTelemetry::on_transmitted(const setpoint::TransmitStamp& stamp) noexcept {
  shm::CanTxStamp record;
  record.trigger_sequence = static_cast<std::uint64_t>(stamp.trigger_sequence);
  record.trigger_ns = as_stamp(stamp.trigger_ns);
  record.handed_ns = as_stamp(stamp.handed_ns);
  record.tx_ns = as_stamp(stamp.transmit_ns);
  record.setpoint_sequence = stamp.setpoint_sequence;
  if (stamp.hardware_stamp) record.flags |= shm::can_tx_flag_hardware;
  ring_.write(record);
}

void TransmitTelemetry::on_counts(const setpoint::TransmitCounts& counts) noexcept {
  counters_.setpoints_sent.store(counts.sent, std::memory_order_relaxed);
  counters_.stamped.store(counts.stamped, std::memory_order_relaxed);
  counters_.unmatched.store(counts.unmatched, std::memory_order_relaxed);
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  counters_.updated_ns.store(static_cast<std::uint64_t>(now.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(now.tv_nsec),
                             std::memory_order_release);
}

}  // namespace dartcatch::rt
