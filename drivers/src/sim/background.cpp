#include "sim/background.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/colour.hpp"
#include "sim/random.hpp"

namespace dartcatch::sim::detail {

namespace {

class Canvas {
 public:
  Canvas(int width, int height)
      : width_(width), height_(height), rgb_(static_cast<std::size_t>(width) * height) {}
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb& at(int x, int y) { return rgb_[static_cast<std::size_t>(y) * width_ + x]; }

  // Fills the pixels of [x0,x1)x[y0,y1) for which inside(x, y) returns a colour.
  template <class Shader>
  void fill(int x0, int y0, int x1, int y1, Shader&& shader) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, width_);
    y1 = std::min(y1, height_);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) shader(x, y, at(x, y));
  }

  std::vector<std::uint8_t> to_bytes() const {
    std::vector<std::uint8_t> out(rgb_.size() * 3);
    auto quantise = [](double v) {
      return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    };
    for (std::size_t i = 0; i < rgb_.size(); ++i) {
      out[3 * i] = quantise(rgb_[i].r);
      out[3 * i + 1] = quantise(rgb_[i].g);
      out[3 * i + 2] = quantise(rgb_[i].b);
    }
    return out;
  }

 private:
  int width_, height_;
  std::vector<Rgb> rgb_;
};

// Smooth value noise in [0, 1]: hashed lattice values, smoothstep-interpolated.
double value_noise(std::uint64_t key, double x, double y, double cell) {
  const double fx = x / cell, fy = y / cell;
  const double ix = std::floor(fx), iy = std::floor(fy);
  auto lattice = [&](double lx, double ly) {
    return unit_from_key(hash_key({key, static_cast<std::uint64_t>(static_cast<std::int64_t>(lx)),
                                   static_cast<std::uint64_t>(static_cast<std::int64_t>(ly))}));
  };
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(fx - ix), ty = smooth(fy - iy);
  const double top = lattice(ix, iy) * (1.0 - tx) + lattice(ix + 1.0, iy) * tx;
  const double bottom = lattice(ix, iy + 1.0) * (1.0 - tx) + lattice(ix + 1.0, iy + 1.0) * tx;
  return top * (1.0 - ty) + bottom * ty;
}

void paint_wall(Canvas& canvas, std::uint64_t key) {
  const double cells[] = {110.0, 37.0, 9.0};
  const double weights[] = {0.55, 0.3, 0.15};
  canvas.fill(0, 0, canvas.width(), canvas.height(), [&](int x, int y, Rgb& c) {
    double n = 0.0;
    for (int level = 0; level < 3; ++level)
      n += weights[level] * value_noise(key + static_cast<std::uint64_t>(level), x, y, cells[level]);
    const double warmth = value_noise(key + 7, x, y, 150.0);
    const double brightness = 55.0 + 130.0 * n;
    c = {brightness, brightness * (0.95 - 0.06 * warmth), brightness * (0.86 - 0.14 * warmth)};
  });
}

// Any colour at all except the dart's: drawn uniformly, redrawn when it falls in the band.
Rgb clutter_colour(Rng& rng) {
  for (;;) {
    const Rgb c{rng.uniform(0.0, 255.0), rng.uniform(0.0, 255.0), rng.uniform(0.0, 255.0)};
    if (!in_dart_band(c)) return c;
  }
}

void paint_rectangle(Canvas& canvas, Rng& rng) {
  const int w = rng.uniform_int(12, 170), h = rng.uniform_int(12, 170);
  const int x = rng.uniform_int(-w / 2, canvas.width() - w / 2);
  const int y = rng.uniform_int(-h / 2, canvas.height() - h / 2);
  const Rgb colour = clutter_colour(rng);
  canvas.fill(x, y, x + w, y + h, [&](int, int, Rgb& c) { c = colour; });
}

void paint_ellipse(Canvas& canvas, Rng& rng, double cx, double cy, double rx, double ry,
                   const Rgb& colour) {
  (void)rng;
  const int x0 = static_cast<int>(std::floor(cx - rx)), x1 = static_cast<int>(std::ceil(cx + rx)) + 1;
  const int y0 = static_cast<int>(std::floor(cy - ry)), y1 = static_cast<int>(std::ceil(cy + ry)) + 1;
  canvas.fill(x0, y0, x1, y1, [&](int x, int y, Rgb& c) {
    const double dx = (x - cx) / rx, dy = (y - cy) / ry;
    if (dx * dx + dy * dy <= 1.0) c = colour;
  });
}

void paint_random_ellipse(Canvas& canvas, Rng& rng) {
  const double rx = rng.uniform(6.0, 70.0), ry = rng.uniform(6.0, 70.0);
  const double cx = rng.uniform(0.0, canvas.width()), cy = rng.uniform(0.0, canvas.height());
  paint_ellipse(canvas, rng, cx, cy, rx, ry, clutter_colour(rng));
}

// Stripes of two colours, at least 4 px wide: narrower ones would alias on the mosaic into
// solid false colour, which no real lens-blurred scene produces.
void paint_stripes(Canvas& canvas, Rng& rng) {
  const int w = rng.uniform_int(30, 200), h = rng.uniform_int(20, 120);
  const int x = rng.uniform_int(-w / 2, canvas.width() - w / 2);
  const int y = rng.uniform_int(-h / 2, canvas.height() - h / 2);
  const bool hazard = rng.uniform() < 0.5;  // yellow/black tape: the sharpest edges there are
  const Rgb a = hazard ? Rgb{235.0, 200.0, 20.0} : clutter_colour(rng);
  const Rgb b = hazard ? Rgb{15.0, 15.0, 15.0} : clutter_colour(rng);
  const double period = rng.uniform(8.0, 26.0);
  const double angle = rng.uniform_int(0, 3) * std::numbers::pi / 4.0;
  const double ux = std::cos(angle), uy = std::sin(angle);
  canvas.fill(x, y, x + w, y + h, [&](int px, int py, Rgb& c) {
    const double s = (px * ux + py * uy) / period;
    c = (s - std::floor(s)) < 0.5 ? a : b;
  });
}

void paint_checker(Canvas& canvas, Rng& rng) {
  const int cell = rng.uniform_int(5, 16);
  const int n = rng.uniform_int(3, 8);
  const int x = rng.uniform_int(0, canvas.width() - cell), y = rng.uniform_int(0, canvas.height() - cell);
  canvas.fill(x, y, x + n * cell, y + n * cell, [&](int px, int py, Rgb& c) {
    const bool white = (((px - x) / cell) + ((py - y) / cell)) % 2 == 0;
    c = white ? Rgb{235.0, 235.0, 230.0} : Rgb{20.0, 20.0, 22.0};
  });
}

double distance_to_path(const std::vector<Eigen::Vector2d>& path, double x, double y) {
  double best = 1e300;
  for (const Eigen::Vector2d& p : path) best = std::min(best, (p - Eigen::Vector2d(x, y)).squaredNorm());
  return std::sqrt(best);
}

void paint_distractors(Canvas& canvas, const BackgroundSpec& spec) {
  Rng rng(hash_key({spec.seed, tag(Stream::distractors), static_cast<std::uint64_t>(spec.camera)}));
  int placed = 0;
  for (int attempt = 0; attempt < 4000 && placed < spec.distractors; ++attempt) {
    const double diameter = rng.uniform(8.0, 25.0);
    const double aspect = rng.uniform(0.6, 1.0);
    const double cx = rng.uniform(15.0, canvas.width() - 15.0);
    const double cy = rng.uniform(15.0, canvas.height() - 15.0);
    const double shade = rng.uniform(0.75, 1.0);
    if (distance_to_path(spec.flight_path_px, cx, cy) < spec.distractor_clearance_px + 0.5 * diameter)
      continue;
    const Rgb blue{kDartBlue.r * shade, kDartBlue.g * shade, kDartBlue.b * shade};
    paint_ellipse(canvas, rng, cx, cy, 0.5 * diameter, 0.5 * diameter * aspect, blue);
    ++placed;
  }
}

}  // namespace

std::vector<std::uint8_t> paint_background(const BackgroundSpec& spec) {
  Canvas canvas(spec.width, spec.height);
  const std::uint64_t key =
      hash_key({spec.seed, tag(Stream::background), static_cast<std::uint64_t>(spec.camera)});
  paint_wall(canvas, key);
  Rng rng(key);
  const int shapes = 40;
  for (int i = 0; i < shapes; ++i) {
    const double kind = rng.uniform();
    if (kind < 0.4) paint_rectangle(canvas, rng);
    else if (kind < 0.7) paint_random_ellipse(canvas, rng);
    else if (kind < 0.9) paint_stripes(canvas, rng);
    else paint_checker(canvas, rng);
  }
  paint_distractors(canvas, spec);
  return canvas.to_bytes();
}

}  // namespace dartcatch::sim::detail
