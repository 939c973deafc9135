// The dart-pixel criterion on single 2x2 windows whose colour is computed by hand.
#include <gtest/gtest.h>

#include "dartcatch/rt/detector/reference_detector.hpp"

namespace dartcatch::rt {
namespace {

// A 2x2 mosaic holding R, the two greens and B, laid out for the sensor phase of the window
// origin (offset_x, offset_y): the plane it gives is exactly one pixel.
BayerImage window_2x2(int r, int g_a, int g_b, int b, int offset_x, int offset_y) {
  BayerImage img(2, 2, offset_x, offset_y);
  const int rx = offset_x & 1, ry = offset_y & 1;  // where R sits inside the window
  img.at(rx, ry) = static_cast<std::uint8_t>(r);
  img.at(1 - rx, 1 - ry) = static_cast<std::uint8_t>(b);
  img.at(1 - rx, ry) = static_cast<std::uint8_t>(g_a);
  img.at(rx, 1 - ry) = static_cast<std::uint8_t>(g_b);
  return img;
}

bool is_dart(const BayerImage& img, const DetectorConfig& config = {}) {
  ReferenceDetector detector(config, 2, 2);
  detector.detect(img.view());
  EXPECT_EQ(detector.plane_width(), 1);
  EXPECT_EQ(detector.plane_height(), 1);
  EXPECT_EQ(detector.stats().dart_pixels, detector.dart_mask()[0]);
  return detector.dart_mask()[0] == 1;
}

// R2 = 2R, G2 = G_a + G_b, B2 = 2B.
bool is_dart(int r, int g_a, int g_b, int b, const DetectorConfig& config = {}) {
  return is_dart(window_2x2(r, g_a, g_b, b, 0, 0), config);
}

TEST(DetectorColour, EveryPhaseFindsItsChannels) {
  // R2=100, G2=170-1, B2=200: hue 198.6, a dart pixel only with the channels in their place.
  for (int oy = 0; oy < 2; ++oy) {
    for (int ox = 0; ox < 2; ++ox) {
      EXPECT_TRUE(is_dart(window_2x2(50, 84, 85, 100, ox, oy))) << ox << "," << oy;
      EXPECT_TRUE(is_dart(window_2x2(50, 84, 85, 100, ox + 6, oy + 10))) << ox << "," << oy;
    }
  }
  // The (0,0)-phase layout read at the other phases swaps R/B or R/G: no longer blue.
  const BayerImage even = window_2x2(50, 84, 85, 100, 0, 0);
  for (const auto& [ox, oy] : {std::pair{1, 0}, std::pair{0, 1}, std::pair{1, 1}}) {
    BayerImage shifted = even;
    shifted.offset_x = ox;
    shifted.offset_y = oy;
    EXPECT_FALSE(is_dart(shifted)) << ox << "," << oy;
  }
}

TEST(DetectorColour, HueBoundsAreExclusive) {
  // B max, R min, C = 100: H' = 24000 + 60 (R2 - G2).
  EXPECT_FALSE(is_dart(50, 85, 85, 100));  // G2=170: H' = 19800 = 198 C
  EXPECT_TRUE(is_dart(50, 85, 84, 100));   // G2=169: 198.6 deg
  EXPECT_TRUE(is_dart(50, 56, 55, 100));   // G2=111: 233.4 deg
  EXPECT_FALSE(is_dart(50, 55, 55, 100));  // G2=110: H' = 23400 = 234 C
  EXPECT_FALSE(is_dart(50, 55, 54, 100));  // G2=109: 234.6 deg
}

TEST(DetectorColour, ValueBoundsAreExclusive) {
  // Hue 216 deg, C = 50, M = B2.
  EXPECT_FALSE(is_dart(26, 36, 36, 51));  // M = 102 = value_min
  EXPECT_TRUE(is_dart(27, 37, 37, 52));   // M = 104
  // value_max = 357 cannot be met by the even B2: 356 is in, 358 is out; the equality case
  // with a custom bound.
  EXPECT_TRUE(is_dart(140, 152, 152, 178));   // R2=280, G2=304, B2=356: C=76, 221 deg
  EXPECT_FALSE(is_dart(141, 153, 153, 179));  // M = 358
  DetectorConfig tight;
  tight.value_max = 356;
  EXPECT_FALSE(is_dart(140, 152, 152, 178, tight));
}

TEST(DetectorColour, ChromaFloorIsInclusive) {
  EXPECT_TRUE(is_dart(80, 88, 88, 100));   // R2=160, G2=176, B2=200: C = 40, 216 deg
  EXPECT_FALSE(is_dart(81, 89, 88, 100));  // R2=162, G2=177: C = 38, 216.3 deg
  DetectorConfig strict;
  strict.chroma_min = 41;
  EXPECT_FALSE(is_dart(80, 88, 88, 100, strict));
}

TEST(DetectorColour, GreyAndTiedMaximaAreNotDart) {
  EXPECT_FALSE(is_dart(100, 100, 100, 100));  // C = 0: no hue at all
  DetectorConfig no_floor;
  no_floor.chroma_min = 0;
  EXPECT_FALSE(is_dart(100, 100, 100, 100, no_floor));  // C > 0 is required regardless
  EXPECT_FALSE(is_dart(50, 100, 100, 100));  // G2 = B2 = max: 180 deg (cyan)
  EXPECT_FALSE(is_dart(100, 50, 50, 100));   // R2 = B2 = max: 300 deg (magenta)
  // A hue window around 180 accepts the G = B tie, proving that branch yields 180 C exactly.
  DetectorConfig cyan;
  cyan.hue_min_deg = 179;
  cyan.hue_max_deg = 181;
  EXPECT_TRUE(is_dart(50, 100, 100, 100, cyan));
  cyan.hue_min_deg = 180;
  EXPECT_FALSE(is_dart(50, 100, 100, 100, cyan));
}

TEST(DetectorColour, OtherHuesAreRejected) {
  EXPECT_FALSE(is_dart(160, 80, 80, 30));  // red-orange
  EXPECT_FALSE(is_dart(40, 160, 160, 40));  // green
  EXPECT_FALSE(is_dart(40, 160, 160, 170));  // cyan-ish, 185 deg
  EXPECT_FALSE(is_dart(60, 40, 40, 170));    // purple-ish, 249 deg
}

}  // namespace
}  // namespace dartcatch::rt
