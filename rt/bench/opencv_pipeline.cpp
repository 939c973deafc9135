#include "opencv_pipeline.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace dartcatch::bench {

int bayer_rggb_to_bgr_code() {
  // 8x8 RGGB mosaic with only the R sites lit: the right code gives a red interior.
  cv::Mat mosaic(8, 8, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < 8; y += 2)
    for (int x = 0; x < 8; x += 2) mosaic.at<std::uint8_t>(y, x) = 200;
  for (int code : {cv::COLOR_BayerBG2BGR, cv::COLOR_BayerRG2BGR, cv::COLOR_BayerGB2BGR, cv::COLOR_BayerGR2BGR}) {
    cv::Mat bgr;
    cv::cvtColor(mosaic, bgr, code);
    const cv::Vec3b centre = bgr.at<cv::Vec3b>(4, 4);
    if (centre[2] > 150 && centre[0] < 50 && centre[1] < 50) return code;
  }
  return -1;
}

const char* bayer_code_name(int code) {
  switch (code) {
    case cv::COLOR_BayerBG2BGR: return "COLOR_BayerBG2BGR";
    case cv::COLOR_BayerRG2BGR: return "COLOR_BayerRG2BGR";
    case cv::COLOR_BayerGB2BGR: return "COLOR_BayerGB2BGR";
    case cv::COLOR_BayerGR2BGR: return "COLOR_BayerGR2BGR";
    default: return "none";
  }
}

OpenCvPipeline::OpenCvPipeline(const rt::DetectorConfig& config, int width, int height, int bayer_code)
    : bayer_code_(bayer_code), min_neighbours_(config.min_neighbours) {
  // 8-bit HSV: H = degrees / 2, S and V in 0..255. The project's exclusive bounds map to the
  // nearest inclusive integer bounds. The project's chroma floor (max - min >= chroma_min/510)
  // has no exact HSV form; S = chroma / V, so the loosest saturation floor that keeps every
  // pixel the project keeps is chroma_min / value_max.
  const double h_low = std::floor(config.hue_min_deg / 2.0) + 1.0;
  const double h_high = std::ceil(config.hue_max_deg / 2.0) - 1.0;
  const double v_low = std::floor(config.value_min / 2.0) + 1.0;
  const double v_high = std::ceil(config.value_max / 2.0) - 1.0;
  const double s_low = std::floor(255.0 * config.chroma_min / config.value_max);
  low_ = cv::Scalar(h_low, s_low, v_low);
  high_ = cv::Scalar(h_high, 255, v_high);

  bgr_.create(height, width, CV_8UC3);
  hsv_.create(height, width, CV_8UC3);
  mask_.create(height, width, CV_8UC1);
  count3_.create(height, width, CV_16UC1);
  keep_.create(height, width, CV_8UC1);
  filtered_.create(height, width, CV_8UC1);
  integral_.create(height + 1, width + 1, CV_32SC1);
  box5_.create(std::max(height - 4, 1), std::max(width - 4, 1), CV_32SC1);
  ties_.create(box5_.size(), CV_8UC1);
}

OpenCvResult OpenCvPipeline::run(const BayerView& image) {
  // A Mat header on the caller's buffer: no copy of the frame.
  const cv::Mat mosaic(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data),
                       static_cast<std::size_t>(image.stride));
  cv::cvtColor(mosaic, bgr_, bayer_code_);
  cv::cvtColor(bgr_, hsv_, cv::COLOR_BGR2HSV);
  cv::inRange(hsv_, low_, high_, mask_);  // 0 / 255
  // Dart pixels among the 9 of each 3x3 box (x 255), outside the image counting as 0.
  cv::boxFilter(mask_, count3_, CV_16U, cv::Size(3, 3), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::compare(count3_, 255.0 * min_neighbours_, keep_, cv::CMP_GE);
  cv::bitwise_and(keep_, mask_, filtered_);
  cv::integral(filtered_, integral_, CV_32S);
  // 5x5 box sums from four shifted views of the integral image (box5(x,y) covers [x,x+5)).
  const int w = box5_.cols, h = box5_.rows;
  cv::subtract(integral_(cv::Rect(5, 5, w, h)), integral_(cv::Rect(5, 0, w, h)), box5_);
  cv::subtract(box5_, integral_(cv::Rect(0, 5, w, h)), box5_);
  cv::add(box5_, integral_(cv::Rect(0, 0, w, h)), box5_);
  double best = 0.0;
  cv::minMaxLoc(box5_, nullptr, &best, nullptr, nullptr);
  cv::compare(box5_, best, ties_, cv::CMP_EQ);
  const cv::Moments m = cv::moments(ties_, true);
  OpenCvResult r;
  r.best_box = best / 255.0;
  if (m.m00 > 0.0) {
    r.x = m.m10 / m.m00 + 2.0 + image.offset_x;
    r.y = m.m01 / m.m00 + 2.0 + image.offset_y;
  }
  return r;
}

}  // namespace dartcatch::bench
