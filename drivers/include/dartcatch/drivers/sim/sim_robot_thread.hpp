#pragma once
// The simulated robot's controller as a thread of its own, the way a real robot controller runs
// beside the appliance: every period (1 ms by default, absolute clock_nanosleep deadlines on
// CLOCK_MONOTONIC) it takes the newest setpoint from an InProcessSink and advances a
// SimulatedRobot to the current time. After start() the thread does not allocate; readers on
// other threads get snapshots without locks (outcomes are published one by one, the board
// position under a small seqlock).
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"
#include "dartcatch/drivers/sim/sim_robot.hpp"

namespace dartcatch::sim {

struct SimRobotThreadConfig {
  std::int64_t period_ns = 1'000'000;
  // Runs first on the new thread (the caller's chance to set its name, priority and CPU).
  std::function<void()> on_thread_start;
};

class SimRobotThread {
 public:
  // `sink` must outlive the thread. Throws are in scene time; scene time 0 is host `epoch_ns`.
  SimRobotThread(const RobotConfig& robot, std::vector<Throw> throws, std::int64_t epoch_ns,
                 setpoint::InProcessSink& sink, SimRobotThreadConfig config = {});
  ~SimRobotThread();  // stops
  SimRobotThread(const SimRobotThread&) = delete;
  SimRobotThread& operator=(const SimRobotThread&) = delete;

  // Fails when already started or when the thread cannot be created.
  Result<void> start();
  // Asks the thread to finish and joins it (within about one period). Idempotent.
  void stop() noexcept;

  // Snapshots, safe from any thread at any time.
  std::vector<ThrowOutcome> outcomes() const;  // recorded so far, in impact order
  int catches() const;
  std::size_t throws_done() const;             // outcomes recorded so far
  bool all_throws_done() const;
  Eigen::Vector2d board_position() const;
  std::uint64_t setpoints_taken() const;
  std::uint64_t overruns() const;  // periods the thread woke too late for and skipped

 private:
  void run() noexcept;
  void publish_position(const Eigen::Vector2d& p) noexcept;

  SimulatedRobot robot_;
  setpoint::InProcessSink& sink_;
  SimRobotThreadConfig config_;
  // Published outcomes: slot i is written once, before done_ passes i (release), never again.
  std::unique_ptr<ThrowOutcome[]> published_;
  std::size_t capacity_ = 0;
  std::atomic<std::size_t> done_{0};
  std::atomic<int> catches_{0};
  std::atomic<std::uint64_t> position_version_{0};  // odd while being written
  std::atomic<std::uint64_t> position_words_[2]{};
  std::atomic<std::uint64_t> setpoints_taken_{0}, overruns_{0};
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

}  // namespace dartcatch::sim
