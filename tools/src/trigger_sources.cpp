#include "trigger_sources.hpp"

#include <cstdio>
#include <cstdlib>

#include "dartcatch/drivers/sim/sim_trigger_source.hpp"
#include "dartcatch/drivers/trigger/gpio_trigger.hpp"
#include "dartcatch/firmware_host/usb_trigger.hpp"

namespace dartcatch::tools {

namespace {

Result<firmware_host::UsbTriggerConfig> usb_config(const TriggerSourceOptions& o) {
  firmware_host::UsbTriggerConfig c;
  const auto ids = parse_vid_pid(o.vid_pid);
  if (!ids) return fail("trigger usb: --vid-pid must be VID:PID in hex (1209:0001), got '" + o.vid_pid + "'");
  c.vendor_id = ids->vendor_id;
  c.product_id = ids->product_id;
  c.serial = o.serial;
  c.ping_rate_hz = o.ping_rate_hz;
  return c;
}

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v);
  return b;
}

}  // namespace

std::optional<UsbIds> parse_vid_pid(const std::string& text) {
  unsigned vid = 0, pid = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%4x:%4x%c", &vid, &pid, &tail) != 2) return std::nullopt;
  return UsbIds{static_cast<std::uint16_t>(vid), static_cast<std::uint16_t>(pid)};
}

Result<std::unique_ptr<trigger::TriggerSource>> open_trigger_source(const TriggerSourceOptions& o) {
  if (o.source == "sim") {
    sim::SceneConfig scene;
    return std::unique_ptr<trigger::TriggerSource>(std::make_unique<sim::SimTriggerSource>(scene));
  }
  if (o.source == "gpio") {
    if (o.chip.empty() || o.output_line.empty()) return fail("trigger gpio: --chip and --output-line are needed (dartcatch trigger list shows them)");
    trigger::GpioTriggerConfig c;
    c.chip = o.chip;
    c.output_line = o.output_line;
    c.input_line = o.input_line;
    c.priority = o.priority;
    return trigger::open_gpio_trigger(c);
  }
  if (o.source == "usb") {
    auto config = usb_config(o);
    if (!config) return std::unexpected(config.error());
    return firmware_host::open_usb_trigger(*config);
  }
  return fail("trigger: --source must be sim, gpio or usb, got '" + o.source + "'");
}

Result<std::vector<std::string>> list_trigger_sources(const TriggerSourceOptions& o) {
  std::vector<std::string> lines;
  lines.push_back("sim    the simulated trigger line (always there; --source sim)");
  auto chips = trigger::list_gpio_chips();
  if (!chips) {
    lines.push_back("gpio   " + chips.error().message);
  } else if (chips->empty()) {
    lines.push_back("gpio   no GPIO chip on this host");
  } else {
    for (const auto& chip : *chips) {
      lines.push_back("gpio   " + chip.path + " " + chip.name + " [" + chip.label + "], " + std::to_string(chip.lines.size()) +
                      " lines (--source gpio --chip " + chip.name + " --output-line N|NAME)");
      for (const auto& line : chip.lines) {
        lines.push_back("         line " + std::to_string(line.offset) + (line.name.empty() ? "" : " '" + line.name + "'") +
                        (line.output ? " output" : " input") +
                        (line.used ? " in use by '" + line.consumer + "'" : ""));
      }
    }
  }
  auto config = usb_config(o);
  if (!config) return std::unexpected(config.error());
  firmware_host::UsbTriggerConfig any_serial = *config;
  any_serial.serial.clear();
  auto usb = firmware_host::list_usb_triggers(any_serial);
  if (!usb) {
    lines.push_back("usb    " + usb.error().message);
  } else if (usb->empty()) {
    lines.push_back("usb    no trigger controller " + o.vid_pid + " found");
  }
  if (usb) {
    for (const auto& d : *usb) {
      lines.push_back("usb    " + hex4(d.vendor_id) + ":" + hex4(d.product_id) + " serial " + d.serial + " at " + d.bus_port + ": " +
                      d.product + ", protocol " + std::to_string(d.protocol_version) + ", firmware " + d.firmware +
                      " (--source usb --serial " + d.serial + ")");
    }
  }
  return lines;
}

std::vector<std::string> take_trigger_warnings(trigger::TriggerSource& source) {
  if (auto* gpio = dynamic_cast<trigger::GpioTrigger*>(&source)) return gpio->take_warnings();
  return {};
}

}  // namespace dartcatch::tools
