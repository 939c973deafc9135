#pragma once
// `setpoints: can`: the run configuration's can: section as the CAN sink's configuration, and
// the sink's trigger -> CAN TX timestamp samples as a latency summary.
#include <cstdint>
#include <vector>

#include "dartcatch/drivers/can/can_sink.hpp"
#include "dartcatch/tools/run_config.hpp"
#include "dartcatch/tools/run_summary.hpp"

namespace dartcatch::tools {

// `sim_epoch_ns`: scene time 0 of the simulated cell (the sim clock is sent with cameras: sim).
can::CanSinkConfig can_sink_config(const RunConfig& config, std::int64_t sim_epoch_ns);

StageSummary summarise_ns(std::vector<std::int64_t> samples_ns);

}  // namespace dartcatch::tools
