#pragma once
// How the live pipeline splits frames between its detector workers, and when a worker's next
// frame arrives (used for its wake-ahead poll).
#include <cstdint>

namespace dartcatch::rt {

// Frame f = sequence * cameras + camera is worker f mod workers' (the capture side rings that
// worker, the worker detects exactly those frames).
constexpr int worker_of_frame(std::int64_t sequence, int camera, int cameras, int workers) {
  return static_cast<int>((static_cast<std::uint64_t>(sequence) * static_cast<std::uint64_t>(cameras) +
                           static_cast<std::uint64_t>(camera)) %
                          static_cast<std::uint64_t>(workers));
}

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
  // Triggers from the last own frame's to the next trigger with a frame of this worker's (any
  // camera: a lower bound). Within `workers` triggers there is always one.
  std::int64_t sequences_to_next_own() const {
    for (std::int64_t step = 1;; ++step) {
      for (int camera = 0; camera < cameras_; ++camera) {
        if (worker_of_frame(last_sequence_ + step, camera, cameras_, workers_) == worker_) return step;
      }
    }
  }
  int worker_, cameras_, workers_;
  std::int64_t last_sequence_ = -1, last_trigger_ns_ = 0, last_arrival_ns_ = 0, period_ns_ = 0;
};

}  // namespace dartcatch::rt
