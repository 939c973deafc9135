#pragma once
// The setpoint sink's transmit stamps into a segment's CAN TX ring, for the latency profiler.
// The sink calls it on its own service thread (dc-can), which is therefore the ring's and the
// counts' only writer; the tracker thread never touches either. Wait-free: a ring write and a
// few atomic stores per call.
#include "dartcatch/drivers/setpoint/transmit_listener.hpp"
#include "dartcatch/shm/can_tx_ring.hpp"

namespace dartcatch::rt {

class TransmitTelemetry final : public setpoint::TransmitListener {
 public:
  TransmitTelemetry(shm::CanTxRing& ring, shm::CanTxCounters& counters) noexcept : ring_(ring), counters_(counters) {}

  void on_transmitted(const setpoint::TransmitStamp& stamp) noexcept override;
  void on_counts(const setpoint::TransmitCounts& counts) noexcept override;

 private:
  shm::CanTxRing& ring_;
  shm::CanTxCounters& counters_;
};

}  // namespace dartcatch::rt
