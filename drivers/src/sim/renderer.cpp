#include "dartcatch/drivers/sim/renderer.hpp"

#include <algorithm>
#include <cmath>

#include "sim/background.hpp"
#include "sim/dart_raster.hpp"
#include "sim/random.hpp"

namespace dartcatch::sim {

namespace {

// RGGB: sensor (0,0) is R; both coordinates odd is B; the rest are G.
inline int mosaic_channel(int x, int y) { return (x & 1) + (y & 1); }

std::vector<Eigen::Vector2d> projected_flight_path(const CameraModel& camera, const DartGeometry& g,
                                                   const std::vector<Throw>& throws) {
  std::vector<Eigen::Vector2d> path;
  for (const Throw& t : throws) {
    for (std::int64_t ns = t.release_ns; ns <= t.impact_ns + 5'000'000; ns += 5'000'000) {
      const auto px = camera.project(dart_pose(t, std::min(ns, t.impact_ns)).tail(g));
      if (px && camera.in_image(*px, -100.0)) path.push_back(*px);
    }
  }
  return path;
}

// Sensor noise of one pixel: a counter-based hash of (frame key, X, Y), so the value does not
// depend on which window is read out. Irwin–Hall sum of four 16-bit uniforms: close to a
// Gaussian (truncated at ±3.46 σ), and far cheaper than a transcendental per pixel.
inline float noise_units(std::uint64_t frame_key, int x, int y) {
  const std::uint64_t h = detail::mix64(frame_key ^ ((static_cast<std::uint64_t>(y) << 32) |
                                                     static_cast<std::uint32_t>(x)));
  const auto sum = static_cast<std::int32_t>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) +
                                             ((h >> 32) & 0xFFFF) + (h >> 48));
  return static_cast<float>(sum - 2 * 65535);
}
constexpr float kNoiseUnitSigma = 37837.23f;  // 65536 * sqrt(4/12)

inline std::uint8_t quantise(float v) {
  v = std::clamp(v, 0.0f, 255.0f);
  return static_cast<std::uint8_t>(static_cast<int>(v + 0.5f));
}

}  // namespace

Renderer::Renderer(const SceneConfig& config, const DartGeometry& geometry,
                   std::vector<CameraCalibration> cameras)
    : Renderer(config, geometry, std::move(cameras),
               config.distractors > 0 ? generate_throws(config, geometry) : std::vector<Throw>{}) {}

Renderer::Renderer(const SceneConfig& config, const DartGeometry& geometry,
                   std::vector<CameraCalibration> cameras, const std::vector<Throw>& avoid_throws)
    : config_(config), geometry_(geometry) {
  for (const CameraCalibration& c : cameras) cameras_.emplace_back(c);
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    const CameraCalibration& cal = cameras_[i].calibration();
    detail::BackgroundSpec spec;
    spec.seed = config.seed;
    spec.camera = static_cast<int>(i);
    spec.width = cal.image_width;
    spec.height = cal.image_height;
    spec.distractors = config.distractors;
    if (config.distractors > 0) spec.flight_path_px = projected_flight_path(cameras_[i], geometry, avoid_throws);
    backgrounds_.push_back(detail::paint_background(spec));
    const auto& rgb = backgrounds_.back();
    std::vector<std::uint8_t> mosaic(static_cast<std::size_t>(spec.width) * spec.height);
    for (int y = 0; y < spec.height; ++y)
      for (int x = 0; x < spec.width; ++x) {
        const std::size_t k = static_cast<std::size_t>(y) * spec.width + x;
        mosaic[k] = rgb[3 * k + mosaic_channel(x, y)];
      }
    mosaics_.push_back(std::move(mosaic));
  }
}

BayerImage Renderer::render(int camera, std::int64_t seq, std::int64_t exposure_start_ns,
                            std::int64_t exposure_ns, const Window& window,
                            const std::vector<Throw>& throws) const {
  BayerImage out(window.width, window.height, window.x, window.y);
  if (out.width > 0 && out.height > 0)
    render_into(out.pixels.data(), out.width, camera, seq, exposure_start_ns, exposure_ns, window, throws);
  return out;
}

void Renderer::render_into(std::uint8_t* out, std::ptrdiff_t stride, int camera, std::int64_t seq,
                           std::int64_t exposure_start_ns, std::int64_t exposure_ns, const Window& window,
                           const std::vector<Throw>& throws) const {
  if (window.width <= 0 || window.height <= 0) return;
  const CameraModel& cam = cameras_[static_cast<std::size_t>(camera)];
  const int sensor_w = cam.calibration().image_width, sensor_h = cam.calibration().image_height;
  const detail::SensorRect on_sensor{std::max(window.x, 0), std::max(window.y, 0),
                                     std::min(window.x + window.width, sensor_w) - std::max(window.x, 0),
                                     std::min(window.y + window.height, sensor_h) - std::max(window.y, 0)};
  auto window_row = [&](int y) { return out + static_cast<std::ptrdiff_t>(y - window.y) * stride; };
  // A caller's buffer holds whatever it held before: the off-sensor margins must be written too.
  const auto row_bytes = static_cast<std::size_t>(window.width);
  if (on_sensor.empty()) {
    for (int y = window.y; y < window.y + window.height; ++y) std::fill_n(window_row(y), row_bytes, std::uint8_t{0});
    return;
  }
  for (int y = window.y; y < window.y + window.height; ++y) {
    std::uint8_t* row = window_row(y);
    if (y < on_sensor.y || y >= on_sensor.y + on_sensor.height) {
      std::fill_n(row, row_bytes, std::uint8_t{0});
      continue;
    }
    const int left = on_sensor.x - window.x;
    const int right = window.x + window.width - (on_sensor.x + on_sensor.width);
    std::fill_n(row, static_cast<std::size_t>(left), std::uint8_t{0});
    std::fill_n(row + left + on_sensor.width, static_cast<std::size_t>(right), std::uint8_t{0});
  }

  const detail::DartLayer dart = detail::rasterise_darts(cam, geometry_, throws, exposure_start_ns,
                                                         exposure_ns, on_sensor);
  const std::uint8_t* background = backgrounds_[static_cast<std::size_t>(camera)].data();
  const std::uint8_t* mosaic = mosaics_[static_cast<std::size_t>(camera)].data();
  const std::uint64_t frame_key =
      detail::hash_key({config_.seed, detail::tag(detail::Stream::noise),
                        static_cast<std::uint64_t>(camera), static_cast<std::uint64_t>(seq)});
  const auto noise_scale = static_cast<float>(config_.noise_sigma) / kNoiseUnitSigma;
  const bool add_noise = !clean_ && config_.noise_sigma > 0.0;

  std::vector<float> signal(static_cast<std::size_t>(on_sensor.width));
  const int dart_x0 = dart.rect.x, dart_x1 = dart.rect.x + dart.rect.width;
  for (int y = on_sensor.y; y < on_sensor.y + on_sensor.height; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * sensor_w;
    for (int i = 0; i < on_sensor.width; ++i)
      signal[i] = clean_ ? 0.0f : static_cast<float>(mosaic[row + on_sensor.x + i]);
    if (!dart.rect.empty() && y >= dart.rect.y && y < dart.rect.y + dart.rect.height) {
      for (int x = dart_x0; x < dart_x1; ++x) {
        const float* d = dart.at(x, y);
        const int c = mosaic_channel(x, y);
        const float behind = clean_ ? 0.0f : static_cast<float>(background[3 * (row + x) + c]);
        signal[x - on_sensor.x] = behind * (1.0f - d[3]) + d[c];
      }
    }
    std::uint8_t* dst = window_row(y) + (on_sensor.x - window.x);
    if (add_noise) {
      for (int i = 0; i < on_sensor.width; ++i)
        dst[i] = quantise(signal[i] + noise_scale * noise_units(frame_key, on_sensor.x + i, y));
    } else {
      for (int i = 0; i < on_sensor.width; ++i) dst[i] = quantise(signal[i]);
    }
  }
}

BayerImage Renderer::render_full(int camera, std::int64_t seq, std::int64_t exposure_start_ns,
                                 std::int64_t exposure_ns, const std::vector<Throw>& throws) const {
  const CameraCalibration& cal = cameras_[static_cast<std::size_t>(camera)].calibration();
  return render(camera, seq, exposure_start_ns, exposure_ns,
                Window{0, 0, cal.image_width, cal.image_height}, throws);
}

}  // namespace dartcatch::sim
