#pragma once
// libgpiod 1.6 behind a few calls that turn its errno codes into messages naming the chip and
// the line (set-up only; the pulse thread calls libgpiod directly).
#include <gpiod.h>

#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::trigger::gpio {

struct ChipCloser {
  void operator()(gpiod_chip* chip) const { gpiod_chip_close(chip); }
};
using Chip = std::unique_ptr<gpiod_chip, ChipCloser>;

// /dev/gpiochipN paths, in N order.
std::vector<std::string> chip_paths();

// By path, name, number or label (parse_gpio_chip_spec); the error lists the chips present.
Result<Chip> open_chip(const std::string& spec);

// "gpiochip1 [gpio-sim.0-node0]"
std::string describe(gpiod_chip* chip);
// "line 3 'trig'" (no name: "line 3")
std::string describe(gpiod_line* line);

// By name or offset (parse_gpio_line_spec); `role` is the configuration field.
Result<gpiod_line*> find_line(gpiod_chip* chip, const std::string& spec, const char* role);

// Requests; a line in use names its consumer as the kernel reports it.
Result<void> request_output(gpiod_chip* chip, gpiod_line* line, const std::string& consumer);
Result<void> request_rising_edges(gpiod_chip* chip, gpiod_line* line, const std::string& consumer);

}  // namespace dartcatch::trigger::gpio
