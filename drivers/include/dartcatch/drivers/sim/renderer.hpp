#pragma once
// Renders what a camera sees during one exposure: static textured background with clutter
// (and optional distractors), the dart with motion blur, in RGB, then mosaiced to RGGB,
// plus sensor noise. Deterministic for (seed, camera, frame sequence).
#include <cstdint>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim {

struct Window {
  int x = 0, y = 0, width = 0, height = 0;  // on the sensor; x, y even
};

class Renderer {
 public:
  Renderer(const SceneConfig& config, const DartGeometry& geometry,
           std::vector<CameraCalibration> cameras);

  // Renders camera `camera`'s exposure [t0, t0 + exposure) of frame `seq`, only `window`
  // (partial readout: only those pixels are produced). Throws whose flight overlaps the
  // exposure are drawn.
  BayerImage render(int camera, std::int64_t seq, std::int64_t exposure_start_ns,
                    std::int64_t exposure_ns, const Window& window,
                    const std::vector<Throw>& throws) const;
  BayerImage render_full(int camera, std::int64_t seq, std::int64_t exposure_start_ns,
                         std::int64_t exposure_ns, const std::vector<Throw>& throws) const;

  // Renders without noise and background (black), for tests of geometry.
  void set_clean(bool clean) { clean_ = clean; }

 private:
  SceneConfig config_;
  DartGeometry geometry_;
  std::vector<CameraModel> cameras_;
  std::vector<std::vector<std::uint8_t>> backgrounds_;  // RGB per camera, full sensor
  bool clean_ = false;
};

}  // namespace dartcatch::sim
