// The renderer: determinism, the partial-readout contract, geometry, and colour safety.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "dartcatch/drivers/sim/renderer.hpp"

namespace dartcatch::sim {
namespace {

int channel(int x, int y) { return (x & 1) + (y & 1); }  // 0 R, 1 G, 2 B

// The detector's default dart-pixel criterion on the 2x2 window whose top-left is (x, y).
bool blue_window(const BayerImage& img, int x, int y) {
  int c[3] = {0, 0, 0};
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int ch = channel(img.offset_x + x + dx, img.offset_y + y + dy);
      c[ch] += img.at(x + dx, y + dy) * (ch == 1 ? 1 : 2);
    }
  const int hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
  const int chroma = hi - lo;
  if (chroma < 40 || hi <= 102 || hi >= 357) return false;
  double h;
  if (hi == c[0]) h = 60.0 * (c[1] - c[2]) / chroma;
  else if (hi == c[1]) h = 120.0 + 60.0 * (c[2] - c[0]) / chroma;
  else h = 240.0 + 60.0 * (c[0] - c[1]) / chroma;
  if (h < 0) h += 360.0;
  return h > 198.0 && h < 234.0;
}

std::vector<std::uint8_t> blue_map(const BayerImage& img) {
  std::vector<std::uint8_t> m(static_cast<std::size_t>(img.width) * img.height, 0);
  for (int y = 0; y + 1 < img.height; ++y)
    for (int x = 0; x + 1 < img.width; ++x) m[y * img.width + x] = blue_window(img, x, y) ? 1 : 0;
  return m;
}

// Windows that survive the paper's 3x3 filter (at least 7 of 9 dart pixels): thin grey
// parts (the tip, the barrel's edges) make 1-px false colours that this removes.
std::vector<std::uint8_t> solid_blue_map(const BayerImage& img) {
  const auto m = blue_map(img);
  std::vector<std::uint8_t> solid(m.size(), 0);
  for (int y = 1; y + 2 < img.height; ++y)
    for (int x = 1; x + 2 < img.width; ++x) {
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) n += m[(y + dy) * img.width + x + dx];
      solid[y * img.width + x] = n >= 7 ? 1 : 0;
    }
  return solid;
}

int solid_blue_count(const BayerImage& img) {
  const auto m = solid_blue_map(img);
  return static_cast<int>(std::count(m.begin(), m.end(), 1));
}

struct Fixture {
  SceneConfig config;
  DartGeometry geometry;
  std::vector<Throw> throws;
  std::vector<CameraCalibration> rig;
  explicit Fixture(int distractors = 0, std::uint64_t seed = 77) {
    config.seed = seed;
    config.throws = 6;
    config.distractors = distractors;
    throws = generate_throws(config, geometry);
    rig = default_rig(config);
  }
  // The moment the tail of throw k passes depth z.
  std::int64_t time_at_tail_z(std::size_t k, double z) const {
    const Throw& t = throws[k];
    std::int64_t lo = t.release_ns, hi = t.impact_ns;
    while (hi - lo > 1000) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      (dart_pose(t, mid).tail(geometry).z() > z ? lo : hi) = mid;
    }
    return lo;
  }
};

TEST(SimRender, SameInputsSameBytesAndNoiseChangesWithTheFrame) {
  const Fixture f;
  const Renderer r(f.config, f.geometry, f.rig);
  const std::int64_t t = f.time_at_tail_z(0, 1.5);
  const BayerImage a = r.render_full(0, 5, t, f.config.exposure_ns, f.throws);
  const BayerImage b = r.render_full(0, 5, t, f.config.exposure_ns, f.throws);
  const Renderer r2(f.config, f.geometry, f.rig);
  const BayerImage c = r2.render_full(0, 5, t, f.config.exposure_ns, f.throws);
  const BayerImage other = r.render_full(0, 6, t, f.config.exposure_ns, f.throws);
  ASSERT_EQ(a.width, 656);
  ASSERT_EQ(a.height, 490);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.pixels, c.pixels);
  EXPECT_NE(a.pixels, other.pixels);
  // Noise of about the configured size: frame-to-frame differences have sigma*sqrt(2).
  double sum2 = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    if (a.pixels[i] < 10 || a.pixels[i] > 245) continue;  // clamped
    const double d = double(a.pixels[i]) - double(other.pixels[i]);
    sum2 += d * d;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), f.config.noise_sigma * std::sqrt(2.0), 0.3);
}

TEST(SimRender, WindowIsBitExactCropOfTheFullFrame) {
  const Fixture f;
  const Renderer r(f.config, f.geometry, f.rig);
  for (int cam = 0; cam < 2; ++cam) {
    const std::int64_t t = f.time_at_tail_z(1, 1.1);
    const BayerImage full = r.render_full(cam, 3, t, f.config.exposure_ns, f.throws);
    const auto tail = CameraModel(f.rig[cam]).project(dart_pose(f.throws[1], t).tail(f.geometry));
    ASSERT_TRUE(tail);
    const int dx = static_cast<int>(tail->x()) & ~1, dy = static_cast<int>(tail->y()) & ~1;
    const Window windows[] = {
        {std::max(dx - 40, 0), std::max(dy - 30, 0), 81, 63},  // on the dart, odd size
        {100, 60, 151, 77},
        {0, 0, 33, 21},                 // top-left corner
        {580, 448, 76, 42},             // touching right and bottom borders
        {0, 200, 656, 2},               // full-width strip
    };
    int dart_pixels = 0;
    for (const Window& w : windows) {
      const BayerImage part = r.render(cam, 3, t, f.config.exposure_ns, w, f.throws);
      ASSERT_EQ(part.width, w.width);
      ASSERT_EQ(part.height, w.height);
      EXPECT_EQ(part.offset_x, w.x);
      EXPECT_EQ(part.offset_y, w.y);
      for (int y = 0; y < w.height; ++y)
        for (int x = 0; x < w.width; ++x)
          ASSERT_EQ(part.at(x, y), full.at(w.x + x, w.y + y)) << "camera " << cam << " at " << w.x + x << "," << w.y + y;
      dart_pixels += solid_blue_count(part);
    }
    EXPECT_GT(dart_pixels, 10) << "the first window should hold the flight";
  }
}

TEST(SimRender, CleanFlightCentroidIsAtTheProjectedTail) {
  const Fixture f;
  Renderer r(f.config, f.geometry, f.rig);
  r.set_clean(true);
  double worst = 0.0;
  for (std::size_t k = 0; k < f.throws.size(); ++k) {
    for (double z : {2.1, 1.6, 1.1, 0.8}) {
      for (int cam = 0; cam < 2; ++cam) {
        const std::int64_t t = f.time_at_tail_z(k, z);
        const BayerImage img = r.render_full(cam, 1, t, f.config.exposure_ns, f.throws);
        const auto m = solid_blue_map(img);
        double sx = 0.0, sy = 0.0;
        int n = 0;
        for (int y = 0; y < img.height; ++y)
          for (int x = 0; x < img.width; ++x)
            if (m[y * img.width + x]) {
              sx += x + 0.5;
              sy += y + 0.5;
              ++n;
            }
        const auto tail = CameraModel(f.rig[cam]).project(
            dart_pose(f.throws[k], t + f.config.exposure_ns / 2).tail(f.geometry));
        ASSERT_TRUE(tail);
        ASSERT_GT(n, 3) << "throw " << k << " z " << z << " camera " << cam;
        const double error = std::hypot(sx / n - tail->x(), sy / n - tail->y());
        if (std::getenv("DBG")) std::printf("k %zu z %.1f cam %d err %.2f n %d\n", k, z, cam, error, n);
        worst = std::max(worst, error);
        EXPECT_LT(error, 1.5) << "throw " << k << " z " << z << " camera " << cam << " n " << n;
      }
    }
  }
  std::printf("worst flight centroid error %.2f px\n", worst);
}

TEST(SimRender, DartIsNotDrawnBeforeReleaseOrAfterImpact) {
  const Fixture f;
  Renderer r(f.config, f.geometry, f.rig);
  r.set_clean(true);
  for (std::int64_t t : {f.throws[2].release_ns - 5'000'000, f.throws[2].impact_ns + 1}) {
    const BayerImage img = r.render_full(0, 1, t, f.config.exposure_ns, {f.throws[2]});
    EXPECT_TRUE(std::all_of(img.pixels.begin(), img.pixels.end(), [](std::uint8_t v) { return v == 0; }));
  }
  const BayerImage during =
      r.render_full(0, 1, f.time_at_tail_z(2, 1.4), f.config.exposure_ns, {f.throws[2]});
  EXPECT_TRUE(std::any_of(during.pixels.begin(), during.pixels.end(), [](std::uint8_t v) { return v > 0; }));
}

TEST(SimRender, BackgroundHasNoSolidDartColourUnlessDistractorsArePainted) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const Fixture plain(0, seed);
    const Renderer r(plain.config, plain.geometry, plain.rig);
    for (int cam = 0; cam < 2; ++cam) {
      const BayerImage img = r.render_full(cam, 0, 0, plain.config.exposure_ns, plain.throws);
      EXPECT_EQ(solid_blue_count(img), 0) << "seed " << seed << " camera " << cam;
    }
  }
  const Fixture cluttered(6, 1);
  const Renderer r(cluttered.config, cluttered.geometry, cluttered.rig);
  for (int cam = 0; cam < 2; ++cam) {
    const BayerImage img = r.render_full(cam, 0, 0, cluttered.config.exposure_ns, cluttered.throws);
    EXPECT_GT(solid_blue_count(img), 0) << "camera " << cam;
  }
}

TEST(SimRender, DistractorsStayOffTheFlightPaths) {
  const Fixture f(12, 5);
  const Renderer with(f.config, f.geometry, f.rig);
  for (int cam = 0; cam < 2; ++cam) {
    const CameraModel model(f.rig[cam]);
    const BayerImage img = with.render_full(cam, 0, 0, f.config.exposure_ns, f.throws);
    const auto m = solid_blue_map(img);
    EXPECT_GT(std::count(m.begin(), m.end(), 1), 12 * 20) << "the distractors are painted";
    for (const Throw& t : f.throws)
      for (std::int64_t ns = t.release_ns; ns < t.impact_ns; ns += 5'000'000) {
        const auto px = model.project(dart_pose(t, ns).tail(f.geometry));
        if (!px || !model.in_image(*px)) continue;
        for (int y = std::max(0, int(px->y()) - 40); y < std::min(img.height, int(px->y()) + 40); ++y)
          for (int x = std::max(0, int(px->x()) - 40); x < std::min(img.width, int(px->x()) + 40); ++x)
            ASSERT_EQ(m[y * img.width + x], 0) << "camera " << cam << " at " << x << "," << y;
      }
  }
}

}  // namespace
}  // namespace dartcatch::sim
