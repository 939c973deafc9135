#pragma once
// `dartcatch eval`: scores hit predictions against a recording's true impacts
// (docs/evaluation.md says how tracks are matched to throws and what each figure means).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/tools/predictions.hpp"

namespace dartcatch::tools {

struct ThrowEvaluation {
  int throw_id = 0;
  std::int64_t impact_ns = 0;
  Eigen::Vector2d truth = Eigen::Vector2d::Zero();
  int track = 0;  // 0: not tracked
  std::optional<double> last_error_m;  // last estimate before impact
  std::optional<double> error_100ms_m;  // latest estimate at least 100 ms before impact
  std::optional<double> error_150ms_m;
  std::optional<double> first_lead_ms;  // how long before impact the first estimate came
  std::optional<double> last_lead_ms;
  std::optional<double> last_time_error_ms;  // predicted minus true time of impact
  int measurements = 0;  // used by the last estimate
  std::optional<double> last_nees;  // normalised estimation error squared of the last estimate
  std::vector<PredictionRow> estimates;  // the track's estimates before impact, in time order
};

struct Percentiles {
  int count = 0;
  double median = 0.0;
  double p90 = 0.0;
};

struct EvaluationSummary {
  int throws = 0;
  int tracked = 0;
  int false_tracks = 0;      // tracks that are not a throw's main track (duplicates included)
  int duplicate_tracks = 0;  // of those, tracks matched to a throw that has a longer track
  Percentiles last_error_cm, error_100ms_cm, error_150ms_cm, first_lead_ms, measurements;
  Percentiles last_time_error_ms;  // of |predicted - true impact time|
  double mean_last_nees = 0.0;
  double inside_1sigma = 0.0;  // fraction of last estimates whose 1σ ellipse holds the true hit
};

struct Evaluation {
  std::vector<ThrowEvaluation> throws;
  std::vector<int> false_track_ids;
  std::vector<int> duplicate_track_ids;  // subset of false_track_ids
  EvaluationSummary summary;
};

// Matches each prediction track to a throw (docs/evaluation.md) and computes the figures.
Evaluation evaluate(const std::vector<ImpactRow>& impacts, const std::vector<PredictionRow>& predictions);

Percentiles percentiles(std::vector<double> values);
std::string format_evaluation_table(const Evaluation& evaluation);
std::string format_summary(const EvaluationSummary& summary);
std::string summary_json(const EvaluationSummary& summary);

}  // namespace dartcatch::tools
