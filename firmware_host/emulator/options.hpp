#pragma once
// Command line of dartcatch-trigger-emulator.
#include <cstdint>
#include <optional>
#include <string>

namespace dartcatch::firmware_host::emulator {

struct Options {
  std::string serial = "DC0001";
  std::int64_t clock_offset_ns = 0;  // device = host CLOCK_MONOTONIC * (1 + drift) + offset
  double drift_ppm = 0.0;
  int protocol_version = 1;          // another one tests the host's refusal
  std::string udc;                   // "": the only one in /sys/class/udc
  std::string gadget;                // configfs gadget name; "": dctrig-<serial>
  std::uint16_t vendor_id = 0x1209;
  std::uint16_t product_id = 0x0001;
  int outputs = 4;
  std::string firmware = "dartcatch-trigger-emulator 1";
};

// nullopt after printing the problem (or the help) to stderr; `exit_code` says which.
std::optional<Options> parse_options(int argc, char** argv, int& exit_code);

}  // namespace dartcatch::firmware_host::emulator
