// AVX-512 (F, BW, VL) row kernels. Compiled with -mavx512f -mavx512bw -mavx512vl -mbmi2
// -mpopcnt; called only when the CPU has them (kernel_level.cpp). Everything here is in an
// anonymous namespace and uses no inline library code, so nothing compiled for AVX-512 can be
// shared with code that runs on other CPUs.
#include <immintrin.h>

#include <algorithm>
#include <cstdint>

#include "detector/pixel_rows_loop.hpp"
#include "detector/row_kernels.hpp"

namespace dartcatch::rt::detail {

namespace {

// Pixels per iteration: 32 16-bit lanes for the even columns and 32 for the odd ones.
constexpr int kStep = 64;

struct Vectors {
  __m512i value_min, value_max, chroma_min, sixty;
  __m512i half_chroma_min;  // bytes: ceil(chroma_min / 2), for the blue_low_red pre-test
  __m512i lo[kSectorCount], hi[kSectorCount];
  bool enabled[kSectorCount];
};

[[gnu::always_inline]] inline Vectors broadcast(const ColourThresholds& t) {
  Vectors v;
  v.value_min = _mm512_set1_epi16(t.value_min);
  v.value_max = _mm512_set1_epi16(t.value_max);
  v.chroma_min = _mm512_set1_epi16(t.chroma_min);
  v.sixty = _mm512_set1_epi16(60);
  v.half_chroma_min = _mm512_set1_epi8(static_cast<char>(std::min((t.chroma_min + 1) / 2, 255)));
  for (int s = 0; s < kSectorCount; ++s) {
    v.lo[s] = _mm512_set1_epi16(t.lo[s]);
    v.hi[s] = _mm512_set1_epi16(t.hi[s]);
    v.enabled[s] = t.enabled[s];
  }
  return v;
}

// lo*C < 60 d < hi*C. The tests of a pixel are made side by side and and-ed at the end: chained
// as masked compares, each waited for the one before (a compare into a mask takes 3 cycles),
// and a 128-pixel row — two iterations — had nothing else to overlap them with.
[[gnu::always_inline]] inline __mmask32 hue_test(__m512i d, __m512i chroma, __m512i lo, __m512i hi, __m512i sixty) {
  const __m512i d60 = _mm512_mullo_epi16(d, sixty);
  const __mmask32 above = _mm512_cmplt_epi16_mask(_mm512_mullo_epi16(lo, chroma), d60);
  const __mmask32 below = _mm512_cmplt_epi16_mask(d60, _mm512_mullo_epi16(hi, chroma));
  return static_cast<__mmask32>(above & below);
}

// The criterion for 32 windows given their doubled channels (row_kernels.hpp, ColourForm).
// `valued`: lanes whose B2 passes the value window, computed once for the even and odd pixels
// that share a B (only used by the blue forms, where M = B2).
template <ColourForm kForm>
[[gnu::always_inline]] inline __mmask32 classify32(__m512i r2, __m512i g2, __m512i b2, __mmask32 valued,
                                                   const Vectors& v) {
  if constexpr (kForm == ColourForm::blue_low_red) {
    const __m512i chroma = _mm512_sub_epi16(b2, r2);
    const __mmask32 blue_max = _mm512_cmpge_epi16_mask(b2, g2);
    const __mmask32 coloured = _mm512_cmpge_epi16_mask(chroma, v.chroma_min);
    const __mmask32 hue = hue_test(_mm512_sub_epi16(r2, g2), chroma, v.lo[kSectorB], v.hi[kSectorB], v.sixty);
    return static_cast<__mmask32>((valued & blue_max) & (coloured & hue));
  } else if constexpr (kForm == ColourForm::blue_low_green) {
    const __m512i chroma = _mm512_sub_epi16(b2, g2);
    const __mmask32 blue_max = _mm512_cmpge_epi16_mask(b2, r2);
    const __mmask32 coloured = _mm512_cmpge_epi16_mask(chroma, v.chroma_min);
    const __mmask32 hue = hue_test(_mm512_sub_epi16(r2, g2), chroma, v.lo[kSectorB], v.hi[kSectorB], v.sixty);
    return static_cast<__mmask32>((valued & blue_max) & (coloured & hue));
  } else if constexpr (kForm == ColourForm::blue_only) {
    const __m512i chroma = _mm512_sub_epi16(b2, _mm512_min_epi16(r2, g2));
    const __mmask32 blue_max = _mm512_cmpge_epi16_mask(b2, _mm512_max_epi16(r2, g2));
    const __mmask32 coloured = _mm512_cmpge_epi16_mask(chroma, v.chroma_min);
    const __mmask32 hue = hue_test(_mm512_sub_epi16(r2, g2), chroma, v.lo[kSectorB], v.hi[kSectorB], v.sixty);
    return static_cast<__mmask32>((valued & blue_max) & (coloured & hue));
  } else {
    const __m512i max = _mm512_max_epi16(_mm512_max_epi16(r2, g2), b2);
    const __m512i min = _mm512_min_epi16(_mm512_min_epi16(r2, g2), b2);
    const __m512i chroma = _mm512_sub_epi16(max, min);
    const __mmask32 base = static_cast<__mmask32>(
        (_mm512_cmpgt_epi16_mask(max, v.value_min) & _mm512_cmplt_epi16_mask(max, v.value_max)) &
        _mm512_cmpge_epi16_mask(chroma, v.chroma_min));
    __mmask32 dart = 0;
    if (v.enabled[kSectorB]) {
      const __mmask32 in = _mm512_cmpeq_epi16_mask(max, b2);
      dart |= in & hue_test(_mm512_sub_epi16(r2, g2), chroma, v.lo[kSectorB], v.hi[kSectorB], v.sixty);
    }
    if (v.enabled[kSectorG]) {
      const __mmask32 in = _mm512_cmpeq_epi16_mask(max, g2);
      dart |= in & hue_test(_mm512_sub_epi16(b2, r2), chroma, v.lo[kSectorG], v.hi[kSectorG], v.sixty);
    }
    if (v.enabled[kSectorR0] || v.enabled[kSectorR360]) {
      const __mmask32 in = _mm512_cmpeq_epi16_mask(max, r2);
      const __m512i d = _mm512_sub_epi16(g2, b2);
      const __mmask32 negative = _mm512_cmplt_epi16_mask(d, _mm512_setzero_si512());
      if (v.enabled[kSectorR0]) {
        dart |= (in & ~negative) & hue_test(d, chroma, v.lo[kSectorR0], v.hi[kSectorR0], v.sixty);
      }
      if (v.enabled[kSectorR360]) {
        dart |= (in & negative) & hue_test(d, chroma, v.lo[kSectorR360], v.hi[kSectorR360], v.sixty);
      }
    }
    return static_cast<__mmask32>(dart & base);
  }
}

// 64 plane pixels starting at an even-parity column, stored as 0/1 bytes. A 16-bit word k of the
// R row holds (R, G) of columns 2k, 2k+1 and of the B row (G, B): even pixel 2k takes R_k,
// G_k + G'_k, B_k; odd pixel 2k+1 takes R_{k+1}, G_k + G'_{k+1}, B_k. Reads r and b at [0, 66).
// The tail variant reads only the bytes its masks select (masked loads do not fault on the
// bytes they skip), so the row's last pixels need no copy. Returns false only when none of the
// 64 is a dart pixel (true may still mean none: it is the filter's hint to skip a row).
struct TailMasks {
  __mmask64 first, next;  // bytes of r/b at [0, 64) and at [2, 66) the row holds
};

template <ColourForm kForm, bool kTail = false>
[[gnu::always_inline]] inline bool classify64(const std::uint8_t* r, const std::uint8_t* b, const Vectors& v,
                                              std::uint8_t* out, TailMasks tail = {}) {
  const __m512i low = _mm512_set1_epi16(0x00FF);
  __m512i r_words, r_next, b_words, b_next;
  if constexpr (kTail) {
    r_words = _mm512_maskz_loadu_epi8(tail.first, r);
    r_next = _mm512_maskz_loadu_epi8(tail.next, r + 2);
    b_words = _mm512_maskz_loadu_epi8(tail.first, b);
    b_next = _mm512_maskz_loadu_epi8(tail.next, b + 2);
  } else {
    r_words = _mm512_loadu_si512(r);
    r_next = _mm512_loadu_si512(r + 2);
    b_words = _mm512_loadu_si512(b);
    b_next = _mm512_loadu_si512(b + 2);
  }
  if constexpr (kForm == ColourForm::blue_low_red) {
    // In this form a dart pixel has C = B2 - R2 >= chroma_min, so B - R >= ceil(chroma_min / 2)
    // with its own B (odd bytes of the B row) and R (the even byte before or after it in the R
    // row). Most of a frame has no such pixel: one byte test of the 64 skips the rest, with the
    // same zeros the full test would give.
    const __m512i b_minus_r_even = _mm512_subs_epu8(b_words, _mm512_slli_epi16(r_words, 8));
    const __m512i b_minus_r_odd = _mm512_subs_epu8(b_words, _mm512_slli_epi16(r_next, 8));
    const __mmask64 odd_bytes = 0xAAAAAAAAAAAAAAAAull;
    const __mmask64 maybe = _mm512_mask_cmpge_epu8_mask(odd_bytes, _mm512_max_epu8(b_minus_r_even, b_minus_r_odd),
                                                        v.half_chroma_min);
    if (maybe == 0) {
      _mm512_storeu_si512(out, _mm512_setzero_si512());
      return false;
    }
  }
  const __m512i red = _mm512_and_si512(r_words, low);
  const __m512i green_r = _mm512_srli_epi16(r_words, 8);
  const __m512i green_b = _mm512_and_si512(b_words, low);
  const __m512i blue = _mm512_srli_epi16(b_words, 8);
  const __m512i red_next = _mm512_and_si512(r_next, low);
  const __m512i green_b_next = _mm512_and_si512(b_next, low);
  const __m512i b2 = _mm512_add_epi16(blue, blue);
  __mmask32 valued = ~0u;
  if constexpr (kForm != ColourForm::general) {
    valued = static_cast<__mmask32>(_mm512_cmpgt_epi16_mask(b2, v.value_min) & _mm512_cmplt_epi16_mask(b2, v.value_max));
  }
  const __mmask32 even =
      classify32<kForm>(_mm512_add_epi16(red, red), _mm512_add_epi16(green_r, green_b), b2, valued, v);
  const __mmask32 odd = classify32<kForm>(_mm512_add_epi16(red_next, red_next),
                                          _mm512_add_epi16(green_r, green_b_next), b2, valued, v);
  // Even pixels are the low byte of each word, odd ones the high byte.
  _mm512_storeu_si512(out, _mm512_or_si512(_mm512_maskz_mov_epi16(even, _mm512_set1_epi16(0x0001)),
                                           _mm512_maskz_mov_epi16(odd, _mm512_set1_epi16(0x0100))));
  return (even | odd) != 0;
}

// How a window's plane rows split into 64-pixel steps; the same for every row of a window.
struct RowShape {
  int n;         // plane pixels per row
  int start;     // 1 when pixel 0 sits at an odd sensor column (done by the scalar code)
  int body_end;  // steps start below this: each reads columns [i, i + 66), inside [0, n]
  int tail;      // where the masked last step starts (n when there is none)
  TailMasks masks;
};

RowShape row_shape(int n, int x_parity) {
  RowShape shape{n, x_parity != 0 ? 1 : 0, 0, 0, {}};
  int i = shape.start;
  while (i + kStep + 1 <= n) i += kStep;
  shape.body_end = i;
  shape.tail = i;
  const int columns = n + 1 - i;  // 1..65 bytes of each row remain
  shape.masks.first = columns >= 64 ? ~0ull : (1ull << columns) - 1;
  shape.masks.next = columns - 2 >= 64 ? ~0ull : columns <= 2 ? 0ull : (1ull << (columns - 2)) - 1;
  return shape;
}

// One plane row: the steps, then the last pixels through masked loads, whose lanes past the
// row compute garbage that the final zero store overwrites. Returns false only when the row
// has no dart pixel.
template <ColourForm kForm>
[[gnu::always_inline]] inline bool classify_row(const std::uint8_t* r_row, const std::uint8_t* b_row,
                                                const RowShape& shape, const ColourThresholds& t,
                                                const Vectors& v, std::uint8_t* out) {
  bool any = false;
  if (shape.start != 0) {
    // Pixel 0 sits at an odd sensor column; from pixel 1 on the columns pair up as even/odd.
    classify_pixels_scalar(r_row, b_row, 1, 1, t, out);
    any = out[0] != 0;
  }
  for (int i = shape.start; i < shape.body_end; i += kStep) any |= classify64<kForm>(r_row + i, b_row + i, v, out + i);
  if (shape.tail < shape.n) {
    any |= classify64<kForm, true>(r_row + shape.tail, b_row + shape.tail, v, out + shape.tail, shape.masks);
  }
  _mm512_storeu_si512(out + shape.n, _mm512_setzero_si512());
  return any;
}

[[gnu::always_inline]] inline int filter_row(const std::uint8_t* above, const std::uint8_t* here,
                                             const std::uint8_t* below, int n, __m512i need, std::uint64_t* bits,
                                             int* dart_pixels) {
  int kept = 0, dart_count = 0;
  for (int i = 0, word = 0; i < n; i += 64, ++word) {
    const __m512i centre = _mm512_loadu_si512(here + i);
    // Beyond n every byte is zero, so the centre test also clears the bits past the row.
    const __mmask64 dart = _mm512_test_epi8_mask(centre, centre);
    if (dart == 0) {
      bits[word] = 0;  // nothing to keep: most of a frame
      continue;
    }
    __m512i sum = _mm512_add_epi8(_mm512_loadu_si512(above + i - 1), _mm512_loadu_si512(above + i));
    sum = _mm512_add_epi8(sum, _mm512_loadu_si512(above + i + 1));
    sum = _mm512_add_epi8(sum, _mm512_loadu_si512(here + i - 1));
    sum = _mm512_add_epi8(sum, centre);
    sum = _mm512_add_epi8(sum, _mm512_loadu_si512(here + i + 1));
    sum = _mm512_add_epi8(sum, _mm512_loadu_si512(below + i - 1));
    sum = _mm512_add_epi8(sum, _mm512_loadu_si512(below + i));
    sum = _mm512_add_epi8(sum, _mm512_loadu_si512(below + i + 1));
    const __mmask64 keep = _mm512_mask_cmpge_epu8_mask(dart, sum, need);
    bits[word] = keep;
    kept += static_cast<int>(_mm_popcnt_u64(keep));
    dart_count += static_cast<int>(_mm_popcnt_u64(dart));
  }
  *dart_pixels += dart_count;
  return kept;
}

template <ColourForm kForm>
[[gnu::noinline]] PixelRowsTotals pixel_rows_of(const PixelRowsJob& job) {
  const Vectors v = broadcast(*job.thresholds);
  const __m512i need = _mm512_set1_epi8(static_cast<char>(job.min_neighbours));
  const int n = job.width;
  const RowShape shape = row_shape(n, job.x_parity);
  return run_pixel_rows(
      job,
      [&](const std::uint8_t* r_row, const std::uint8_t* b_row, std::uint8_t* out) {
        return classify_row<kForm>(r_row, b_row, shape, *job.thresholds, v, out);
      },
      [&](const std::uint8_t* above, const std::uint8_t* here, const std::uint8_t* below, std::uint64_t* bits,
          int* dart_pixels) { return filter_row(above, here, below, n, need, bits, dart_pixels); });
}

PixelRowsTotals pixel_rows(const PixelRowsJob& job) {
  return for_colour_form(job.thresholds->form, [&](auto form) { return pixel_rows_of<form.value>(job); });
}

constexpr RowKernels kAvx512{pixel_rows};

}  // namespace

const RowKernels* avx512_row_kernels() { return &kAvx512; }

}  // namespace dartcatch::rt::detail
