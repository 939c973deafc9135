#pragma once
// A setpoint sink in front of another: keeps a copy of every setpoint offered, in order, up to
// a capacity fixed at construction, and passes each on unchanged. What the robot was told, for
// a test to compare (the HIL test: live against an offline replay). offer() runs on the
// tracker's thread: no allocation, no lock; beyond the capacity a setpoint is still passed on,
// and counted as not kept. Read recorded() once the writer has stopped (its thread joined).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"

namespace dartcatch::setpoint {

class RecordingSink final : public SetpointSink {
 public:
  RecordingSink(SetpointSink& next, std::size_t capacity) : next_(next), kept_(capacity) {}

  void offer(const Setpoint& setpoint) noexcept override {
    if (count_ < kept_.size()) {
      kept_[count_++] = setpoint;
    } else {
      ++not_kept_;
    }
    next_.offer(setpoint);
  }
  SinkCounters counters() const noexcept override { return next_.counters(); }
  // Transmit stamps are the next sink's to report (the CAN sink's).
  bool set_transmit_listener(TransmitListener* listener) noexcept override { return next_.set_transmit_listener(listener); }

  std::span<const Setpoint> recorded() const { return {kept_.data(), count_}; }
  std::uint64_t not_kept() const { return not_kept_; }  // offered beyond the capacity
  std::size_t capacity() const { return kept_.size(); }

 private:
  SetpointSink& next_;
  std::vector<Setpoint> kept_;  // sized (and its pages touched) at construction
  std::size_t count_ = 0;
  std::uint64_t not_kept_ = 0;
};

}  // namespace dartcatch::setpoint
