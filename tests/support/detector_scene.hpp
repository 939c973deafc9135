#pragma once
// Synthetic scenes for the detector tests: paint an RGB picture, add deterministic noise, and
// sample it through an RGGB colour filter array at a chosen sensor offset.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"

namespace dartcatch::test {

struct Rgb {
  int r = 0, g = 0, b = 0;
};

// Colours used across the tests (dart blue is hue ~217 deg, value 320/510).
inline constexpr Rgb kDartBlue{30, 80, 160};
inline constexpr Rgb kWhite{255, 255, 255};

class RgbImage {
 public:
  RgbImage(int width, int height, Rgb fill = {}) : width_(width), height_(height),
      pixels_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb& at(int x, int y) { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }
  const Rgb& at(int x, int y) const { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }

  // Half-open [x0,x1) x [y0,y1), clipped to the image.
  void fill_rect(int x0, int y0, int x1, int y1, Rgb colour) {
    for (int y = std::max(y0, 0); y < std::min(y1, height_); ++y)
      for (int x = std::max(x0, 0); x < std::min(x1, width_); ++x) at(x, y) = colour;
  }

  // Pixels whose centre (integer coordinates) lies within radius of (cx, cy).
  void fill_disc(double cx, double cy, double radius, Rgb colour) {
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const double dx = x - cx, dy = y - cy;
        if (dx * dx + dy * dy <= radius * radius) at(x, y) = colour;
      }
  }

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

// xorshift64*: the same numbers on every platform and standard library.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  std::uint64_t next() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return state_ * 0x2545F4914F6CDD1Dull;
  }
  // Uniform in [lo, hi].
  int uniform(int lo, int hi) {
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  std::uint64_t state_;
};

inline int clamp_byte(int v) { return std::clamp(v, 0, 255); }

// Independent uniform noise in [-amplitude, amplitude] on every channel of every pixel.
inline void add_noise(RgbImage& image, int amplitude, std::uint64_t seed) {
  Noise noise(seed);
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      Rgb& p = image.at(x, y);
      p.r = clamp_byte(p.r + noise.uniform(-amplitude, amplitude));
      p.g = clamp_byte(p.g + noise.uniform(-amplitude, amplitude));
      p.b = clamp_byte(p.b + noise.uniform(-amplitude, amplitude));
    }
}

// Grey background textured with blocks of random grey levels and a diagonal gradient.
inline void paint_grey_texture(RgbImage& image, int block, std::uint64_t seed) {
  Noise noise(seed);
  for (int by = 0; by < image.height(); by += block)
    for (int bx = 0; bx < image.width(); bx += block) {
      const int level = noise.uniform(50, 170);
      for (int y = by; y < std::min(by + block, image.height()); ++y)
        for (int x = bx; x < std::min(bx + block, image.width()); ++x) {
          const int g = clamp_byte(level + (x + y) % 23 - 11);
          image.at(x, y) = Rgb{g, g, g};
        }
    }
}

// Samples the picture through the RGGB filter array. The picture's (0,0) sits at sensor
// (offset_x, offset_y); sensor pixel (X,Y) is R for X,Y even, B for X,Y odd, G otherwise.
inline BayerImage mosaic(const RgbImage& image, int offset_x = 0, int offset_y = 0) {
  BayerImage out(image.width(), image.height(), offset_x, offset_y);
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const bool odd_x = ((x + offset_x) & 1) != 0, odd_y = ((y + offset_y) & 1) != 0;
      const Rgb& p = image.at(x, y);
      const int v = (!odd_x && !odd_y) ? p.r : (odd_x && odd_y) ? p.b : p.g;
      out.at(x, y) = static_cast<std::uint8_t>(v);
    }
  return out;
}

// A window into a larger mosaic (shares its memory and stride), as a partial readout delivers.
inline BayerView window(const BayerImage& full, int x, int y, int width, int height) {
  BayerView v = full.view();
  v.data = full.pixels.data() + static_cast<std::ptrdiff_t>(y) * full.width + x;
  v.width = width;
  v.height = height;
  v.offset_x = full.offset_x + x;
  v.offset_y = full.offset_y + y;
  return v;
}

}  // namespace dartcatch::test
