#pragma once
// Deterministic inputs for the fast-vs-reference property tests: mosaics with row padding
// full of garbage, mosaics whose 2x2 windows sit on the colour decision boundaries (where an
// off-by-one in a vector compare shows), scenes of blue blobs and lines, random configurations.
// All randomness comes from test::Noise (xorshift64*), so every platform sees the same frames.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "detector_scene.hpp"

namespace dartcatch::test {

// A mosaic whose rows are `stride` >= width bytes apart; the bytes past each row's width are
// random garbage that no detector may look at (or, if a vector load reads them, let matter).
class PaddedMosaic {
 public:
  PaddedMosaic(int width, int height, int padding, Noise& noise)
      : width_(width), height_(height), stride_(std::max(width, 0) + std::max(padding, 0)),
        bytes_(static_cast<std::size_t>(stride_) * static_cast<std::size_t>(std::max(height, 0))) {
    for (std::uint8_t& b : bytes_) b = static_cast<std::uint8_t>(noise.next() >> 56);
  }
  PaddedMosaic(const BayerImage& image, int padding, Noise& noise) : PaddedMosaic(image.width, image.height, padding, noise) {
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) at(x, y) = image.at(x, y);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int stride() const { return stride_; }
  std::uint8_t& at(int x, int y) { return bytes_[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride_) + static_cast<std::size_t>(x)]; }
  // Scribbles over the padding only: the pixels stay, so a detector's answer must not change.
  void refill_padding(Noise& noise) {
    for (int y = 0; y < height_; ++y)
      for (int x = width_; x < stride_; ++x) at(x, y) = static_cast<std::uint8_t>(noise.next() >> 56);
  }
  BayerView view(int offset_x, int offset_y) const {
    return {bytes_.empty() ? nullptr : bytes_.data(), width_, height_, stride_, offset_x, offset_y};
  }

 private:
  int width_, height_, stride_;
  std::vector<std::uint8_t> bytes_;
};

inline void fill_uniform(PaddedMosaic& m, Noise& noise) {
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) m.at(x, y) = static_cast<std::uint8_t>(noise.next() >> 56);
}

// The colour of a 2x2 window in the detector's units: r2 = 2R, g2 = Ga + Gb, b2 = 2B.
struct WindowColour2 {
  int r2, g2, b2;
};

// What one colour class of the mosaic holds at each site: R, G on R rows (even sensor y),
// G on B rows (odd sensor y), B. A region painted with one SiteColour gives every 2x2 window
// inside it exactly the same window colour, whatever its phase.
struct SiteColour {
  std::uint8_t r, g_on_r_row, g_on_b_row, b;
};

// The criterion's integer quantities (docs/detector.md step 3), for checking that a generator
// really lands on the boundaries.
struct CriterionTerms {
  int max, chroma, hue_numerator;
};
inline CriterionTerms criterion_terms(const WindowColour2& c) {
  const int max = std::max({c.r2, c.g2, c.b2}), min = std::min({c.r2, c.g2, c.b2}), chroma = max - min;
  int h = 0;
  if (max == c.r2) h = 60 * (c.g2 - c.b2) + (c.g2 < c.b2 ? 360 * chroma : 0);
  else if (max == c.g2) h = 120 * chroma + 60 * (c.b2 - c.r2);
  else h = 240 * chroma + 60 * (c.r2 - c.g2);
  return {max, chroma, h};
}

// A window colour with maximum `max`, chroma `chroma` and HSV hue `hue_deg` (0..359), the middle
// channel moved by `mid_delta` units; integral hues are hit exactly when 60 divides the hue's
// distance from its sector edge times the chroma. Nothing when R2 or B2 would be odd (they are
// twice a byte) or a channel leaves 0..510.
inline std::optional<WindowColour2> colour_at_hue(int max, int chroma, int hue_deg, int mid_delta) {
  const int min = max - chroma;
  if (chroma < 0 || min < 0 || max > 510) return std::nullopt;
  const int h = ((hue_deg % 360) + 360) % 360;
  const int sector = h / 60, into = h % 60;
  const bool rising = sector % 2 == 0;  // hue grows with the middle channel in sectors 0, 2, 4
  const int mid = min + ((rising ? into : 60 - into) * chroma) / 60 + mid_delta;
  if (mid < 0 || mid > 510) return std::nullopt;
  WindowColour2 c{};
  switch (sector) {
    case 0: c = {max, mid, min}; break;
    case 1: c = {mid, max, min}; break;
    case 2: c = {min, max, mid}; break;
    case 3: c = {min, mid, max}; break;
    case 4: c = {mid, min, max}; break;
    default: c = {max, min, mid}; break;
  }
  if (c.r2 % 2 != 0 || c.b2 % 2 != 0) return std::nullopt;
  return c;
}

inline SiteColour site_colour(const WindowColour2& c, Noise& noise) {
  const int ga = noise.uniform(std::max(0, c.g2 - 255), std::min(255, c.g2));
  return {static_cast<std::uint8_t>(c.r2 / 2), static_cast<std::uint8_t>(ga), static_cast<std::uint8_t>(c.g2 - ga),
          static_cast<std::uint8_t>(c.b2 / 2)};
}

// Draws window colours for `config` of which most sit exactly on, or one unit beside, a
// decision boundary: hue == hue_min / hue_max, value == value_min / value_max, chroma ==
// chroma_min, ties of the maximum (hue at a sector edge), grey; the rest are clearly inside the
// dart class (so the 3x3 filter and the search get material) or uniformly random.
class BoundaryColours {
 public:
  explicit BoundaryColours(const rt::DetectorConfig& config) : c_(config) {}

  SiteColour next(Noise& noise) {
    for (int attempt = 0; attempt < 64; ++attempt) {
      if (const std::optional<WindowColour2> colour = try_once(noise)) return site_colour(*colour, noise);
    }
    return random_site(noise);
  }

 private:
  static SiteColour random_site(Noise& noise) {
    return {static_cast<std::uint8_t>(noise.uniform(0, 255)), static_cast<std::uint8_t>(noise.uniform(0, 255)),
            static_cast<std::uint8_t>(noise.uniform(0, 255)), static_cast<std::uint8_t>(noise.uniform(0, 255))};
  }
  static int pick(Noise& noise, int lo, int hi, int fallback_lo, int fallback_hi) {
    return lo <= hi ? noise.uniform(lo, hi) : noise.uniform(fallback_lo, fallback_hi);
  }
  int max_in_band(Noise& noise) const { return pick(noise, std::max(c_.value_min + 1, 1), std::min(c_.value_max - 1, 510), 1, 510); }
  int chroma_in_band(Noise& noise, int max) const { return pick(noise, std::max(c_.chroma_min, 1), max, 0, max); }
  int hue_in_window(Noise& noise) const {
    return pick(noise, std::max(c_.hue_min_deg + 1, 0), std::min(c_.hue_max_deg - 1, 359), 0, 359);
  }
  // A chroma for which `hue_deg` is hit exactly: a multiple of 60 / gcd(distance to edge, 60).
  static int exact_chroma(Noise& noise, int hue_deg, int max) {
    const int into = ((hue_deg % 360) + 360) % 60;
    const int step = 60 / std::gcd(into == 0 ? 60 : into, 60);
    const int multiples = max / step;
    return multiples < 1 ? max : step * noise.uniform(1, multiples);
  }

  std::optional<WindowColour2> try_once(Noise& noise) const {
    const int kind = noise.uniform(0, 9);
    const int delta = noise.uniform(0, 3) == 0 ? noise.uniform(-1, 1) : 0;
    switch (kind) {
      case 0:
      case 1: {  // hue on a boundary of the window
        const int bound = noise.uniform(0, 1) == 0 ? c_.hue_min_deg : c_.hue_max_deg;
        const int hue = bound >= 0 && bound < 360 ? bound : noise.uniform(0, 359);
        const int max = max_in_band(noise);
        const int chroma = std::max(exact_chroma(noise, hue, max), 0);
        return colour_at_hue(max, chroma, hue, delta);
      }
      case 2: {  // value on a boundary
        const int bound = (noise.uniform(0, 1) == 0 ? c_.value_min : c_.value_max) + noise.uniform(-1, 1);
        const int max = std::clamp(bound, 0, 510);
        // R2 and B2 are even, so an odd maximum needs green on top, even when that puts the hue
        // outside the window: the value compare still sees the exact bound.
        if (max % 2 != 0 && noise.uniform(0, 1) == 0)
          return WindowColour2{2 * noise.uniform(0, max / 2), max, 2 * noise.uniform(0, max / 2)};
        const int hue = hue_in_window(noise);
        return colour_at_hue(max, std::min(exact_chroma(noise, hue, max), max), hue, delta);
      }
      case 3: {  // chroma on its floor
        const int max = max_in_band(noise);
        const int chroma = std::clamp(c_.chroma_min + noise.uniform(-1, 1), 0, max);
        return colour_at_hue(max, chroma, hue_in_window(noise), delta);
      }
      case 4: {  // ties of the maximum or the minimum: hue at a sector edge
        const int hue = 60 * noise.uniform(0, 5);
        const int max = max_in_band(noise);
        return colour_at_hue(max, chroma_in_band(noise, max), hue, 0);
      }
      case 5: {  // grey: chroma 0 (no hue at all)
        const int v = 2 * noise.uniform(0, 255);
        return WindowColour2{v, v, v};
      }
      case 6:
      case 7:
      case 8: {  // clearly a dart pixel
        const int max = max_in_band(noise);
        return colour_at_hue(max, chroma_in_band(noise, max), hue_in_window(noise), 0);
      }
      default: {
        const SiteColour s = random_site(noise);
        return WindowColour2{2 * s.r, s.g_on_r_row + s.g_on_b_row, 2 * s.b};
      }
    }
  }

  rt::DetectorConfig c_;
};

// Paints `m` with rectangular cells of random size (1..max_cell pixels a side), each one site
// colour from `colours`; windows inside a cell take its exact colour, windows across cells mix.
inline void fill_boundary_cells(PaddedMosaic& m, int offset_x, int offset_y, BoundaryColours& colours, int max_cell,
                                Noise& noise) {
  std::vector<int> column_cell(static_cast<std::size_t>(std::max(m.width(), 0)));
  int cells_x = 0;
  for (int x = 0; x < m.width(); ++cells_x) {
    const int w = noise.uniform(1, max_cell);
    for (int k = 0; k < w && x < m.width(); ++k, ++x) column_cell[static_cast<std::size_t>(x)] = cells_x;
  }
  std::vector<SiteColour> row_colours(static_cast<std::size_t>(cells_x));
  for (int y = 0; y < m.height();) {
    const int h = noise.uniform(1, max_cell);
    for (SiteColour& s : row_colours) s = colours.next(noise);
    for (int k = 0; k < h && y < m.height(); ++k, ++y) {
      const bool odd_y = ((y + offset_y) & 1) != 0;
      for (int x = 0; x < m.width(); ++x) {
        const bool odd_x = ((x + offset_x) & 1) != 0;
        const SiteColour& s = row_colours[static_cast<std::size_t>(column_cell[static_cast<std::size_t>(x)])];
        m.at(x, y) = !odd_y ? (!odd_x ? s.r : s.g_on_r_row) : (odd_x ? s.b : s.g_on_b_row);
      }
    }
  }
}

// A thick segment: pixels whose centre is within half_width of the segment (x0,y0)-(x1,y1).
inline void fill_segment(RgbImage& image, double x0, double y0, double x1, double y1, double half_width, Rgb colour) {
  const double dx = x1 - x0, dy = y1 - y0, length2 = dx * dx + dy * dy;
  const int lo_x = static_cast<int>(std::floor(std::min(x0, x1) - half_width)), hi_x = static_cast<int>(std::ceil(std::max(x0, x1) + half_width));
  const int lo_y = static_cast<int>(std::floor(std::min(y0, y1) - half_width)), hi_y = static_cast<int>(std::ceil(std::max(y0, y1) + half_width));
  for (int y = std::max(lo_y, 0); y <= std::min(hi_y, image.height() - 1); ++y)
    for (int x = std::max(lo_x, 0); x <= std::min(hi_x, image.width() - 1); ++x) {
      const double t = length2 > 0 ? std::clamp(((x - x0) * dx + (y - y0) * dy) / length2, 0.0, 1.0) : 0.0;
      const double ex = x - (x0 + t * dx), ey = y - (y0 + t * dy);
      if (ex * ex + ey * ey <= half_width * half_width) image.at(x, y) = colour;
    }
}

// Blue-ish colours around the dart's (hue 200..230, value and chroma comfortably inside).
inline Rgb random_blue(Noise& noise) {
  return {noise.uniform(10, 50), noise.uniform(60, 110), noise.uniform(130, 175)};
}

struct SceneOptions {
  int blobs = 3;
  int lines = 1;
  double min_radius = 1.5, max_radius = 12.0;
  int noise_amplitude = 10;
  int texture_block = 8;
};

// Textured grey with noise and random blue discs and thick lines; blobs may touch or cross the
// borders (centres are drawn over the whole image and a margin beyond it).
inline RgbImage random_scene(int width, int height, const SceneOptions& options, std::uint64_t seed) {
  Noise noise(seed);
  RgbImage image(width, height);
  paint_grey_texture(image, std::max(options.texture_block, 1), seed + 1);
  const int rmin10 = static_cast<int>(options.min_radius * 10), rmax10 = static_cast<int>(options.max_radius * 10);
  for (int k = 0; k < options.blobs; ++k) {
    const double r = noise.uniform(rmin10, rmax10) / 10.0;
    const double cx = noise.uniform(-40, width * 10 + 40) / 10.0, cy = noise.uniform(-40, height * 10 + 40) / 10.0;
    image.fill_disc(cx, cy, r, random_blue(noise));
  }
  for (int k = 0; k < options.lines; ++k) {
    const double x0 = noise.uniform(-5, width + 5), y0 = noise.uniform(-5, height + 5);
    const double x1 = noise.uniform(-5, width + 5), y1 = noise.uniform(-5, height + 5);
    fill_segment(image, x0, y0, x1, y1, noise.uniform(5, 45) / 10.0, random_blue(noise));
  }
  if (options.noise_amplitude > 0) add_noise(image, options.noise_amplitude, seed + 2);
  return image;
}

// A configuration of every field drawn at random, including the degenerate values the detector
// must make safe (leaf_size and min_pixels below 1, max_candidates beyond kMaxLeaves) and hue
// windows reaching below 0 or past 360. `small_leaves` allows leaf sizes below 4, which make
// many leaves: only for small frames.
inline rt::DetectorConfig random_config(Noise& noise, bool small_leaves) {
  static constexpr std::array<std::array<int, 2>, 8> kHueWindows{
      {{198, 234}, {0, 70}, {50, 200}, {170, 350}, {-5, 400}, {0, 360}, {180, 240}, {359, 360}}};
  rt::DetectorConfig c;
  if (noise.uniform(0, 2) == 0) {
    const auto& w = kHueWindows[static_cast<std::size_t>(noise.uniform(0, static_cast<int>(kHueWindows.size()) - 1))];
    c.hue_min_deg = w[0];
    c.hue_max_deg = w[1];
  } else {
    c.hue_min_deg = noise.uniform(-10, 355);
    c.hue_max_deg = noise.uniform(c.hue_min_deg + 1, 410);
  }
  switch (noise.uniform(0, 3)) {
    case 0: c.value_min = 0; c.value_max = 510; break;
    case 1: c.value_min = -1; c.value_max = 511; break;
    default:
      c.value_min = noise.uniform(-1, 400);
      c.value_max = noise.uniform(c.value_min + 1, 520);
  }
  static constexpr std::array<int, 8> kChroma{0, 1, 40, 2, 255, 509, 510, -3};
  c.chroma_min = noise.uniform(0, 1) == 0 ? kChroma[static_cast<std::size_t>(noise.uniform(0, 7))] : noise.uniform(0, 120);
  c.min_neighbours = noise.uniform(0, 9) == 0 ? noise.uniform(-1, 10) : noise.uniform(1, 9);
  c.min_pixels = noise.uniform(-1, 30);
  c.leaf_size = small_leaves ? noise.uniform(-1, 40) : noise.uniform(6, 40);
  c.max_candidates = noise.uniform(0, 7) == 0 ? 5000 : noise.uniform(-1, 12);
  c.position = noise.uniform(0, 1) == 0 ? rt::CandidatePosition::blob_centroid : rt::CandidatePosition::tie_centroid;
  static constexpr std::array<double, 4> kSigma{0.1, 0.0, 0.37, 1.5};
  c.base_sigma_px = kSigma[static_cast<std::size_t>(noise.uniform(0, 3))];
  return c;
}

}  // namespace dartcatch::test
