#pragma once
// The CAN transmit timestamps of setpoint frames, for the latency profiler: one record per
// setpoint frame the kernel stamped, keyed by the trigger sequence of the setpoint's newest
// frame, and the sink's counts beside them. Written by one thread: the CAN sink's service
// thread (dc-can), which is where the kernel's stamps are read (MSG_ERRQUEUE). A ring of its
// own rather than a field of StageTimestamps: the tracker has written its trigger's record
// before the stamp exists, and a second writer in the tracker's ring would break its
// single-writer seqlock.
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "dartcatch/shm/overwrite_ring.hpp"

namespace dartcatch::shm {

enum CanTxFlag : std::uint32_t {
  can_tx_flag_hardware = 1u << 0,  // the adapter stamped it too (its own clock: not used for latency)
};

// Times: CLOCK_MONOTONIC ns, 0 = unknown.
struct CanTxStamp {
  std::uint64_t trigger_sequence = 0;  // Setpoint::trigger_sequence: joins StageTimestamps::frame_sequence
  std::uint64_t trigger_ns = 0;        // Setpoint::trigger_ns (the trigger's host time)
  std::uint64_t handed_ns = 0;         // Setpoint::made_ns: the tracker handed it to the sink
  std::uint64_t tx_ns = 0;             // the kernel's software transmit stamp of its frame
  std::uint32_t setpoint_sequence = 0;
  std::uint32_t flags = 0;             // CanTxFlag bits
};
static_assert(std::is_trivially_copyable_v<CanTxStamp>);

using CanTxRing = OverwriteRing<CanTxStamp>;

// In the segment header. `active` is set once by the pipeline when its sink reports transmit
// stamps (setpoints: can); the counts are copied in by the sink's service thread every round.
struct CanTxCounters {
  std::atomic<std::uint32_t> active{0};
  std::atomic<std::uint64_t> setpoints_sent{0};  // setpoint frames the interface accepted
  std::atomic<std::uint64_t> stamped{0};         // of them matched to a transmit stamp: one record each
  std::atomic<std::uint64_t> unmatched{0};       // stamps whose frame was no longer on record (no record)
  std::atomic<std::uint64_t> updated_ns{0};      // CLOCK_MONOTONIC of the last copy
};

}  // namespace dartcatch::shm
