#include "dartcatch/drivers/trigger/gpio_config_checks.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>

namespace dartcatch::trigger {

namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

Result<void> check_gpio_settings(const TriggerSettings& settings, const std::string& who) {
  if (auto v = validate(settings); !v) return fail(who + ": " + v.error().message);
  for (std::size_t i = 1; i < settings.outputs.size(); ++i) {
    if (settings.outputs[i].enabled)
      return fail(who + ": trigger output " + std::to_string(i) +
                  " is enabled, but a GPIO trigger drives one line: output 0 (wire every camera's trigger input to it)");
  }
  if (!settings.outputs[0].enabled) return fail(who + ": trigger output 0 (the GPIO output line) is not enabled");
  return {};
}

Result<GpioLineSpec> parse_gpio_line_spec(const std::string& text, const char* role) {
  if (text.empty()) return fail(std::string("gpio: ") + role + " is empty (give a line name or an offset)");
  GpioLineSpec spec;
  if (all_digits(text)) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), spec.offset);
    if (ec != std::errc{} || end != text.data() + text.size())
      return fail(std::string("gpio: ") + role + " offset '" + text + "' is out of range");
    spec.by_offset = true;
    return spec;
  }
  spec.name = text;
  return spec;
}

Result<GpioChipSpec> parse_gpio_chip_spec(const std::string& text) {
  if (text.empty()) return fail("gpio: chip is empty (give gpiochipN, /dev/gpiochipN or the chip's label)");
  GpioChipSpec spec;
  if (text.front() == '/') {
    spec.path = text;
  } else if (all_digits(text)) {
    spec.path = "/dev/gpiochip" + text;
  } else if (text.rfind("gpiochip", 0) == 0 && all_digits(text.substr(8))) {
    spec.path = "/dev/" + text;
  } else {
    spec.label = text;
  }
  return spec;
}

}  // namespace dartcatch::trigger
