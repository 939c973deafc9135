#include "options.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dartcatch::firmware_host::emulator {
namespace {

const char* kUsage =
    "usage: dartcatch-trigger-emulator [options]\n"
    "  A USB trigger controller as a Linux USB gadget (configfs + FunctionFS): it speaks the\n"
    "  dartcatch trigger protocol (docs/trigger-usb-protocol.md) until SIGINT/SIGTERM.\n"
    "  --serial S             USB serial number (default DC0001)\n"
    "  --clock-offset-ns N    device clock = CLOCK_MONOTONIC * (1 + drift) + N (default 0)\n"
    "  --drift-ppm D          device clock drift in ppm (default 0)\n"
    "  --protocol-version V   protocol version to claim (default 1; another tests the host's refusal)\n"
    "  --udc NAME             UDC to bind (default: the only one in /sys/class/udc)\n"
    "  --gadget NAME          configfs gadget name (default dctrig-<serial>)\n"
    "  --vid HEX --pid HEX    USB IDs (default 1209:0001)\n"
    "  --outputs N            trigger outputs, 1..4 (default 4)\n"
    "  --firmware TEXT        firmware string in the version reply (max 31 chars)\n";

bool number(const char* text, long long min, long long max, long long& out, int base = 10) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text, &end, base);
  if (errno != 0 || end == text || *end != '\0' || v < min || v > max) return false;
  out = v;
  return true;
}

}  // namespace

std::optional<Options> parse_options(int argc, char** argv, int& exit_code) {
  Options o;
  exit_code = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      exit_code = 0;
      return std::nullopt;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "dartcatch-trigger-emulator: %s needs a value\n%s", arg.c_str(), kUsage);
      return std::nullopt;
    }
    const char* value = argv[++i];
    long long n = 0;
    const auto bad = [&](const char* what) {
      std::fprintf(stderr, "dartcatch-trigger-emulator: %s '%s': %s\n", arg.c_str(), value, what);
      return std::nullopt;
    };
    if (arg == "--serial") {
      o.serial = value;
      if (o.serial.empty() || o.serial.size() > 32) return bad("1 to 32 characters");
      for (char c : o.serial)
        if (!((c >= '0' && c <= '9') || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '-' || c == '_'))
          return bad("letters, digits, '-' and '_' only (it names the gadget)");
    } else if (arg == "--clock-offset-ns") {
      if (!number(value, -(1LL << 62), 1LL << 62, n)) return bad("not an integer in range");
      o.clock_offset_ns = n;
    } else if (arg == "--drift-ppm") {
      char* end = nullptr;
      o.drift_ppm = std::strtod(value, &end);
      if (end == value || *end != '\0' || !(o.drift_ppm > -10000.0 && o.drift_ppm < 10000.0)) return bad("a number within +-10000");
    } else if (arg == "--protocol-version") {
      if (!number(value, 1, 255, n)) return bad("1..255");
      o.protocol_version = static_cast<int>(n);
    } else if (arg == "--udc") {
      o.udc = value;
    } else if (arg == "--gadget") {
      o.gadget = value;
    } else if (arg == "--vid" || arg == "--pid") {
      if (!number(value, 0, 0xFFFF, n, 16)) return bad("a 16-bit hex number");
      (arg == "--vid" ? o.vendor_id : o.product_id) = static_cast<std::uint16_t>(n);
    } else if (arg == "--outputs") {
      if (!number(value, 1, 4, n)) return bad("1..4");
      o.outputs = static_cast<int>(n);
    } else if (arg == "--firmware") {
      o.firmware = value;
      if (o.firmware.size() > 31) return bad("at most 31 characters");
    } else {
      std::fprintf(stderr, "dartcatch-trigger-emulator: unknown option %s\n%s", arg.c_str(), kUsage);
      return std::nullopt;
    }
  }
  if (o.gadget.empty()) o.gadget = "dctrig-" + o.serial;
  exit_code = 0;
  return o;
}

}  // namespace dartcatch::firmware_host::emulator
