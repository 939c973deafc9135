#include "dartcatch/drivers/trigger/trigger_pump.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

namespace dartcatch::trigger {

TriggerPump::TriggerPump(TriggerSource& source, TriggerEventLog& log, TriggerPumpConfig config)
    : source_(source), log_(log), config_(std::move(config)) {}

TriggerPump::~TriggerPump() { stop(); }

std::vector<std::string> TriggerPump::start() {
  std::vector<std::string> warnings;
  if (running_.exchange(true)) return warnings;
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), config_.thread_name.substr(0, 15).c_str());
  if (config_.priority > 0) {
    sched_param p{};
    p.sched_priority = config_.priority;
    if (const int e = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &p); e != 0)
      warnings.push_back(config_.thread_name + ": SCHED_FIFO " + std::to_string(config_.priority) + " not permitted (" +
                         std::strerror(e) + "); normal priority");
  }
  if (!config_.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : config_.cpus) CPU_SET(c, &set);
    if (const int e = pthread_setaffinity_np(thread_.native_handle(), sizeof set, &set); e != 0)
      warnings.push_back(config_.thread_name + ": CPU affinity not permitted (" + std::strerror(e) + ")");
  }
  return warnings;
}

void TriggerPump::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
  drain();
}

void TriggerPump::drain() {
  TriggerEvent e;
  while (source_.poll_event(e)) {
    log_.record(e);  // an out-of-order event is refused and counted by the log
    drained_.fetch_add(1, std::memory_order_relaxed);
    if (config_.on_event) config_.on_event(e);
  }
}

void TriggerPump::run() {
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (running_.load(std::memory_order_relaxed)) {
    drain();
    // Absolute times: the pump keeps its rate however long one drain took.
    next.tv_nsec += config_.interval_ns;
    while (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
  }
}

}  // namespace dartcatch::trigger
