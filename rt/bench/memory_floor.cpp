#include "memory_floor.hpp"

#include <immintrin.h>

namespace dartcatch::bench {
namespace {

std::uint64_t sum_tail(const std::uint8_t* data, std::size_t from, std::size_t bytes) {
  std::uint64_t sum = 0;
  for (std::size_t i = from; i < bytes; ++i) sum += data[i];
  return sum;
}

__attribute__((target("avx2"))) std::uint64_t sum_avx2(const std::uint8_t* data, std::size_t bytes) {
  const __m256i zero = _mm256_setzero_si256();
  __m256i acc0 = zero, acc1 = zero;
  std::size_t i = 0;
  // Two independent accumulators so the adds do not serialise the loads.
  for (; i + 64 <= bytes; i += 64) {
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(data + i));
    const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(data + i + 32));
    acc0 = _mm256_add_epi64(acc0, _mm256_sad_epu8(a, zero));
    acc1 = _mm256_add_epi64(acc1, _mm256_sad_epu8(b, zero));
  }
  alignas(32) std::uint64_t lanes[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), _mm256_add_epi64(acc0, acc1));
  return lanes[0] + lanes[1] + lanes[2] + lanes[3] + sum_tail(data, i, bytes);
}

__attribute__((target("avx512f,avx512bw"))) std::uint64_t sum_avx512(const std::uint8_t* data, std::size_t bytes) {
  const __m512i zero = _mm512_setzero_si512();
  __m512i acc0 = zero, acc1 = zero;
  std::size_t i = 0;
  for (; i + 128 <= bytes; i += 128) {
    const __m512i a = _mm512_loadu_si512(data + i);
    const __m512i b = _mm512_loadu_si512(data + i + 64);
    acc0 = _mm512_add_epi64(acc0, _mm512_sad_epu8(a, zero));
    acc1 = _mm512_add_epi64(acc1, _mm512_sad_epu8(b, zero));
  }
  // Stored and summed by hand: GCC 12's _mm512_reduce_add_epi64 trips -Wuninitialized.
  alignas(64) std::uint64_t lanes[8];
  _mm512_store_si512(lanes, _mm512_add_epi64(acc0, acc1));
  std::uint64_t sum = 0;
  for (std::uint64_t lane : lanes) sum += lane;
  return sum + sum_tail(data, i, bytes);
}

enum class Isa { plain, avx2, avx512 };

Isa detect_isa() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw")) return Isa::avx512;
  if (__builtin_cpu_supports("avx2")) return Isa::avx2;
  return Isa::plain;
}

const Isa kIsa = detect_isa();

}  // namespace

void evict_from_caches(const std::uint8_t* data, std::size_t bytes) {
  const auto first = reinterpret_cast<std::uintptr_t>(data) & ~std::uintptr_t{63};
  const auto end = reinterpret_cast<std::uintptr_t>(data) + bytes;
  for (std::uintptr_t line = first; line < end; line += 64) _mm_clflush(reinterpret_cast<const void*>(line));
  _mm_mfence();
}

std::uint64_t sum_bytes(const std::uint8_t* data, std::size_t bytes) {
  switch (kIsa) {
    case Isa::avx512: return sum_avx512(data, bytes);
    case Isa::avx2: return sum_avx2(data, bytes);
    case Isa::plain: break;
  }
  return sum_tail(data, 0, bytes);
}

std::string_view sum_bytes_isa() {
  switch (kIsa) {
    case Isa::avx512: return "avx512";
    case Isa::avx2: return "avx2";
    case Isa::plain: break;
  }
  return "plain";
}

}  // namespace dartcatch::bench
