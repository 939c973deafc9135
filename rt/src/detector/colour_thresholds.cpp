// The 16-bit form of the dart-pixel criterion's thresholds (row_kernels.hpp).
#include <algorithm>

#include "detector/dart_colour.hpp"
#include "detector/row_kernels.hpp"

namespace dartcatch::rt::detail {

namespace {

struct SectorShape {
  int base;           // H' = base * C + 60 * d in this sector
  int hue_lo, hue_hi;  // hues the sector's pixels can have (closed)
};

// Indexed by ColourSector.
constexpr SectorShape kSectors[kSectorCount] = {{0, 0, 60}, {120, 60, 180}, {240, 180, 300}, {360, 300, 360}};

std::int16_t coefficient(int bound, int base) {
  return static_cast<std::int16_t>(std::clamp(bound - base, -61, 61));
}

}  // namespace

ColourThresholds make_colour_thresholds(const DetectorConfig& config) {
  const DetectorConfig safe = safe_colour_config(config);
  ColourThresholds t{};
  t.value_min = static_cast<std::int16_t>(safe.value_min);
  t.value_max = static_cast<std::int16_t>(safe.value_max);
  t.chroma_min = static_cast<std::int16_t>(std::max(safe.chroma_min, 1));
  for (int s = 0; s < kSectorCount; ++s) {
    const SectorShape& shape = kSectors[s];
    t.lo[s] = coefficient(safe.hue_min_deg, shape.base);
    t.hi[s] = coefficient(safe.hue_max_deg, shape.base);
    // A pixel of this sector has a hue in [hue_lo, hue_hi]; it can pass hue_min < hue < hue_max
    // only when the two intervals overlap.
    t.enabled[s] = safe.hue_min_deg < shape.hue_hi && safe.hue_max_deg > shape.hue_lo;
  }
  const bool blue_only =
      t.enabled[kSectorB] && !t.enabled[kSectorG] && !t.enabled[kSectorR0] && !t.enabled[kSectorR360];
  t.form = !blue_only              ? ColourForm::general
           : t.hi[kSectorB] <= 0   ? ColourForm::blue_low_red
           : t.lo[kSectorB] >= 0   ? ColourForm::blue_low_green
                                   : ColourForm::blue_only;
  return t;
}

}  // namespace dartcatch::rt::detail
