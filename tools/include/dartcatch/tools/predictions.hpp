#pragma once
// The predictions file written by `dartcatch replay` and read by `dartcatch eval`:
//   t_ns,track,x,y,cov_xx,cov_xy,cov_yy,t_impact_ns,n_meas
// one row per filter update that yields a hit prediction; t_ns = trigger time of the newest
// measurement used; x, y on z = 0 in metres; covariances in m².
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::tools {

struct PredictionRow {
  std::int64_t t_ns = 0;
  int track = 0;
  double x = 0.0;
  double y = 0.0;
  double cov_xx = 0.0;
  double cov_xy = 0.0;
  double cov_yy = 0.0;
  std::int64_t t_impact_ns = 0;
  int n_meas = 0;

  friend bool operator==(const PredictionRow&, const PredictionRow&) = default;
};

inline constexpr const char* kPredictionsHeader = "t_ns,track,x,y,cov_xx,cov_xy,cov_yy,t_impact_ns,n_meas";

Result<void> write_predictions(const std::filesystem::path& file, const std::vector<PredictionRow>& rows);
Result<std::vector<PredictionRow>> read_predictions(const std::filesystem::path& file);

}  // namespace dartcatch::tools
