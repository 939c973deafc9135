#pragma once
// Stereo pairing with a bounded wait (docs/pipeline.md, "Pairing"): frames of one trigger from
// every camera are collected by trigger sequence; a trigger is released, in sequence order, when
// every camera's frame is there, or when the wait for a late partner runs out, or when a newer
// trigger is already complete (a partner that far behind is not coming in time). A frame that
// arrives after its trigger was released is counted and dropped. Fixed capacity, no allocation.
#include <array>
#include <cstdint>
#include <optional>

#include "dartcatch/rt/pipeline/detection_message.hpp"

namespace dartcatch::rt {

inline constexpr int kMaxCameras = 4;

struct PairedTrigger {
  std::int64_t trigger_sequence = 0;
  std::int64_t trigger_ns = 0;
  int cameras_present = 0;
  std::array<bool, kMaxCameras> present{};
  std::array<DetectionMessage, kMaxCameras> frames{};
};

struct PairingCounters {
  std::uint64_t released = 0;
  std::uint64_t released_partial = 0;   // released without every camera
  std::uint64_t late_frames_dropped = 0;  // arrived after their trigger was released
  std::uint64_t overflow_dropped = 0;   // more pending triggers than capacity: oldest dropped unprocessed
  std::uint64_t overflow_frames_dropped = 0;  // the frames those triggers held
  std::uint64_t duplicates_dropped = 0;
};

// What add() did with a frame.
enum class PairingAdd : std::uint8_t {
  added,
  late,       // its trigger was already released: dropped (counted in late_frames_dropped)
  duplicate,  // its trigger already has this camera's frame: dropped
  ignored,    // a camera index outside the pairing's
};

class StereoPairing {
 public:
  static constexpr int kPending = 16;

  StereoPairing(int cameras, std::int64_t max_wait_ns);

  // A frame arrived (at host time now_ns).
  PairingAdd add(const DetectionMessage& frame, std::int64_t now_ns);
  // The next trigger due for release at now_ns, oldest first; nullopt when none is due. The
  // returned reference is valid until the next add()/release().
  const PairedTrigger* next_due(std::int64_t now_ns);
  // Releases the trigger next_due() returned.
  void pop();
  // When the oldest pending trigger becomes due by timeout (for the caller's wait), or nullopt.
  std::optional<std::int64_t> next_deadline() const;

  const PairingCounters& counters() const { return counters_; }
  int pending() const { return count_; }

 private:
  struct Entry {
    PairedTrigger trigger;
    std::int64_t first_arrival_ns = 0;
  };
  int index_of(std::int64_t sequence) const;

  int cameras_;
  std::int64_t max_wait_ns_;
  std::array<Entry, kPending> entries_{};  // sorted by sequence, [0, count_)
  int count_ = 0;
  std::int64_t last_released_ = -1;
  PairingCounters counters_{};
};

}  // namespace dartcatch::rt
