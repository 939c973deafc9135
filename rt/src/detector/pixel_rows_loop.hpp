#pragma once
// The row loop of steps 2-4 (docs/detector.md, "The fast detector"), one copy per instruction
// set: each row-kernel translation unit includes this header and instantiates the loop with its
// own classify and filter, so the whole window runs in one call with the constants broadcast
// once, and no per-row indirect call. The anonymous namespace is deliberate: every translation
// unit gets its own copy, compiled with its own instruction set, and the linker can never hand
// one unit's copy to another.
#include <cstdint>
#include <type_traits>

#include "detector/row_kernels.hpp"

namespace dartcatch::rt::detail {
namespace {

// Asks for mosaic row `row`'s lines, if the window has that row: a prefetch retires at once, so
// the misses overlap the rows being classified (a load would hold the core until it returned).
[[gnu::always_inline]] inline void prefetch_mosaic_row(const PixelRowsJob& job, int row) {
  if (row > job.height) return;  // the window has height + 1 mosaic rows
  const std::uint8_t* line = job.image + static_cast<std::ptrdiff_t>(row) * job.stride;
  for (int x = 0; x <= job.width; x += 64) __builtin_prefetch(line + x);
  __builtin_prefetch(line + job.width);  // the last line, when the row starts mid-line
}

// classify(r_row, b_row, out) -> any: one plane row's dart mask into out (row_kernels.hpp's
// contract for classify); false only when the row has no dart pixel. filter(above, here, below,
// bits, &dart_pixels) -> kept: one row's 3x3 filter. A row without dart pixels keeps none, so
// its filter is skipped (most rows of a frame).
template <class Classify, class Filter>
[[gnu::always_inline]] inline PixelRowsTotals run_pixel_rows(const PixelRowsJob& job, Classify&& classify,
                                                             Filter&& filter) {
  std::uint8_t* slots[3] = {job.mask, job.mask + job.mask_stride, job.mask + 2 * job.mask_stride};
  const std::uint8_t* zero_row = job.mask + 3 * job.mask_stride;
  auto classify_plane_row = [&](int j, std::uint8_t* out) -> bool {
    // Which window row holds R depends on the SENSOR row parity, so any offset works.
    const int py = (j + job.y_parity) & 1;
    return classify(job.image + (j + py) * job.stride, job.image + (j + 1 - py) * job.stride, out);
  };
  PixelRowsTotals totals{0, 0};
  // Rolling rows: `above`, `here`, `below` are plane rows j - 1, j, j + 1; the slot row j - 1
  // leaves takes row j + 2.
  std::uint8_t* above = slots[2];
  std::uint8_t* here = slots[0];
  std::uint8_t* below = slots[1];
  bool here_any = classify_plane_row(0, here);
  bool below_any = job.height > 1 && classify_plane_row(1, below);
  for (int j = 0; j < job.height; ++j) {
    std::uint64_t* bits = job.bits + static_cast<std::size_t>(j) * job.words_per_row;
    int kept = 0;
    if (here_any) {
      const std::uint8_t* above_row = j > 0 ? above : zero_row;
      const std::uint8_t* below_row = j + 1 < job.height ? below : zero_row;
      kept = filter(above_row, here, below_row, bits, &totals.dart_pixels);
    } else {
      for (std::size_t w = 0; w < job.words_per_row; ++w) bits[w] = 0;
    }
    job.kept[j] = kept;
    totals.filtered_pixels += kept;
    std::uint8_t* free_slot = above;
    above = here;
    here = below;
    here_any = below_any;
    below = free_slot;
    if (job.prefetch_ahead > 0) prefetch_mosaic_row(job, j + 3 + job.prefetch_ahead);
    below_any = j + 2 < job.height && classify_plane_row(j + 2, below);
  }
  return totals;
}

// f(std::integral_constant<ColourForm, form>{}): one instantiation per form, so each loop keeps
// its constants in registers (one loop holding all four forms shared one frame and spilled them).
template <class F>
[[gnu::always_inline]] inline PixelRowsTotals for_colour_form(ColourForm form, F&& f) {
  switch (form) {
    case ColourForm::blue_low_red: return f(std::integral_constant<ColourForm, ColourForm::blue_low_red>{});
    case ColourForm::blue_low_green: return f(std::integral_constant<ColourForm, ColourForm::blue_low_green>{});
    case ColourForm::blue_only: return f(std::integral_constant<ColourForm, ColourForm::blue_only>{});
    case ColourForm::general: break;
  }
  return f(std::integral_constant<ColourForm, ColourForm::general>{});
}

}  // namespace
}  // namespace dartcatch::rt::detail
