// AVX2 row kernels. Compiled with -mavx2 -mbmi2 -mpopcnt; called only when the CPU has them
// (kernel_level.cpp). Everything here is in an anonymous namespace and uses no inline library
// code, so nothing compiled for AVX2 can be shared with code that runs on other CPUs.
#include <immintrin.h>

#include <algorithm>
#include <cstdint>

#include "detector/pixel_rows_loop.hpp"
#include "detector/row_kernels.hpp"

namespace dartcatch::rt::detail {

namespace {

// Pixels per iteration: 16 16-bit lanes for the even columns and 16 for the odd ones.
constexpr int kStep = 32;

struct Vectors {
  // AVX2 compares only "greater than" and "equal": x >= m is x > m - 1.
  __m256i value_min, value_max, chroma_min_minus_1, sixty, minus_one;
  // Bytes, for the blue_low_red pre-test: ceil(chroma_min / 2) - 1, and the odd bytes of a word.
  __m256i half_chroma_min_minus_1, odd_bytes;
  __m256i lo[kSectorCount], hi[kSectorCount];
  bool enabled[kSectorCount];
};

[[gnu::always_inline]] inline Vectors broadcast(const ColourThresholds& t) {
  Vectors v;
  v.value_min = _mm256_set1_epi16(t.value_min);
  v.value_max = _mm256_set1_epi16(t.value_max);
  v.chroma_min_minus_1 = _mm256_set1_epi16(static_cast<std::int16_t>(t.chroma_min - 1));
  v.sixty = _mm256_set1_epi16(60);
  v.half_chroma_min_minus_1 =
      _mm256_set1_epi8(static_cast<char>(std::min((t.chroma_min + 1) / 2, 255) - 1));
  v.odd_bytes = _mm256_set1_epi16(static_cast<std::int16_t>(0xFF00));
  v.minus_one = _mm256_set1_epi16(-1);
  for (int s = 0; s < kSectorCount; ++s) {
    v.lo[s] = _mm256_set1_epi16(t.lo[s]);
    v.hi[s] = _mm256_set1_epi16(t.hi[s]);
    v.enabled[s] = t.enabled[s];
  }
  return v;
}

[[gnu::always_inline]] inline __m256i load(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// a >= b on signed 16-bit lanes: not (b > a).
[[gnu::always_inline]] inline __m256i at_least(__m256i a, __m256i b, const Vectors& v) {
  return _mm256_xor_si256(_mm256_cmpgt_epi16(b, a), v.minus_one);
}

// lo*C < 60 d < hi*C, as all-ones lanes.
[[gnu::always_inline]] inline __m256i hue_test(__m256i d, __m256i chroma, __m256i lo, __m256i hi, __m256i sixty) {
  const __m256i d60 = _mm256_mullo_epi16(d, sixty);
  return _mm256_and_si256(_mm256_cmpgt_epi16(d60, _mm256_mullo_epi16(lo, chroma)),
                          _mm256_cmpgt_epi16(_mm256_mullo_epi16(hi, chroma), d60));
}

// The criterion for 16 windows given their doubled channels (row_kernels.hpp, ColourForm), as
// all-ones lanes. `valued`: lanes whose B2 passes the value window (blue forms, where M = B2).
template <ColourForm kForm>
[[gnu::always_inline]] inline __m256i classify16(__m256i r2, __m256i g2, __m256i b2, __m256i valued,
                                                 const Vectors& v) {
  if constexpr (kForm == ColourForm::blue_low_red || kForm == ColourForm::blue_low_green ||
                kForm == ColourForm::blue_only) {
    __m256i chroma, in;
    if constexpr (kForm == ColourForm::blue_low_red) {
      chroma = _mm256_sub_epi16(b2, r2);
      in = at_least(b2, g2, v);
    } else if constexpr (kForm == ColourForm::blue_low_green) {
      chroma = _mm256_sub_epi16(b2, g2);
      in = at_least(b2, r2, v);
    } else {
      chroma = _mm256_sub_epi16(b2, _mm256_min_epi16(r2, g2));
      in = at_least(b2, _mm256_max_epi16(r2, g2), v);
    }
    in = _mm256_and_si256(_mm256_and_si256(in, valued), _mm256_cmpgt_epi16(chroma, v.chroma_min_minus_1));
    return _mm256_and_si256(in, hue_test(_mm256_sub_epi16(r2, g2), chroma, v.lo[kSectorB], v.hi[kSectorB], v.sixty));
  } else {
    const __m256i max = _mm256_max_epi16(_mm256_max_epi16(r2, g2), b2);
    const __m256i min = _mm256_min_epi16(_mm256_min_epi16(r2, g2), b2);
    const __m256i chroma = _mm256_sub_epi16(max, min);
    const __m256i base = _mm256_and_si256(
        _mm256_and_si256(_mm256_cmpgt_epi16(max, v.value_min), _mm256_cmpgt_epi16(v.value_max, max)),
        _mm256_cmpgt_epi16(chroma, v.chroma_min_minus_1));
    __m256i dart = _mm256_setzero_si256();
    if (v.enabled[kSectorB]) {
      const __m256i pass = hue_test(_mm256_sub_epi16(r2, g2), chroma, v.lo[kSectorB], v.hi[kSectorB], v.sixty);
      dart = _mm256_or_si256(dart, _mm256_and_si256(_mm256_cmpeq_epi16(max, b2), pass));
    }
    if (v.enabled[kSectorG]) {
      const __m256i pass = hue_test(_mm256_sub_epi16(b2, r2), chroma, v.lo[kSectorG], v.hi[kSectorG], v.sixty);
      dart = _mm256_or_si256(dart, _mm256_and_si256(_mm256_cmpeq_epi16(max, g2), pass));
    }
    if (v.enabled[kSectorR0] || v.enabled[kSectorR360]) {
      const __m256i in = _mm256_cmpeq_epi16(max, r2);
      const __m256i d = _mm256_sub_epi16(g2, b2);
      const __m256i negative = _mm256_cmpgt_epi16(_mm256_setzero_si256(), d);
      if (v.enabled[kSectorR0]) {
        const __m256i pass = hue_test(d, chroma, v.lo[kSectorR0], v.hi[kSectorR0], v.sixty);
        dart = _mm256_or_si256(dart, _mm256_and_si256(_mm256_andnot_si256(negative, in), pass));
      }
      if (v.enabled[kSectorR360]) {
        const __m256i pass = hue_test(d, chroma, v.lo[kSectorR360], v.hi[kSectorR360], v.sixty);
        dart = _mm256_or_si256(dart, _mm256_and_si256(_mm256_and_si256(negative, in), pass));
      }
    }
    return _mm256_and_si256(dart, base);
  }
}

// 32 plane pixels starting at an even-parity column, stored as 0/1 bytes (the word layout is
// the AVX-512 kernel's). Reads r and b at [0, 34). Returns false only when none of the 32 is a
// dart pixel (true may still mean none: it is the filter's hint to skip a row).
template <ColourForm kForm>
[[gnu::always_inline]] inline bool classify32(const std::uint8_t* r, const std::uint8_t* b, const Vectors& v,
                                              std::uint8_t* out) {
  const __m256i low = _mm256_set1_epi16(0x00FF);
  const __m256i r_words = load(r);
  const __m256i r_next = load(r + 2);
  const __m256i b_words = load(b);
  const __m256i b_next = load(b + 2);
  if constexpr (kForm == ColourForm::blue_low_red) {
    // As in the AVX-512 kernel: a dart pixel of this form has B - R >= ceil(chroma_min / 2);
    // where none of the 32 has, the rest gives zeros anyway.
    const __m256i b_minus_r_even = _mm256_subs_epu8(b_words, _mm256_slli_epi16(r_words, 8));
    const __m256i b_minus_r_odd = _mm256_subs_epu8(b_words, _mm256_slli_epi16(r_next, 8));
    const __m256i over =
        _mm256_subs_epu8(_mm256_max_epu8(b_minus_r_even, b_minus_r_odd), v.half_chroma_min_minus_1);
    if (_mm256_testz_si256(over, v.odd_bytes)) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm256_setzero_si256());
      return false;
    }
  }
  const __m256i red = _mm256_and_si256(r_words, low);
  const __m256i green_r = _mm256_srli_epi16(r_words, 8);
  const __m256i green_b = _mm256_and_si256(b_words, low);
  const __m256i blue = _mm256_srli_epi16(b_words, 8);
  const __m256i red_next = _mm256_and_si256(r_next, low);
  const __m256i green_b_next = _mm256_and_si256(b_next, low);
  const __m256i b2 = _mm256_add_epi16(blue, blue);
  __m256i valued = v.minus_one;
  if constexpr (kForm != ColourForm::general) {
    valued = _mm256_and_si256(_mm256_cmpgt_epi16(b2, v.value_min), _mm256_cmpgt_epi16(v.value_max, b2));
  }
  const __m256i even =
      classify16<kForm>(_mm256_add_epi16(red, red), _mm256_add_epi16(green_r, green_b), b2, valued, v);
  const __m256i odd = classify16<kForm>(_mm256_add_epi16(red_next, red_next),
                                        _mm256_add_epi16(green_r, green_b_next), b2, valued, v);
  // Even pixels are the low byte of each word, odd ones the high byte.
  const __m256i bytes = _mm256_or_si256(_mm256_and_si256(even, _mm256_set1_epi16(0x0001)),
                                        _mm256_and_si256(odd, _mm256_set1_epi16(0x0100)));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), bytes);
  return !_mm256_testz_si256(bytes, bytes);
}

// One plane row: the body reads columns [i, i + 34) while that stays inside [0, n]; the last
// pixels go through zero-padded copies of the remaining columns, so no read leaves the row, and
// only the lanes of real pixels are copied out. Returns false only when the row has no dart
// pixel.
template <ColourForm kForm>
[[gnu::always_inline]] inline bool classify_row(const std::uint8_t* r_row, const std::uint8_t* b_row, int n,
                                                int x_parity, const ColourThresholds& t, const Vectors& v,
                                                std::uint8_t* out) {
  int i = 0;
  bool any = false;
  if (x_parity != 0) {
    // Pixel 0 sits at an odd sensor column; from pixel 1 on the columns pair up as even/odd.
    classify_pixels_scalar(r_row, b_row, 1, 1, t, out);
    any = out[0] != 0;
    i = 1;
  }
  for (; i + kStep + 1 <= n; i += kStep) any |= classify32<kForm>(r_row + i, b_row + i, v, out + i);
  if (i < n) {
    alignas(32) std::uint8_t r_tail[2 * kStep] = {};
    alignas(32) std::uint8_t b_tail[2 * kStep] = {};
    alignas(32) std::uint8_t lanes[kStep];
    for (int c = 0; c <= n - i; ++c) {
      r_tail[c] = r_row[i + c];
      b_tail[c] = b_row[i + c];
    }
    any |= classify32<kForm>(r_tail, b_tail, v, lanes);
    for (int c = 0; c < n - i; ++c) out[i + c] = lanes[c];
  }
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + n), _mm256_setzero_si256());
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + n + 32), _mm256_setzero_si256());
  return any;
}

// sum >= need on unsigned bytes: max(sum, need) == sum.
[[gnu::always_inline]] inline int filter_row(const std::uint8_t* above, const std::uint8_t* here,
                                             const std::uint8_t* below, int n, __m256i need, std::uint64_t* bits,
                                             int* dart_pixels) {
  const __m256i zero = _mm256_setzero_si256();
  int kept = 0, dart_count = 0;
  const int words = (n + 63) / 64;
  for (int word = 0; word < words; ++word) {
    std::uint64_t out = 0;
    for (int half = 0; half < 2; ++half) {
      const int i = word * 64 + half * 32;
      if (i >= n) break;
      const __m256i centre = load(here + i);
      // Beyond n every byte is zero, so the centre test also clears the bits past the row.
      const unsigned dart = ~static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(centre, zero)));
      if (dart == 0) continue;  // nothing to keep: most of a frame
      dart_count += _mm_popcnt_u32(dart);
      __m256i sum = _mm256_add_epi8(load(above + i - 1), load(above + i));
      sum = _mm256_add_epi8(sum, load(above + i + 1));
      sum = _mm256_add_epi8(sum, load(here + i - 1));
      sum = _mm256_add_epi8(sum, centre);
      sum = _mm256_add_epi8(sum, load(here + i + 1));
      sum = _mm256_add_epi8(sum, load(below + i - 1));
      sum = _mm256_add_epi8(sum, load(below + i));
      sum = _mm256_add_epi8(sum, load(below + i + 1));
      const unsigned enough =
          static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(sum, need), sum)));
      out |= static_cast<std::uint64_t>(dart & enough) << (32 * half);
    }
    bits[word] = out;
    kept += static_cast<int>(_mm_popcnt_u64(out));
  }
  *dart_pixels += dart_count;
  return kept;
}

template <ColourForm kForm>
[[gnu::noinline]] PixelRowsTotals pixel_rows_of(const PixelRowsJob& job) {
  const Vectors v = broadcast(*job.thresholds);
  const __m256i need = _mm256_set1_epi8(static_cast<char>(job.min_neighbours));
  const int n = job.width;
  return run_pixel_rows(
      job,
      [&](const std::uint8_t* r_row, const std::uint8_t* b_row, std::uint8_t* out) {
        return classify_row<kForm>(r_row, b_row, n, job.x_parity, *job.thresholds, v, out);
      },
      [&](const std::uint8_t* above, const std::uint8_t* here, const std::uint8_t* below, std::uint64_t* bits,
          int* dart_pixels) { return filter_row(above, here, below, n, need, bits, dart_pixels); });
}

PixelRowsTotals pixel_rows(const PixelRowsJob& job) {
  return for_colour_form(job.thresholds->form, [&](auto form) { return pixel_rows_of<form.value>(job); });
}

constexpr RowKernels kAvx2{pixel_rows};

}  // namespace

const RowKernels* avx2_row_kernels() { return &kAvx2; }

}  // namespace dartcatch::rt::detail
