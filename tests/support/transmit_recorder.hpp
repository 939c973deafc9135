#pragma once
// A setpoint::TransmitListener for tests: keeps every transmit stamp and the latest counts the
// sink reported (both on the sink's service thread, so under a mutex the test takes to read).
#include <mutex>
#include <vector>

#include "dartcatch/drivers/setpoint/transmit_listener.hpp"

namespace dartcatch::test {

class TransmitRecorder final : public setpoint::TransmitListener {
 public:
  void on_transmitted(const setpoint::TransmitStamp& stamp) noexcept override {
    std::lock_guard lock(mutex);
    stamps.push_back(stamp);
  }
  void on_counts(const setpoint::TransmitCounts& c) noexcept override {
    std::lock_guard lock(mutex);
    counts = c;
    ++count_calls;
  }
  std::mutex mutex;
  std::vector<setpoint::TransmitStamp> stamps;
  setpoint::TransmitCounts counts;
  int count_calls = 0;
};

}  // namespace dartcatch::test
