#pragma once
// The GPIO trigger's checks of its configuration that need no chip: which outputs of the
// settings a GPIO trigger can make, and how a line is named in the configuration.
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::trigger {

// validate(), then: a GPIO trigger drives one line, TriggerSettings' output 0, so any other
// enabled output is an error naming it. `who` starts the messages ("gpio gpiochip0:12").
Result<void> check_gpio_settings(const TriggerSettings& settings, const std::string& who);

// "12" is offset 12; anything else that is not empty is a line name.
struct GpioLineSpec {
  bool by_offset = false;
  unsigned offset = 0;
  std::string name;
};
// `role` names the field in the message ("output_line").
Result<GpioLineSpec> parse_gpio_line_spec(const std::string& text, const char* role);

// The chip as the configuration names it: a path ("/dev/gpiochip0"), a device name
// ("gpiochip0") or a number ("0"), else a label.
struct GpioChipSpec {
  std::string path;   // set for a path, a name or a number
  std::string label;  // set otherwise
};
Result<GpioChipSpec> parse_gpio_chip_spec(const std::string& text);

}  // namespace dartcatch::trigger
