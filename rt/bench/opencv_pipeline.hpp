#pragma once
// The comparison pipeline: the reference detector's per-pixel algorithm written the way a
// competent OpenCV 4.6 user would (demosaic, HSV, inRange, 3x3 count >= 7, integral, 5x5 box
// sums, best box, centroid of its ties), every output Mat allocated once and reused. It finds
// the single best blob of a frame; it skips the rectangle search, which costs little next to
// the per-pixel stages.
#include <opencv2/core.hpp>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"

namespace dartcatch::bench {

// The cv::COLOR_Bayer*2BGR code that demosaics a BayerRG8 mosaic (R at (0,0)); OpenCV names its
// codes after the second row's pattern, so this is found by converting a synthetic mosaic.
// -1 when no code gives red where the mosaic's R pixels are.
int bayer_rggb_to_bgr_code();
const char* bayer_code_name(int code);  // "COLOR_BayerBG2BGR", ...

struct OpenCvResult {
  double x = 0.0, y = 0.0;  // centroid of the ties of the best 5x5 box, image pixel coordinates
  double best_box = 0.0;    // filtered dart pixels in the best 5x5 box
};

class OpenCvPipeline {
 public:
  OpenCvPipeline(const rt::DetectorConfig& config, int width, int height, int bayer_code);
  OpenCvResult run(const BayerView& image);

  // The HSV window used for inRange, for the report.
  cv::Scalar hsv_low() const { return low_; }
  cv::Scalar hsv_high() const { return high_; }

 private:
  int bayer_code_;
  int min_neighbours_;
  cv::Scalar low_, high_;
  cv::Mat bgr_, hsv_, mask_, count3_, keep_, filtered_, integral_, box5_, ties_;
};

}  // namespace dartcatch::bench
