#include "bench_frames.hpp"

#include <algorithm>
#include <cmath>

#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::bench {
namespace {

// Even origin (keeps the window's own (0,0) an R pixel, as partial readout does), centred on
// the projection, clipped to the sensor.
SensorWindow window_around(double cx, double cy, int sensor_w, int sensor_h) {
  const int side_x = std::min(kRoiSide, sensor_w), side_y = std::min(kRoiSide, sensor_h);
  int x = static_cast<int>(std::lround(cx)) - side_x / 2;
  int y = static_cast<int>(std::lround(cy)) - side_y / 2;
  x = std::clamp(x, 0, sensor_w - side_x) & ~1;
  y = std::clamp(y, 0, sensor_h - side_y) & ~1;
  return {x, y, side_x, side_y};
}

}  // namespace

std::vector<BenchPair> render_bench_pairs(int count) {
  sim::SceneConfig config;
  config.seed = 2024;
  config.throws = std::clamp(count, 1, 8);
  const sim::DartGeometry geometry;
  const std::vector<CameraCalibration> rig = sim::default_rig(config);
  const std::vector<sim::Throw> throws = sim::generate_throws(config, geometry);
  const sim::Renderer renderer(config, geometry, rig);

  std::vector<BenchPair> pairs;
  pairs.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const sim::Throw& t = throws[static_cast<std::size_t>(k) % throws.size()];
    const int round = k / static_cast<int>(throws.size());
    // Successive uses of one throw take later points of its flight: 40 %, 55 %, 70 %, ... with
    // a fallback scan for a time where both cameras see the flight well inside the image.
    const std::int64_t flight_ns = t.impact_ns - t.release_ns;
    const double wanted = 0.40 + 0.15 * (round % 4) + 0.02 * (round / 4);
    std::int64_t trigger_ns = t.release_ns + static_cast<std::int64_t>(wanted * static_cast<double>(flight_ns));
    for (int step = 0; step <= 40; ++step) {
      const double f = std::fmod(wanted + 0.02 * step, 0.95);
      const std::int64_t at = t.release_ns + static_cast<std::int64_t>(f * static_cast<double>(flight_ns));
      bool both = true;
      for (int c = 0; c < 2; ++c) {
        const auto p = renderer.camera(c).project(sim::dart_pose(t, at + config.exposure_ns / 2).tail(geometry));
        both = both && p && renderer.camera(c).in_image(*p, 40.0);
      }
      if (both) {
        trigger_ns = at;
        break;
      }
    }
    const sim::TriggerEvent trigger{1000 + k, trigger_ns};
    BenchPair pair;
    for (int c = 0; c < 2; ++c) {
      const std::int64_t start = sim::exposure_start_ns(config, c, trigger);
      pair.image[static_cast<std::size_t>(c)] = renderer.render_full(c, trigger.seq, start, config.exposure_ns, throws);
      const auto p = renderer.camera(c).project(sim::dart_pose(t, start + config.exposure_ns / 2).tail(geometry));
      const bool in = p && renderer.camera(c).in_image(*p);
      pair.dart_projected_in[static_cast<std::size_t>(c)] = in;
      const double cx = in ? p->x() : 0.5 * config.width, cy = in ? p->y() : 0.5 * config.height;
      pair.roi[static_cast<std::size_t>(c)] = window_around(cx, cy, config.width, config.height);
    }
    pairs.push_back(std::move(pair));
  }
  return pairs;
}

}  // namespace dartcatch::bench
