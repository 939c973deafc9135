#pragma once
// Opening a trigger source from the `dartcatch trigger` options: the simulated line, a GPIO line
// (libgpiod) or the USB trigger controller (firmware_host/). One place, so every subcommand
// names and opens sources alike.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::tools {

struct TriggerSourceOptions {
  std::string source = "sim";  // sim | gpio | usb
  // gpio
  std::string chip, output_line, input_line;
  int priority = 0;
  // usb
  std::string vid_pid = "1209:0001";
  std::string serial;
  double ping_rate_hz = 10.0;
};

Result<std::unique_ptr<trigger::TriggerSource>> open_trigger_source(const TriggerSourceOptions& options);

// "1209:0001" -> vendor and product id; nullopt unless exactly two hex numbers of up to 4 digits.
struct UsbIds {
  std::uint16_t vendor_id, product_id;
};
std::optional<UsbIds> parse_vid_pid(const std::string& text);

// What `dartcatch trigger list` prints: one line per source found (sim always).
Result<std::vector<std::string>> list_trigger_sources(const TriggerSourceOptions& options);

// The warnings a source had while starting (RT priority not permitted, ...), since the last call.
std::vector<std::string> take_trigger_warnings(trigger::TriggerSource& source);

}  // namespace dartcatch::tools
