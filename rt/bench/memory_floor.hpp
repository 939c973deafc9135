#pragma once
// The memory side of the benchmark: evicting a frame from every cache level (a camera's frame
// arrives by DMA, so the detector's first touch misses) and the floor any detector must pay,
// reading every byte once.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace dartcatch::bench {

// clflush of every 64-byte line of [data, data + bytes), then mfence so the timed code starts
// with the lines gone.
void evict_from_caches(const std::uint8_t* data, std::size_t bytes);

// Sum of all bytes with the widest vector loads this CPU has (AVX-512BW, else AVX2, else plain
// C++); the caller keeps the sum so the reads cannot be optimised away.
std::uint64_t sum_bytes(const std::uint8_t* data, std::size_t bytes);
std::string_view sum_bytes_isa();

}  // namespace dartcatch::bench
