#pragma once
// The byte layout of one frame-transport segment. Everything is at an offset from the segment
// base (never a pointer), so every process maps it at any address. Order:
//   SegmentHeader | reader table | reader rings | slot control | frame headers |
//   latest-state seqlock | telemetry ring | CAN TX ring | payloads (page aligned, one per slot)
#include <atomic>
#include <cstdint>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/can_tx_ring.hpp"

namespace dartcatch::shm {

inline constexpr std::uint64_t segment_magic = 0x4443534d46524d31ull;  // "DCSMFRM1"
inline constexpr std::uint32_t layout_version = 4;  // 2: CameraStreamCounters in the header; 3: StageTimestamps cameras/flags;
                                                    // 4: CAN TX ring and CanTxCounters
inline constexpr std::uint32_t max_readers_limit = 31;  // bit 31 of a slot's holders = producer

struct SegmentConfig {
  std::uint32_t slot_count = 16;
  std::uint32_t max_frame_bytes = 1 << 20;
  std::uint32_t max_readers = 8;
  std::uint32_t reader_ring_capacity = 16;  // power of two
  std::uint32_t telemetry_capacity = 1024;  // also the CAN TX ring's: at most one setpoint per trigger

  bool operator==(const SegmentConfig&) const = default;
};

// Checks the configuration itself (sizes, powers of two, limits).
Result<void> validate(const SegmentConfig& config);

struct SegmentLayout {
  std::uint64_t reader_table = 0, reader_rings = 0, reader_ring_stride = 0, slot_control = 0,
                frame_headers = 0, latest_state = 0, telemetry = 0, can_tx = 0, payloads = 0,
                payload_stride = 0, total_bytes = 0;
  bool operator==(const SegmentLayout&) const = default;
};

SegmentLayout compute_layout(const SegmentConfig& config);

enum class SegmentState : std::uint32_t { initialising = 0, live = 1, retired = 2 };

// Shared counters: the overflow policy's drops are visible to every process.
struct SegmentCounters {
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> pool_exhausted_drops{0};  // loan() found no free slot
  std::atomic<std::uint64_t> ring_full_drops{0};       // a reader's ring was full at publish
  std::atomic<std::uint64_t> reclaimed_slot_refs{0};   // references taken back from dead readers
  std::atomic<std::uint64_t> readers_reclaimed{0};
};

// The segment's camera, as its driver counts (camera::CameraCounters), copied in by the capture
// thread every refill (1 ms) so a profiler or monitor in another process sees the stream's health
// live. One writer; every field is a monotonic counter since the camera started.
struct CameraStreamCounters {
  std::atomic<std::uint64_t> frames{0};                      // delivered, complete or not
  std::atomic<std::uint64_t> incomplete{0};
  std::atomic<std::uint64_t> incomplete_missing_packets{0};  // of incomplete: packets missing
  std::atomic<std::uint64_t> incomplete_timeouts{0};         // of incomplete: closed by the frame timeout
  std::atomic<std::uint64_t> underruns{0};                   // frames lost: no queued buffer
  std::atomic<std::uint64_t> sensor_drops{0};                // frames the camera lost itself
  std::atomic<std::uint64_t> missing_packets{0};             // packets never received, after resends
  std::atomic<std::uint64_t> resent_packets{0};
  std::atomic<std::uint64_t> underrun_packets{0};            // packets that met no queued buffer
  std::atomic<std::uint64_t> window_changes{0};
  std::atomic<std::uint64_t> control_lost{0};
  std::atomic<std::uint64_t> reconnects{0};
  std::atomic<std::uint64_t> updated_ns{0};                  // host CLOCK_MONOTONIC of the last copy
};

struct alignas(64) SegmentHeader {
  std::uint64_t magic = 0;
  std::uint32_t layout_version = 0;
  std::uint32_t header_bytes = 0;
  // Sizes of the shared structs, so a process built with different types cannot attach.
  std::uint32_t frame_header_bytes = 0;
  std::uint32_t latest_state_bytes = 0;
  std::uint32_t telemetry_entry_bytes = 0;
  std::uint32_t can_tx_entry_bytes = 0;
  SegmentConfig config;
  SegmentLayout layout;
  std::uint64_t creation_id = 0;  // differs for every create(); readers notice a restart
  std::int32_t producer_pid = 0;
  std::atomic<SegmentState> state{SegmentState::initialising};
  alignas(64) std::atomic<std::uint32_t> active_reader_mask{0};
  alignas(64) std::atomic<std::uint64_t> free_list_head{0};  // (tag << 32) | slot index
  alignas(64) SegmentCounters counters;
  alignas(64) CameraStreamCounters camera;
  alignas(64) CanTxCounters can_tx;
};

// Fills the identity fields that attach() compares (not the state, ids or counters).
void write_identity(SegmentHeader& header, const SegmentConfig& config);

// Empty when `found` may be used by this process; otherwise a message naming every field that
// differs ("layout_version: segment has 2, this build expects 1").
Result<void> check_compatible(const SegmentHeader& found, std::uint64_t segment_bytes,
                              const SegmentConfig* expected_config);

}  // namespace dartcatch::shm
