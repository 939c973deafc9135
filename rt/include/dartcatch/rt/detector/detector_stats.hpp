#pragma once
// What one detect() saw, beyond its candidates (docs/detector.md, step 10). Every detector
// implementation must report the same values for the same window.
namespace dartcatch::rt {

struct DetectorStats {
  int dart_pixels = 0;      // after classification
  int filtered_pixels = 0;  // after the 3x3 filter
  int regions = 0;          // leaf rectangles examined
  bool truncated = false;   // more regions or candidates than capacity

  friend bool operator==(const DetectorStats&, const DetectorStats&) = default;
};

}  // namespace dartcatch::rt
