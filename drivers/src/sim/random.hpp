#pragma once
// Our own pseudo-random numbers. std:: distributions are not specified bit for bit, so a scene
// drawn with them could change with the standard library; these are fixed forever.
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <numbers>

namespace dartcatch::sim::detail {

// splitmix64's output function: a bijective 64-bit mixer with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Counter-based key: a hash of a tuple, so each stream (throw k, trigger k, pixel X,Y, ...) is
// independent of how many numbers other streams consumed.
constexpr std::uint64_t hash_key(std::initializer_list<std::uint64_t> parts) {
  std::uint64_t h = 0x243F6A8885A308D3ULL;
  for (const std::uint64_t p : parts) h = mix64(h ^ mix64(p));
  return h;
}

// Domain tags keep the streams of different purposes apart.
enum class Stream : std::uint64_t {
  throws = 1, triggers, exposure, drops, incomplete, background, noise, distractors
};
constexpr std::uint64_t tag(Stream s) { return static_cast<std::uint64_t>(s); }

// Uniform in [0, 1) from 53 high bits.
constexpr double to_unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Sequential generator (splitmix64) for draws that belong together (one throw, one background).
class Rng {
 public:
  explicit Rng(std::uint64_t key) : state_(key) {}
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix64(state_);
  }
  double uniform() { return to_unit(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int uniform_int(int lo, int hi_inclusive) {
    const auto span = static_cast<std::uint64_t>(hi_inclusive - lo + 1);
    return lo + static_cast<int>(next() % span);
  }
  // Box-Muller; one value per call (simplicity over speed, used off the pixel path).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

inline double normal_from_key(std::uint64_t key) { return Rng(key).normal(); }
inline double unit_from_key(std::uint64_t key) { return to_unit(mix64(key)); }

}  // namespace dartcatch::sim::detail
