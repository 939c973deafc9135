#pragma once
// The per-pixel stages of FastDetector, one plane row at a time, in one table per instruction
// set (docs/detector.md, "The fast detector"). This header is included by translation units
// compiled with -mavx2 / -mavx512*: it declares plain data and functions only, no inline code,
// so no function compiled for a wider instruction set can be picked by the linker for code that
// runs on a narrower CPU.
#include <cstddef>
#include <cstdint>

#include "dartcatch/rt/detector/detector_config.hpp"

namespace dartcatch::rt {
enum class KernelLevel : int;  // kernel_level.hpp (not included: it brings library headers)
}

namespace dartcatch::rt::detail {

// The four hue sectors of the integer criterion, by which channel is the maximum: R with
// G2 >= B2 (hue 0..60), G (60..180), B (180..300), R with G2 < B2 (300..360).
enum ColourSector : int { kSectorR0 = 0, kSectorG = 1, kSectorB = 2, kSectorR360 = 3, kSectorCount = 4 };

// Which special case of the criterion a configuration allows the SIMD kernels to use
// (docs/detector.md, "The fast detector"). Each gives exactly the general answer:
// - blue_only: only the blue sector is enabled, so M must be B2.
// - blue_low_red: blue only, and hi[B] <= 0, so a passing pixel has d = R2 - G2 < 0: the
//   minimum is R2 and C = B2 - R2 (when d >= 0 the hue test fails with that C too, and C >= 1
//   implies B2 > R2). The dart's default window (198..234 deg) is this case.
// - blue_low_green: blue only, and lo[B] >= 0, so d > 0: the minimum is G2, C = B2 - G2.
enum class ColourForm : int { general = 0, blue_only = 1, blue_low_red = 2, blue_low_green = 3 };

// The dart-pixel criterion rewritten for 16-bit lanes, exactly equivalent to
// is_dart_colour() (docs/detector.md, "The fast detector"): in sector s the hue test
// hue_min*C < H' < hue_max*C becomes lo[s]*C < 60*d < hi[s]*C, where d is the sector's channel
// difference and lo/hi are the hue bounds minus the sector's base, clamped to [-61, 61]
// (|60 d| <= 60 C, so any coefficient beyond 61 decides the same way as 61).
struct ColourThresholds {
  std::int16_t value_min;   // M > value_min (clamped to [-1, 511])
  std::int16_t value_max;   // M < value_max (clamped to [-1, 511])
  std::int16_t chroma_min;  // C >= chroma_min (at least 1: C > 0 is required too)
  std::int16_t lo[kSectorCount];
  std::int16_t hi[kSectorCount];
  bool enabled[kSectorCount];  // false when no hue of the sector lies in the window
  ColourForm form;
};

ColourThresholds make_colour_thresholds(const DetectorConfig& config);

// Steps 2-4 of one window (docs/detector.md): every plane row classified into a rolling dart
// mask row and filtered into its bit row.
struct PixelRowsJob {
  const std::uint8_t* image;  // the window's first mosaic row
  std::ptrdiff_t stride;      // bytes between mosaic rows
  int width, height;          // the plane: (window width - 1) x (window height - 1), both >= 1
  int y_parity, x_parity;     // sensor parity of the window's first row and column (0: R there)
  const ColourThresholds* thresholds;
  int min_neighbours;  // 0..10
  // Four mask rows, mask_stride apart, each readable on [-64, width + 64); the fourth is all
  // zero and stays so (the missing neighbour of the first and last rows).
  std::uint8_t* mask;
  std::size_t mask_stride;
  std::uint64_t* bits;  // height rows of words_per_row words: the filtered plane (bits past width zero)
  std::size_t words_per_row;
  std::int32_t* kept;  // height entries: filtered pixels of each plane row
  // 0, or: mosaic rows [0, prefetch_ahead + 3) are in the cache already, and each step
  // prefetches the row that many rows ahead of the rows it classifies.
  int prefetch_ahead;
};

struct PixelRowsTotals {
  int dart_pixels;      // after classification
  int filtered_pixels;  // after the filter
};

// The contracts each level's loop keeps, row by row:
// - classify: out[i] = 1 when the 2x2 window at columns i, i+1 of (r_row, b_row) is a dart
//   pixel, else 0; column i + x_parity even holds R in r_row. Reads the rows at [0, n]; writes
//   out[0, n + 64), the part from n on as zeros.
// - filter: bit i of bits (64 per word, LSB first) is set when here[i] is 1 and the nine mask
//   bytes around it sum to at least min_neighbours. Writes words [0, (n + 63) / 64), the bits
//   from n on as zeros.
struct RowKernels {
  PixelRowsTotals (*pixel_rows)(const PixelRowsJob& job);
};

// The portable classification of n pixels (the SIMD levels use it for a window's first pixel
// when it sits at an odd sensor column).
void classify_pixels_scalar(const std::uint8_t* r_row, const std::uint8_t* b_row, int n, int x_parity,
                            const ColourThresholds& thresholds, std::uint8_t* out);

const RowKernels& scalar_row_kernels();
// Defined only when the binary is built with that instruction set's kernels.
const RowKernels* avx2_row_kernels();
const RowKernels* avx512_row_kernels();

// The table of `level`, which must run here (kernel_level_runs_here); kernel_level.cpp.
const RowKernels& row_kernels_for(KernelLevel level);

}  // namespace dartcatch::rt::detail
