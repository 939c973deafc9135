// SimRobotThread: a fixed-rate loop on absolute deadlines, so the period does not drift with the
// time each step takes; a late wake-up skips the missed deadlines (counted) instead of running
// a burst of catch-up steps.
#include <bit>
#include <cerrno>
#include <ctime>
#include <string>
#include <system_error>

#include "dartcatch/drivers/sim/sim_robot_thread.hpp"

namespace dartcatch::sim {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_until(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}
}  // namespace

SimRobotThread::SimRobotThread(const RobotConfig& robot, std::vector<Throw> throws, std::int64_t epoch_ns,
                               setpoint::InProcessSink& sink, SimRobotThreadConfig config)
    : robot_(robot, throws, epoch_ns), sink_(sink), config_(std::move(config)) {
  capacity_ = throws.size();
  published_ = std::make_unique<ThrowOutcome[]>(capacity_);
  if (config_.period_ns <= 0) config_.period_ns = 1'000'000;
  publish_position(Eigen::Vector2d::Zero());
}

SimRobotThread::~SimRobotThread() { stop(); }

Result<void> SimRobotThread::start() {
  if (thread_.joinable()) return fail("simulated robot: start() called twice");
  stop_requested_.store(false, std::memory_order_relaxed);
  try {
    thread_ = std::thread([this] { run(); });
  } catch (const std::system_error& e) {
    return fail(std::string("simulated robot: cannot create its thread: ") + e.what());
  }
  return {};
}

void SimRobotThread::stop() noexcept {
  stop_requested_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void SimRobotThread::publish_position(const Eigen::Vector2d& p) noexcept {
  const std::uint64_t version = position_version_.load(std::memory_order_relaxed);
  position_version_.store(version + 1, std::memory_order_relaxed);
  // Release/acquire on the words instead of fences (which ThreadSanitizer cannot model).
  position_words_[0].store(std::bit_cast<std::uint64_t>(p.x()), std::memory_order_release);
  position_words_[1].store(std::bit_cast<std::uint64_t>(p.y()), std::memory_order_release);
  position_version_.store(version + 2, std::memory_order_release);
}

Eigen::Vector2d SimRobotThread::board_position() const {
  for (;;) {
    const std::uint64_t before = position_version_.load(std::memory_order_acquire);
    if (before & 1U) continue;
    const auto x = position_words_[0].load(std::memory_order_acquire);
    const auto y = position_words_[1].load(std::memory_order_acquire);
    if (position_version_.load(std::memory_order_relaxed) == before) {
      return {std::bit_cast<double>(x), std::bit_cast<double>(y)};
    }
  }
}

std::vector<ThrowOutcome> SimRobotThread::outcomes() const {
  const std::size_t n = done_.load(std::memory_order_acquire);
  return std::vector<ThrowOutcome>(published_.get(), published_.get() + n);
}

int SimRobotThread::catches() const { return catches_.load(std::memory_order_relaxed); }
std::size_t SimRobotThread::throws_done() const { return done_.load(std::memory_order_acquire); }
bool SimRobotThread::all_throws_done() const { return throws_done() == capacity_; }
std::uint64_t SimRobotThread::setpoints_taken() const { return setpoints_taken_.load(std::memory_order_relaxed); }
std::uint64_t SimRobotThread::overruns() const { return overruns_.load(std::memory_order_relaxed); }

void SimRobotThread::run() noexcept {
  if (config_.on_thread_start) config_.on_thread_start();
  const std::int64_t period = config_.period_ns;
  std::int64_t deadline = monotonic_ns();
  std::int64_t last_now = deadline;
  robot_.advance(deadline, std::nullopt);
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    deadline += period;
    sleep_until(deadline);
    const std::int64_t now = std::max(monotonic_ns(), last_now);
    last_now = now;
    if (now - deadline >= period) {
      const std::int64_t missed = (now - deadline) / period;
      overruns_.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
      deadline += missed * period;
    }
    const std::optional<setpoint::Setpoint> setpoint = sink_.take();
    if (setpoint) setpoints_taken_.fetch_add(1, std::memory_order_relaxed);
    robot_.advance(now, setpoint);

    // Publish the outcomes this step recorded (slots never change once published).
    const auto& recorded = robot_.outcomes();
    std::size_t done = done_.load(std::memory_order_relaxed);
    if (recorded.size() > done) {
      int caught = 0;
      for (; done < recorded.size() && done < capacity_; ++done) {
        published_[done] = recorded[done];
        caught += recorded[done].caught ? 1 : 0;
      }
      catches_.fetch_add(caught, std::memory_order_relaxed);
      done_.store(done, std::memory_order_release);
    }
    publish_position(robot_.board_position());
  }
}

}  // namespace dartcatch::sim
