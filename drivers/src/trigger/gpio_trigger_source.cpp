// Set-up side of the GPIO trigger: finding chip and lines, requesting them at start(),
// releasing them at stop(), the counters; the pulse thread itself is gpio_pulse_thread.cpp.
#include "trigger/gpio_trigger_source.hpp"

#include <sched.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "dartcatch/drivers/trigger/gpio_config_checks.hpp"

namespace dartcatch::trigger {

namespace gpio {

namespace {

std::string source_name(gpiod_chip* chip, const GpioTriggerConfig& c) {
  std::string n = "gpio " + std::string(gpiod_chip_name(chip)) + ":" + c.output_line;
  if (!c.input_line.empty()) n += " read-back " + c.input_line;
  return n;
}

}  // namespace

GpioTriggerSource::GpioTriggerSource(GpioTriggerConfig config, Chip chip, gpiod_line* output, gpiod_line* input, int stop_fd)
    : config_(std::move(config)), chip_(std::move(chip)), output_(output), input_(input), stop_fd_(stop_fd),
      name_(source_name(chip_.get(), config_)) {}

GpioTriggerSource::~GpioTriggerSource() {
  stop();
  close(stop_fd_);
}

Result<void> GpioTriggerSource::start(const TriggerSettings& settings) {
  if (state_.load() == TriggerState::running) return fail(name_ + ": already running (stop() it first)");
  join();
  release_lines();
  if (auto s = check_gpio_settings(settings, name_); !s) return s;
  if (config_.priority < 0 || config_.priority > 99)
    return fail(name_ + ": priority " + std::to_string(config_.priority) + " is not a SCHED_FIFO priority (1-99, or 0 for normal)");
  for (int cpu : config_.cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE)
      return fail(name_ + ": cpus: CPU " + std::to_string(cpu) + " is out of range (0-" + std::to_string(CPU_SETSIZE - 1) + ")");
  }
  if (auto r = request_output(chip_.get(), output_, config_.consumer); !r) return r;
  lines_requested_ = true;
  if (input_ != nullptr) {
    if (auto r = request_rising_edges(chip_.get(), input_, config_.consumer); !r) {
      release_lines();
      return r;
    }
  }
  std::uint64_t drained = 0;
  while (read(stop_fd_, &drained, sizeof drained) > 0) {
  }
  stop_requested_.store(false);
  thread_ready_.store(false);
  last_error_.store("");
  state_.store(TriggerState::running);
  try {
    thread_ = std::thread(&GpioTriggerSource::run, this, settings);
  } catch (const std::system_error& e) {
    state_.store(TriggerState::stopped);
    release_lines();
    return fail(name_ + ": cannot start the pulse thread: " + e.what());
  }
  // The thread's own set-up (priority, affinity) is done before start() returns, so its
  // warnings are there for take_warnings() at once.
  thread_ready_.wait(false);
  return {};
}

void GpioTriggerSource::stop() {
  stop_requested_.store(true);
  const std::uint64_t one = 1;
  if (write(stop_fd_, &one, sizeof one) < 0) {
    // The eventfd's counter is full only after 2^64-2 writes; the flag above still stops the thread.
  }
  join();
  release_lines();
  if (state_.load() == TriggerState::running) state_.store(TriggerState::stopped);
}

void GpioTriggerSource::join() {
  if (thread_.joinable()) thread_.join();
}

void GpioTriggerSource::release_lines() {
  if (!lines_requested_) return;
  gpiod_line_release(output_);
  if (input_ != nullptr && gpiod_line_is_requested(input_)) gpiod_line_release(input_);
  lines_requested_ = false;
}

bool GpioTriggerSource::poll_event(TriggerEvent& out) {
  const std::optional<TriggerEvent> e = queue_.pop();
  if (!e) return false;
  out = *e;
  return true;
}

TriggerStatus GpioTriggerSource::status() const {
  TriggerStatus s;
  s.state = state_.load();
  s.counters.events = events_.load();
  s.counters.overflow_dropped = overflow_dropped_.load();
  s.counters.sequence_gaps = sequence_gaps_.load();
  s.counters.late_pulses = late_pulses_.load();
  s.counters.spurious_edges = spurious_edges_.load();
  s.last_error = last_error_.load();
  return s;
}

std::vector<std::string> GpioTriggerSource::take_warnings() {
  const std::lock_guard lock(warnings_mutex_);
  std::vector<std::string> out;
  out.swap(warnings_);
  return out;
}

void GpioTriggerSource::warn(std::string message) {
  const std::lock_guard lock(warnings_mutex_);
  warnings_.push_back(std::move(message));
}

}  // namespace gpio

Result<std::unique_ptr<TriggerSource>> open_gpio_trigger(const GpioTriggerConfig& config) {
  auto chip = gpio::open_chip(config.chip);
  if (!chip) return std::unexpected(chip.error());
  const std::string where = gpio::describe(chip->get());
  auto output = gpio::find_line(chip->get(), config.output_line, "output_line");
  if (!output) return std::unexpected(output.error());
  gpiod_line* input = nullptr;
  if (!config.input_line.empty()) {
    auto in = gpio::find_line(chip->get(), config.input_line, "input_line");
    if (!in) return std::unexpected(in.error());
    if (*in == *output)
      return fail("gpio: input_line '" + config.input_line + "' is the output line itself (" + where + " " + gpio::describe(*in) +
                  "): read-back needs a separate input line wired to the output");
    input = *in;
  }
  const int stop_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (stop_fd < 0) return fail("gpio: eventfd for " + where + ": " + std::strerror(errno));
  return std::unique_ptr<TriggerSource>(
      std::make_unique<gpio::GpioTriggerSource>(config, std::move(*chip), *output, input, stop_fd));
}

}  // namespace dartcatch::trigger
