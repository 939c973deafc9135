#pragma once
// The GPIO trigger source behind open_gpio_trigger(): set-up (start/stop, line requests) in
// gpio_trigger_source.cpp, the pulse thread in gpio_pulse_thread.cpp.
#include <gpiod.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dartcatch/drivers/spsc_queue.hpp"
#include "dartcatch/drivers/trigger/gpio_edge_matcher.hpp"
#include "dartcatch/drivers/trigger/gpio_trigger.hpp"
#include "trigger/gpio_chip.hpp"

namespace dartcatch::trigger::gpio {

// Events waiting for poll_event(): 40 s at 100 Hz. A reader slower than that loses the newest.
inline constexpr std::size_t kEventQueueCapacity = 4096;
// One sigma given to a read-back edge's kernel timestamp: the kernel stamps the edge in its
// interrupt handler; interrupt latency on the target is assumed to stay within this (not
// measured here: there is no real GPIO hardware on the development machine).
inline constexpr std::int64_t kEdgeStampSigmaNs = 5'000;

class GpioTriggerSource final : public GpioTrigger, private GpioEdgeMatcher::Sink {
 public:
  GpioTriggerSource(GpioTriggerConfig config, Chip chip, gpiod_line* output, gpiod_line* input, int stop_fd);
  ~GpioTriggerSource() override;
  GpioTriggerSource(const GpioTriggerSource&) = delete;
  GpioTriggerSource& operator=(const GpioTriggerSource&) = delete;

  const std::string& name() const override { return name_; }
  TriggerSourceKind kind() const override { return TriggerSourceKind::gpio; }
  Result<void> start(const TriggerSettings& settings) override;
  void stop() override;
  bool poll_event(TriggerEvent& out) override;
  TriggerStatus status() const override;
  std::vector<std::string> take_warnings() override;

 private:
  // The pulse thread (gpio_pulse_thread.cpp).
  void run(TriggerSettings settings);
  void set_up_thread();
  bool wait_until(std::int64_t deadline_ns);  // false: stop() asked
  void read_edges();
  bool set_line(int value, const char* failure);
  void push(const TriggerEvent& event);
  void matched(std::uint64_t sequence, std::int64_t edge_ns, std::int64_t commanded_ns) override;
  void missing(std::uint64_t sequence) override;

  void warn(std::string message);
  void release_lines();
  void join();

  GpioTriggerConfig config_;
  Chip chip_;
  gpiod_line* output_;
  gpiod_line* input_;  // nullptr: no read-back
  int stop_fd_;        // eventfd: stop() wakes the pulse thread out of its waits
  std::string name_;
  bool lines_requested_ = false;

  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> thread_ready_{false};
  std::optional<GpioEdgeMatcher> matcher_;  // the pulse thread's, while it runs

  detail::SpscQueue<TriggerEvent> queue_{kEventQueueCapacity};
  std::atomic<TriggerState> state_{TriggerState::stopped};
  std::atomic<const char*> last_error_{""};
  std::atomic<std::uint64_t> events_{0};
  std::atomic<std::uint64_t> overflow_dropped_{0};
  std::atomic<std::uint64_t> sequence_gaps_{0};
  std::atomic<std::uint64_t> late_pulses_{0};
  std::atomic<std::uint64_t> spurious_edges_{0};

  std::mutex warnings_mutex_;
  std::vector<std::string> warnings_;
};

}  // namespace dartcatch::trigger::gpio
