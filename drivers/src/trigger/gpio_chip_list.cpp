// list_gpio_chips(): what `dartcatch trigger list` shows for GPIO, straight from the kernel's
// line info (name, consumer, direction) of every /dev/gpiochipN.
#include <cerrno>
#include <cstring>

#include "dartcatch/drivers/trigger/gpio_trigger.hpp"
#include "trigger/gpio_chip.hpp"

namespace dartcatch::trigger {

Result<std::vector<GpioChipInfo>> list_gpio_chips() {
  std::vector<GpioChipInfo> chips;
  for (const std::string& path : gpio::chip_paths()) {
    const gpio::Chip chip(gpiod_chip_open(path.c_str()));
    if (!chip) return fail("gpio: cannot open " + path + ": " + std::strerror(errno));
    GpioChipInfo info;
    info.path = path;
    info.name = gpiod_chip_name(chip.get());
    const char* label = gpiod_chip_label(chip.get());
    info.label = label != nullptr ? label : "";
    const unsigned n = gpiod_chip_num_lines(chip.get());
    for (unsigned i = 0; i < n; ++i) {
      gpiod_line* line = gpiod_chip_get_line(chip.get(), i);
      if (line == nullptr) return fail("gpio: " + path + " line " + std::to_string(i) + ": " + std::strerror(errno));
      const char* name = gpiod_line_name(line);
      const char* consumer = gpiod_line_consumer(line);
      info.lines.push_back(GpioLineInfo{static_cast<int>(i), name != nullptr ? name : "", consumer != nullptr ? consumer : "",
                                        gpiod_line_is_used(line), gpiod_line_direction(line) == GPIOD_LINE_DIRECTION_OUTPUT});
    }
    chips.push_back(std::move(info));
  }
  return chips;
}

}  // namespace dartcatch::trigger
