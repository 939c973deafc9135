#pragma once
// The latency profiler's report mode: a picture (SVG: latency over time, a histogram per stage,
// the percentile table) and a Chrome trace-event JSON file (Perfetto and chrome://tracing open
// it) with one track per stage and the thread that runs it, one slice per trigger; with
// setpoints on CAN also the CAN TX stages (a histogram each, a track for handed -> TX stamp).
#include <filesystem>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"
#include "dartcatch/tools/latency_output.hpp"

namespace dartcatch::tools {

struct LatencyReportFiles {
  std::filesystem::path svg, trace;
};

std::string latency_report_svg(const std::vector<TriggerRow>& rows, const LatencyView& view);
std::string latency_trace_json(const std::vector<TriggerRow>& rows, const LatencyView& view);
// Writes <folder>/latency.svg and <folder>/latency-trace.json (creating the folder).
Result<LatencyReportFiles> write_latency_report(const std::filesystem::path& folder,
                                                const std::vector<TriggerRow>& rows, const LatencyView& view);

}  // namespace dartcatch::tools
