#include "dartcatch/rt/pipeline/stereo_pairing.hpp"

#include <algorithm>

namespace dartcatch::rt {

StereoPairing::StereoPairing(int cameras, std::int64_t max_wait_ns)
    : cameras_(std::clamp(cameras, 1, kMaxCameras)), max_wait_ns_(std::max<std::int64_t>(max_wait_ns, 0)) {}

int StereoPairing::index_of(std::int64_t sequence) const {
  for (int i = 0; i < count_; ++i) {
    if (entries_[i].trigger.trigger_sequence == sequence) return i;
  }
  return -1;
}

PairingAdd StereoPairing::add(const DetectionMessage& frame, std::int64_t now_ns) {
  if (frame.camera < 0 || frame.camera >= cameras_) return PairingAdd::ignored;
  if (frame.trigger_sequence <= last_released_) {
    ++counters_.late_frames_dropped;
    return PairingAdd::late;
  }
  int at = index_of(frame.trigger_sequence);
  if (at < 0) {
    if (count_ == kPending) {
      // More triggers in flight than the table holds: the oldest goes now, as it is.
      ++counters_.overflow_dropped;
      counters_.overflow_frames_dropped += static_cast<std::uint64_t>(entries_[0].trigger.cameras_present);
      pop();
    }
    // Insert keeping the table sorted by sequence (frames arrive nearly in order).
    at = count_;
    while (at > 0 && entries_[at - 1].trigger.trigger_sequence > frame.trigger_sequence) {
      entries_[at] = entries_[at - 1];
      --at;
    }
    Entry& e = entries_[at];
    e = Entry{};
    e.trigger.trigger_sequence = frame.trigger_sequence;
    e.trigger.trigger_ns = frame.times.trigger_ns;
    e.first_arrival_ns = now_ns;
    ++count_;
  }
  PairedTrigger& t = entries_[at].trigger;
  const auto c = static_cast<std::size_t>(frame.camera);
  if (t.present[c]) {
    ++counters_.duplicates_dropped;
    return PairingAdd::duplicate;
  }
  t.present[c] = true;
  t.frames[c] = frame;
  ++t.cameras_present;
  return PairingAdd::added;
}

const PairedTrigger* StereoPairing::next_due(std::int64_t now_ns) {
  if (count_ == 0) return nullptr;
  const Entry& oldest = entries_[0];
  if (oldest.trigger.cameras_present == cameras_) return &oldest.trigger;
  if (now_ns - oldest.first_arrival_ns >= max_wait_ns_) return &oldest.trigger;
  for (int i = 1; i < count_; ++i) {
    if (entries_[i].trigger.cameras_present == cameras_) return &oldest.trigger;
  }
  return nullptr;
}

void StereoPairing::pop() {
  if (count_ == 0) return;
  const PairedTrigger& t = entries_[0].trigger;
  ++counters_.released;
  if (t.cameras_present < cameras_) ++counters_.released_partial;
  last_released_ = t.trigger_sequence;
  for (int i = 1; i < count_; ++i) entries_[i - 1] = entries_[i];
  --count_;
}

std::optional<std::int64_t> StereoPairing::next_deadline() const {
  if (count_ == 0) return std::nullopt;
  return entries_[0].first_arrival_ns + max_wait_ns_;
}

}  // namespace dartcatch::rt
