#pragma once
// The GPIO trigger source (libgpiod 1.6): an RT thread pulses one output line, wired to every
// camera's trigger input, at the configured rate and width; optionally the same pulse is read
// back on an input line and the kernel's edge timestamp becomes the trigger time
// (docs/trigger.md, section GPIO).
//
// Lines are requested at start() and released at stop(); open_gpio_trigger() only finds the
// chip and the lines, so a missing chip or line is reported at once, a busy line at start().
#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::trigger {

struct GpioTriggerConfig {
  std::string chip;          // "gpiochip0", "/dev/gpiochip0", or the chip's label
  std::string output_line;   // line name or offset ("12"); pulses every camera's trigger input
  std::string input_line;    // "" : no read-back; else name/offset of the input wired to the output
  int priority = 0;          // SCHED_FIFO priority of the pulse thread (0: normal; failure -> warning)
  std::vector<int> cpus;     // affinity of the pulse thread (empty: any)
  std::string consumer = "dartcatch";
};

// What open_gpio_trigger() returns, for callers that want the warnings (RT priority or CPU
// affinity refused: the source still runs, at normal priority or on any CPU).
class GpioTrigger : public TriggerSource {
 public:
  // Warnings since the last call, oldest first. Not hot path (takes a lock, moves strings).
  virtual std::vector<std::string> take_warnings() = 0;
};

Result<std::unique_ptr<TriggerSource>> open_gpio_trigger(const GpioTriggerConfig& config);

struct GpioLineInfo { int offset; std::string name; std::string consumer; bool used; bool output; };
struct GpioChipInfo { std::string path; std::string name; std::string label; std::vector<GpioLineInfo> lines; };

// Every /dev/gpiochipN, in N order; empty when the host has none. An error when one cannot be
// opened (permissions), naming it.
Result<std::vector<GpioChipInfo>> list_gpio_chips();

}  // namespace dartcatch::trigger
