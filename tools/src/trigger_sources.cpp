#include "trigger_sources.hpp"

#include "dartcatch/drivers/sim/sim_trigger_source.hpp"

namespace dartcatch::tools {

Result<std::unique_ptr<trigger::TriggerSource>> open_trigger_source(const TriggerSourceOptions& o) {
  if (o.source == "sim") {
    sim::SceneConfig scene;
    return std::unique_ptr<trigger::TriggerSource>(std::make_unique<sim::SimTriggerSource>(scene));
  }
  return fail("trigger: --source must be sim, gpio or usb, got '" + o.source + "'");
}

Result<std::vector<std::string>> list_trigger_sources(const TriggerSourceOptions&) {
  std::vector<std::string> lines;
  lines.push_back("sim    the simulated trigger line (always there; --source sim)");
  return lines;
}

std::vector<std::string> take_trigger_warnings(trigger::TriggerSource&) { return {}; }

}  // namespace dartcatch::tools
