#pragma once
// The per-pixel stages of FastDetector, one plane row at a time, in one table per instruction
// set (docs/detector.md, "The fast detector"). This header is included by translation units
// compiled with -mavx2 / -mavx512*: it declares plain data and functions only, no inline code,
// so no function compiled for a wider instruction set can be picked by the linker for code that
// runs on a narrower CPU.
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

struct RowKernels {
  // Dart mask of one plane row of n >= 1 pixels: out[i] = 1 when the 2x2 window at columns
  // i, i+1 of (r_row, b_row) is a dart pixel, else 0; column i + x_parity even holds R in r_row.
  // Reads r_row and b_row at [0, n]; writes out[0, n + 64), the part from n on as zeros.
  void (*classify_row)(const std::uint8_t* r_row, const std::uint8_t* b_row, int n, int x_parity,
                      const ColourThresholds& thresholds, std::uint8_t* out);
  // 3x3 filter of one row (step 4): bit i of bits (64 per word, LSB first) is set when here[i]
  // is 1 and the nine mask bytes around it sum to at least min_neighbours (0..10). Every row is
  // readable and zero on [-64, 0) and [n, n + 64); a missing neighbour row is a zero row.
  // Writes words [0, (n + 63) / 64), the bits from n on as zeros; returns the number set, and
  // adds the dart pixels of `here` to *dart_pixels (each row passes through here exactly once).
  int (*filter_row)(const std::uint8_t* above, const std::uint8_t* here, const std::uint8_t* below,
                    int n, int min_neighbours, std::uint64_t* bits, int* dart_pixels);
};

const RowKernels& scalar_row_kernels();
// Defined only when the binary is built with that instruction set's kernels.
const RowKernels* avx2_row_kernels();
const RowKernels* avx512_row_kernels();

// The table of `level`, which must run here (kernel_level_runs_here); kernel_level.cpp.
const RowKernels& row_kernels_for(KernelLevel level);

}  // namespace dartcatch::rt::detail
