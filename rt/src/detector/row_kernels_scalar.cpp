// Portable row kernels: the 16-bit sector form of the criterion one pixel at a time. It runs
// on any CPU (the fallback below AVX2) and is the plain statement of what the SIMD kernels do
// lane by lane.
#include <algorithm>
#include <cstring>

#include "detector/pixel_rows_loop.hpp"
#include "detector/row_kernels.hpp"

namespace dartcatch::rt::detail {

namespace {

bool sector_passes(int d, int chroma, int lo, int hi) {
  const int d60 = 60 * d;
  return lo * chroma < d60 && d60 < hi * chroma;
}

bool is_dart(int r2, int g2, int b2, const ColourThresholds& t) {
  const int max = std::max({r2, g2, b2});
  const int min = std::min({r2, g2, b2});
  const int chroma = max - min;
  if (max <= t.value_min || max >= t.value_max || chroma < t.chroma_min) return false;
  // A pixel whose maximum is shared by two channels belongs to both sectors; both formulas
  // give the same H' there, so either answers.
  bool dart = false;
  if (max == r2) {
    const int s = g2 >= b2 ? kSectorR0 : kSectorR360;
    dart |= t.enabled[s] && sector_passes(g2 - b2, chroma, t.lo[s], t.hi[s]);
  }
  if (max == g2) dart |= t.enabled[kSectorG] && sector_passes(b2 - r2, chroma, t.lo[kSectorG], t.hi[kSectorG]);
  if (max == b2) dart |= t.enabled[kSectorB] && sector_passes(r2 - g2, chroma, t.lo[kSectorB], t.hi[kSectorB]);
  return dart;
}

int filter_row(const std::uint8_t* above, const std::uint8_t* here, const std::uint8_t* below, int n,
               int min_neighbours, std::uint64_t* bits, int* dart_pixels) {
  int count = 0;
  std::memset(bits, 0, static_cast<std::size_t>((n + 63) / 64) * sizeof(std::uint64_t));
  for (int i = 0; i < n; ++i) {
    if (here[i] == 0) continue;
    ++*dart_pixels;
    int sum = 0;
    for (int dx = -1; dx <= 1; ++dx) sum += above[i + dx] + here[i + dx] + below[i + dx];
    if (sum >= min_neighbours) {
      bits[i >> 6] |= std::uint64_t{1} << (i & 63);
      ++count;
    }
  }
  return count;
}

PixelRowsTotals pixel_rows(const PixelRowsJob& job) {
  const ColourThresholds& t = *job.thresholds;
  const int n = job.width;
  return run_pixel_rows(
      job,
      [&](const std::uint8_t* r_row, const std::uint8_t* b_row, std::uint8_t* out) {
        classify_pixels_scalar(r_row, b_row, n, job.x_parity, t, out);
        std::memset(out + n, 0, 64);
        return true;  // the filter finds empty rows itself
      },
      [&](const std::uint8_t* above, const std::uint8_t* here, const std::uint8_t* below, std::uint64_t* bits,
          int* dart_pixels) { return filter_row(above, here, below, n, job.min_neighbours, bits, dart_pixels); });
}

constexpr RowKernels kScalar{pixel_rows};

}  // namespace

void classify_pixels_scalar(const std::uint8_t* r_row, const std::uint8_t* b_row, int n, int x_parity,
                            const ColourThresholds& t, std::uint8_t* out) {
  for (int i = 0; i < n; ++i) {
    const int px = (i + x_parity) & 1;
    const int r2 = 2 * r_row[i + px];
    const int g2 = r_row[i + 1 - px] + b_row[i + px];
    const int b2 = 2 * b_row[i + 1 - px];
    out[i] = is_dart(r2, g2, b2, t) ? 1 : 0;
  }
}

const RowKernels& scalar_row_kernels() { return kScalar; }

}  // namespace dartcatch::rt::detail
