#pragma once
// The trigger-timestamp log (docs/trigger.md "Trigger log"): what `dartcatch trigger monitor
// --log FILE` records from any trigger source, and what the replay trigger source plays back.
// CSV, header `seq,host_ns,uncertainty_ns,device_ns,source,quality`, one event per line.
// Reading is off the hot path; every error names file:line and the column.
#include <filesystem>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::trigger {

inline constexpr const char* kTriggerLogHeader = "seq,host_ns,uncertainty_ns,device_ns,source,quality";

// One line (no newline), as the monitor writes it.
std::string trigger_log_row(const TriggerEvent& event);

// The events of a log, in file order. Refused: a missing or different header, a line without
// exactly six columns, a number that is not an integer (or negative where it cannot be: seq,
// host_ns, uncertainty_ns; device_ns is -1 or >= 0), an unknown source or quality, a sequence
// not above the previous line's, a host time not after the previous line's, no events at all.
Result<std::vector<TriggerEvent>> read_trigger_log(const std::filesystem::path& file);

}  // namespace dartcatch::trigger
