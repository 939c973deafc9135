#pragma once
// Pose at a time given in seconds since release (sub-nanosecond time samples of motion blur).
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim::detail {

DartPose pose_since_release(const Throw& t, double seconds);

// Seconds between release and an absolute time in ns (exact for |dt| < 2^53 ns).
inline double seconds_since_release(const Throw& t, double time_ns) {
  return (time_ns - static_cast<double>(t.release_ns)) * 1e-9;
}

}  // namespace dartcatch::sim::detail
