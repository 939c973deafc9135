#pragma once
// Thresholds of the dart-pixel criterion and the candidate search (docs/detector.md).
// Colour is formed from each 2x2 window of the mosaic (one R, two G, one B for any phase) in
// integer units of 1/510: R2 = 2R, G2 = G1 + G2, B2 = 2B, each 0..510.
namespace dartcatch::rt {

// Where a candidate is: the paper's rule (centroid of the pixels whose 5x5 box holds the most
// dart pixels) or the centroid of all filtered pixels of the candidate's region. The blob
// centroid is the default: on the simulator's frames it is twice as accurate (rms 0.40 px
// against 0.83 px on clean frames), because the flight, seen nearly head-on, is a cross whose
// thick parts (where the 5x5 boxes fill) are not centred on it.
enum class CandidatePosition : int { tie_centroid = 0, blob_centroid = 1 };

struct DetectorConfig {
  // Hue window in degrees, exclusive: paper 0.55 < h/360 < 0.65.
  int hue_min_deg = 198;
  int hue_max_deg = 234;
  // Value = max(R2,G2,B2) / 510, exclusive: paper 0.2 < v < 0.7. Stored as 0..510 units.
  int value_min = 102;
  int value_max = 357;
  // Chroma max - min (0..510) must reach this: grey noise has random hue (not in the paper).
  int chroma_min = 40;
  // 3x3 filter: keep a pixel when at least this many of its 9 are dart pixels.
  int min_neighbours = 7;
  // Candidate search: a rectangle needs this many filtered pixels to hold a dart.
  int min_pixels = 6;
  // Recursive split stops at rectangles whose sides are at most this.
  int leaf_size = 16;
  // Up to this many candidates per image, best score first.
  int max_candidates = 4;
  CandidatePosition position = CandidatePosition::blob_centroid;
  // Base position sigma (px) added to the variance of the centroid.
  double base_sigma_px = 0.1;
};

}  // namespace dartcatch::rt
