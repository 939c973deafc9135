#pragma once
// The time base of the whole appliance: CLOCK_MONOTONIC in ns (cameras, triggers, pipeline
// stages and telemetry all use it).
#include <cstdint>

namespace dartcatch::rt {

std::int64_t monotonic_ns() noexcept;

}  // namespace dartcatch::rt
