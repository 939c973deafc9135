#pragma once
// The USB trigger controller (docs/trigger-usb-protocol.md, docs/trigger.md): a small board that
// makes the trigger pulses and stamps them in its own clock, behind trigger::TriggerSource. The
// host side uses libusb: found by VID:PID and serial, events streamed asynchronously on an event
// thread, device time mapped to host CLOCK_MONOTONIC by a clock-sync fit over pings, unplug and
// replug survived (reconfigured and restarted), another protocol version refused by name.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::firmware_host {

struct UsbTriggerConfig {
  std::uint16_t vendor_id = 0x1209;   // pid.codes; 0x0001 is its test PID: a production board gets its own
  std::uint16_t product_id = 0x0001;
  std::string serial;                 // "" : the only one present (two present -> error naming both)
  double ping_rate_hz = 10.0;         // clock-sync exchanges
};

Result<std::unique_ptr<trigger::TriggerSource>> open_usb_trigger(const UsbTriggerConfig& config);

struct UsbTriggerInfo {
  std::uint16_t vendor_id, product_id;
  std::string serial, product, bus_port;
  std::uint32_t protocol_version;
  std::string firmware;
};

// Every device matching VID:PID (and the serial, when not ""). A device that cannot be opened or
// asked is listed with protocol_version 0 and the reason in `firmware`.
Result<std::vector<UsbTriggerInfo>> list_usb_triggers(const UsbTriggerConfig& match);

}  // namespace dartcatch::firmware_host
