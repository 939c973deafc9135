#pragma once
// Drains a trigger source into a TriggerEventLog on a thread of its own, every `interval_ns`,
// so the log holds each pulse within a fraction of a millisecond of the source having it —
// before the frames it exposed arrive (they need at least exposure + readout). The cameras'
// drivers and the pipeline read the log; nothing else polls the source.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "dartcatch/drivers/trigger/trigger_event_log.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::trigger {

struct TriggerPumpConfig {
  std::int64_t interval_ns = 500'000;
  int priority = 0;            // SCHED_FIFO priority (0: normal); not permitted -> a warning
  std::vector<int> cpus;       // affinity (empty: any)
  std::string thread_name = "dc-trigger";
  // Called on the pump thread for every event after it is logged (the monitor prints them);
  // must not block for long.
  std::function<void(const TriggerEvent&)> on_event;
};

class TriggerPump {
 public:
  TriggerPump(TriggerSource& source, TriggerEventLog& log, TriggerPumpConfig config = {});
  ~TriggerPump();
  TriggerPump(const TriggerPump&) = delete;
  TriggerPump& operator=(const TriggerPump&) = delete;

  // Starts the thread (the source is started by its owner). Returns warnings of the thread's
  // placement (priority or CPUs not permitted).
  std::vector<std::string> start();
  // Drains what is left, then joins the thread.
  void stop();
  std::uint64_t drained() const { return drained_.load(std::memory_order_relaxed); }

 private:
  void run();
  void drain();

  TriggerSource& source_;
  TriggerEventLog& log_;
  TriggerPumpConfig config_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> drained_{0};
};

}  // namespace dartcatch::trigger
