#pragma once
// Predicts when a detector worker's next frame arrives (used for its wake-ahead poll).
#include <cstdint>

namespace dartcatch::rt {

// When this worker's next frame will be there: frames come once per trigger period after their
// trigger, so the next one is due one period (or as many as the split skips) after this one
// arrived. Learned from the frames themselves, so it follows the trigger rate and each window
// size's transfer time; a wrong guess only costs the wake-up the guess was meant to save.
class OwnFrameClock {
 public:
  OwnFrameClock(int worker, int cameras, int workers) : worker_(worker), cameras_(cameras), workers_(workers) {}

  void saw(std::int64_t sequence, std::int64_t trigger_ns, std::int64_t arrived_ns) {
    if (last_sequence_ >= 0 && sequence > last_sequence_) {
      period_ns_ = (trigger_ns - last_trigger_ns_) / (sequence - last_sequence_);
    }
    last_sequence_ = sequence;
    last_trigger_ns_ = trigger_ns;
    last_arrival_ns_ = arrived_ns;
  }
  bool known() const { return period_ns_ > 0; }
  std::int64_t next_ns() const { return last_arrival_ns_ + period_ns_ * sequences_to_next_own(); }

 private:
  // Triggers from the last own frame's to the next one's (frame f = sequence * cameras +
  // camera is worker f mod workers'); the same camera as the last one: a lower bound.
  std::int64_t sequences_to_next_own() const {
    const std::int64_t f = last_sequence_ * cameras_;
    for (std::int64_t next = f + 1;; ++next) {
      if (next % workers_ == worker_ && next / cameras_ > last_sequence_) return next / cameras_ - last_sequence_;
    }
  }
  int worker_, cameras_, workers_;
  std::int64_t last_sequence_ = -1, last_trigger_ns_ = 0, last_arrival_ns_ = 0, period_ns_ = 0;
};


}  // namespace dartcatch::rt
