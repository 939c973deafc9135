#include "dartcatch/tools/axis_report.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "dartcatch/rt/estimator/dart_axis.hpp"

namespace dartcatch::tools {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;

double nees(const rt::AxisEstimate& e, const Eigen::Vector3d& truth) {
  const Eigen::Vector3d delta = truth - truth.dot(e.axis) * e.axis;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(e.covariance, Eigen::ComputeFullU);
  double out = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double along = svd.matrixU().col(k).dot(delta);
    out += along * along / svd.singularValues()[k];
  }
  return out;
}

// The true flight direction at a truth row: central differences of the centre of mass over the
// throw's neighbouring rows.
Eigen::Vector3d flight_direction(const std::vector<TruthRow>& truth, std::size_t i) {
  const TruthRow& r = truth[i];
  const TruthRow* before = i > 0 && truth[i - 1].throw_id == r.throw_id ? &truth[i - 1] : nullptr;
  const TruthRow* after = i + 1 < truth.size() && truth[i + 1].throw_id == r.throw_id ? &truth[i + 1] : nullptr;
  const TruthRow& a = before != nullptr ? *before : r;
  const TruthRow& b = after != nullptr ? *after : r;
  return (b.com - a.com).normalized();
}

double image_angle_error(const CameraModel& cam, const TruthRow& r, double measured) {
  const Eigen::Vector3d axis = (r.tip - r.tail).normalized();
  const auto a = cam.project(r.tail + 1e-4 * axis), b = cam.project(r.tail - 1e-4 * axis);
  if (!a || !b) return 0.0;
  const Eigen::Vector2d d = *a - *b;
  double e = std::fmod(std::abs(std::atan2(d.y(), d.x()) - measured), std::numbers::pi);
  return std::min(e, std::numbers::pi - e) * kDeg;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[k];
}
}  // namespace

AxisReporter::AxisReporter(double prior_sigma_rad, double match_radius_px)
    : prior_sigma_rad_(prior_sigma_rad), match_radius_px_(match_radius_px) {
  report_.prior_sigma_deg = prior_sigma_rad * kDeg;
}

void AxisReporter::observe(const Recording& recording, const TriggerRow& trigger,
                           std::span<const rt::CameraDetections> cams) {
  if (models_.empty())
    for (const RecordingCamera& c : recording.cameras) models_.emplace_back(c.calibration);
  const auto& truth = recording.truth;
  // Truth rows are grouped by throw, each throw's in trigger order; find this trigger's rows.
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TruthRow& r = truth[i];
    if (r.seq != trigger.seq) continue;
    ++report_.truth_rows;
    AxisSample s;
    s.throw_id = r.throw_id;
    s.seq = r.seq;
    s.depth_m = r.tail.z();
    const Eigen::Vector3d axis = (r.tip - r.tail).normalized();
    const Eigen::Vector3d flight = flight_direction(truth, i);
    s.wobble_deg = rt::axis_angle_between(axis, flight) * kDeg;
    std::array<rt::AxisView, 2> views;
    bool both = cams.size() >= 2;
    for (std::size_t c = 0; c < 2 && both; ++c) {
      const auto at = models_[c].project(r.tail);
      const rt::Candidate* best = nullptr;
      double best_d = match_radius_px_;
      if (at && cams[c].usable) {
        for (const rt::Candidate& k : cams[c].candidates) {
          const double d = (Eigen::Vector2d(k.x, k.y) - *at).norm();
          if (!k.clipped && d < best_d) {
            best_d = d;
            best = &k;
          }
        }
      }
      const auto v = best != nullptr ? rt::make_axis_view(models_[c], static_cast<int>(c), {best->x, best->y},
                                                          best->axis_angle, best->axis_sigma)
                                     : std::nullopt;
      if (!v) {
        both = false;
        break;
      }
      views[c] = *v;
      s.image_error_deg[c] = image_angle_error(models_[c], r, best->axis_angle);
      s.image_sigma_deg[c] = best->axis_sigma * kDeg;
    }
    if (!both) {
      ++report_.without_both_views;
      continue;
    }
    if (const auto e = rt::estimate_axis(views, flight, 0.0)) {
      s.two_view_deg = rt::axis_angle_between(e->axis, axis) * kDeg;
      s.two_view_nees = nees(*e, axis);
    }
    if (const auto e = rt::estimate_axis(views, flight, prior_sigma_rad_)) {
      s.with_prior_deg = rt::axis_angle_between(e->axis, axis) * kDeg;
      s.with_prior_nees = nees(*e, axis);
    }
    report_.samples.push_back(s);
  }
}

TruthAxes::TruthAxes(double sigma_rad, std::uint64_t seed, double match_radius_px)
    : sigma_rad_(sigma_rad), match_radius_px_(match_radius_px), state_(seed * 0x9E3779B97F4A7C15ull + 1) {}

void TruthAxes::rewrite(const Recording& recording, const TriggerRow& trigger, std::size_t camera,
                        std::vector<rt::Candidate>& candidates) {
  if (models_.empty())
    for (const RecordingCamera& c : recording.cameras) models_.emplace_back(c.calibration);
  // Box-Muller on xorshift64*: the same noise on every platform.
  auto uniform = [this]() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return (static_cast<double>((state_ * 0x2545F4914F6CDD1Dull) >> 11) + 0.5) * 0x1.0p-53;
  };
  for (const TruthRow& r : recording.truth) {
    if (r.seq != trigger.seq) continue;
    const auto at = models_[camera].project(r.tail);
    const Eigen::Vector3d axis = (r.tip - r.tail).normalized();
    const auto a = models_[camera].project(r.tail + 1e-4 * axis), b = models_[camera].project(r.tail - 1e-4 * axis);
    if (!at || !a || !b) continue;
    const Eigen::Vector2d d = *a - *b;
    for (rt::Candidate& k : candidates) {
      if ((Eigen::Vector2d(k.x, k.y) - *at).norm() >= match_radius_px_) continue;
      const double noise = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * std::numbers::pi * uniform());
      k.axis_angle = std::atan2(d.y(), d.x()) + sigma_rad_ * noise;
      k.axis_sigma = sigma_rad_;
    }
  }
}

std::string format_axis_report(const AxisReport& report) {
  std::vector<double> wobble, two, prior, two_nees, prior_nees, image, image_sigma;
  std::size_t undetermined = 0;
  for (const AxisSample& s : report.samples) {
    wobble.push_back(s.wobble_deg);
    prior.push_back(s.with_prior_deg);
    prior_nees.push_back(s.with_prior_nees);
    for (int c = 0; c < 2; ++c) {
      image.push_back(s.image_error_deg[c]);
      image_sigma.push_back(s.image_sigma_deg[c]);
    }
    if (s.two_view_deg < 0.0) {
      ++undetermined;
      continue;
    }
    two.push_back(s.two_view_deg);
    two_nees.push_back(s.two_view_nees);
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  };
  char buffer[1024];
  std::snprintf(buffer, sizeof buffer,
                "axis: %llu truth rows, %zu with a candidate in both cameras (%llu without)\n"
                "  image angle error     median %.2f p90 %.2f deg (stated sigma median %.2f)\n"
                "  axis = flight dir.    median %.2f p90 %.2f deg (the wobble)\n"
                "  two views, no prior   median %.2f p90 %.2f deg, mean NEES %.2f (%zu not determined)\n"
                "  two views + prior %.0f  median %.2f p90 %.2f deg, mean NEES %.2f\n",
                static_cast<unsigned long long>(report.truth_rows), report.samples.size(),
                static_cast<unsigned long long>(report.without_both_views), quantile(image, 0.5),
                quantile(image, 0.9), quantile(image_sigma, 0.5), quantile(wobble, 0.5), quantile(wobble, 0.9),
                quantile(two, 0.5), quantile(two, 0.9), mean(two_nees), undetermined, report.prior_sigma_deg,
                quantile(prior, 0.5), quantile(prior, 0.9), mean(prior_nees));
  return buffer;
}

Result<void> write_axis_samples(const std::string& path, const AxisReport& report) {
  std::ofstream out(path);
  if (!out) return fail(path + ": cannot open for writing");
  out << "throw,seq,depth_m,wobble_deg,two_view_deg,two_view_nees,with_prior_deg,with_prior_nees,"
         "image_error0_deg,image_sigma0_deg,image_error1_deg,image_sigma1_deg\n";
  for (const AxisSample& s : report.samples) {
    out << s.throw_id << ',' << s.seq << ',' << s.depth_m << ',' << s.wobble_deg << ',' << s.two_view_deg << ','
        << s.two_view_nees << ',' << s.with_prior_deg << ',' << s.with_prior_nees << ',' << s.image_error_deg[0]
        << ',' << s.image_sigma_deg[0] << ',' << s.image_error_deg[1] << ',' << s.image_sigma_deg[1] << '\n';
  }
  if (!out) return fail(path + ": write failed");
  return {};
}

}  // namespace dartcatch::tools
