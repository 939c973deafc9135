#pragma once
// The dart-pixel criterion on one 2x2 mosaic window (docs/detector.md, step 3). Integers only,
// so a SIMD kernel can reproduce it exactly; all products stay below 2^18.
#include <algorithm>

#include "dartcatch/rt/detector/detector_config.hpp"

namespace dartcatch::rt::detail {

// Colour of one 2x2 window in units of 1/510: r2 = 2R, g2 = G_a + G_b, b2 = 2B.
struct WindowColour {
  int r2, g2, b2;
};

// Hue numerator H' with hue_deg = H' / C (C = max - min > 0). The branch order R, G, B decides
// ties in the maximum; hue is continuous there, so every branch would give the same H'.
inline int hue_numerator(const WindowColour& c, int max, int chroma) {
  if (max == c.r2) return 60 * (c.g2 - c.b2) + (c.g2 < c.b2 ? 360 * chroma : 0);
  if (max == c.g2) return 120 * chroma + 60 * (c.b2 - c.r2);
  return 240 * chroma + 60 * (c.r2 - c.g2);
}

// The colour thresholds clamped to where they still mean the same (docs/detector.md,
// "Defaults"): hue ratios lie in [0, 360] and values in [0, 510], so a hue bound outside
// [-1, 361] or a value bound outside [-1, 511] acts as those; clamping keeps every product
// far from int overflow whatever the configuration says.
inline DetectorConfig safe_colour_config(DetectorConfig cfg) {
  cfg.hue_min_deg = std::clamp(cfg.hue_min_deg, -1, 361);
  cfg.hue_max_deg = std::clamp(cfg.hue_max_deg, -1, 361);
  cfg.value_min = std::clamp(cfg.value_min, -1, 511);
  cfg.value_max = std::clamp(cfg.value_max, -1, 511);
  cfg.chroma_min = std::clamp(cfg.chroma_min, 0, 511);
  return cfg;
}

inline bool is_dart_colour(const WindowColour& c, const DetectorConfig& cfg) {
  const int max = std::max({c.r2, c.g2, c.b2});
  const int min = std::min({c.r2, c.g2, c.b2});
  const int chroma = max - min;
  if (chroma <= 0 || chroma < cfg.chroma_min) return false;
  if (max <= cfg.value_min || max >= cfg.value_max) return false;
  const int h = hue_numerator(c, max, chroma);
  return cfg.hue_min_deg * chroma < h && h < cfg.hue_max_deg * chroma;
}

}  // namespace dartcatch::rt::detail
