#pragma once
// The per-camera models' step walks a step's views camera by camera (each camera's views are
// consecutive) and takes, per camera, the view nearest a trajectory inside its gate.
#include <cstddef>
#include <span>

#include "dartcatch/rt/estimator/view_measurement.hpp"

namespace dartcatch::rt {

// One past the last view of the camera whose first view is views[begin].
inline std::size_t camera_group_end(std::span<const ViewMeasurement> views, std::size_t begin) {
  std::size_t end = begin + 1;
  while (end < views.size() && views[end].camera == views[begin].camera) ++end;
  return end;
}

// Index (into views) of the view in [begin, end) with the smallest distance(view) below gate,
// or -1.
template <typename Distance>
int nearest_in_group(std::span<const ViewMeasurement> views, std::size_t begin, std::size_t end, double gate,
                     Distance&& distance) {
  int best = -1;
  double best_d2 = gate;
  for (std::size_t i = begin; i < end; ++i) {
    const double d2 = distance(views[i]);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace dartcatch::rt
