#pragma once
// Renders what a camera sees during one exposure: static textured background with clutter
// (and optional distractors), the dart with motion blur, in RGB, then mosaiced to RGGB,
// plus sensor noise. Deterministic for (seed, camera, frame sequence).
#include <cstddef>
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
  // Distractors (config.distractors) are kept away from the image paths of the throws; this
  // form uses the scene's own throws, generate_throws(config, geometry).
  Renderer(const SceneConfig& config, const DartGeometry& geometry,
           std::vector<CameraCalibration> cameras);
  // The same with the throws the distractors must avoid given explicitly.
  Renderer(const SceneConfig& config, const DartGeometry& geometry,
           std::vector<CameraCalibration> cameras, const std::vector<Throw>& avoid_throws);

  // Renders camera `camera`'s exposure [t0, t0 + exposure) of frame `seq`, only `window`
  // (partial readout: only those pixels are produced). Throws whose flight overlaps the
  // exposure are drawn. A sensor pixel's value is the same bit for bit whatever window it is
  // rendered in. Parts of the window off the sensor are 0.
  BayerImage render(int camera, std::int64_t seq, std::int64_t exposure_start_ns,
                    std::int64_t exposure_ns, const Window& window,
                    const std::vector<Throw>& throws) const;
  // The same pixels written straight into caller memory (a camera buffer): window.height rows
  // of window.width bytes, `stride` bytes apart. Every byte of the window is written (off-sensor
  // parts with 0). May allocate scratch for the dart layer (not hot path: the sensor's work).
  void render_into(std::uint8_t* out, std::ptrdiff_t stride, int camera, std::int64_t seq,
                   std::int64_t exposure_start_ns, std::int64_t exposure_ns, const Window& window,
                   const std::vector<Throw>& throws) const;
  BayerImage render_full(int camera, std::int64_t seq, std::int64_t exposure_start_ns,
                         std::int64_t exposure_ns, const std::vector<Throw>& throws) const;

  // Renders without noise and background (black), for tests of geometry.
  void set_clean(bool clean) { clean_ = clean; }

  int camera_count() const { return static_cast<int>(cameras_.size()); }
  const CameraModel& camera(int index) const { return cameras_[static_cast<std::size_t>(index)]; }
  // The static scene of a camera, interleaved RGB at full sensor size (what a dart-free,
  // noise-free frame shows before the mosaic).
  const std::vector<std::uint8_t>& background_rgb(int camera) const {
    return backgrounds_[static_cast<std::size_t>(camera)];
  }

 private:
  SceneConfig config_;
  DartGeometry geometry_;
  std::vector<CameraModel> cameras_;
  std::vector<std::vector<std::uint8_t>> backgrounds_;  // RGB per camera, full sensor
  std::vector<std::vector<std::uint8_t>> mosaics_;      // the backgrounds, mosaiced (RGGB)
  bool clean_ = false;
};

}  // namespace dartcatch::sim
