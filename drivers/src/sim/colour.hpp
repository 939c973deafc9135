#pragma once
// Colour arithmetic shared by the background painter and the tests' expectations.
#include <algorithm>

namespace dartcatch::sim::detail {

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;  // 0..255
};

// The flight's blue (hue ≈ 217°) before its per-vane Lambert factor.
inline constexpr Rgb kDartBlue{30.0, 80.0, 160.0};

// HSV hue in degrees [0, 360); 0 for greys.
inline double hue_deg(const Rgb& c) {
  const double hi = std::max({c.r, c.g, c.b});
  const double lo = std::min({c.r, c.g, c.b});
  const double d = hi - lo;
  if (d <= 0.0) return 0.0;
  double h = 0.0;
  if (hi == c.r) h = 60.0 * (c.g - c.b) / d;
  else if (hi == c.g) h = 120.0 + 60.0 * (c.b - c.r) / d;
  else h = 240.0 + 60.0 * (c.r - c.g) / d;
  return h < 0.0 ? h + 360.0 : h;
}

inline double chroma(const Rgb& c) {
  return std::max({c.r, c.g, c.b}) - std::min({c.r, c.g, c.b});
}

// The band kept free of background colours, wider than the detector's 198–234° so noise and
// mosaic mixing cannot push a background colour into the detector's window.
inline bool in_dart_band(const Rgb& c) {
  const double h = hue_deg(c);
  return chroma(c) >= 15.0 && h >= 190.0 && h <= 245.0;
}

}  // namespace dartcatch::sim::detail
