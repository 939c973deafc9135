#include "dartcatch/rt/estimator/swing_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace dartcatch::rt {

namespace {
double seconds_between(std::int64_t from_ns, std::int64_t to_ns) { return static_cast<double>(to_ns - from_ns) * 1e-9; }

constexpr int kS1 = 6;  // s1, ṡ1
constexpr int kS2 = 8;  // s2, ṡ2

// m ← Φ m for Φ = diag([[I, hI], [0, I]], s, s), fixed sizes (no allocation).
template <int Cols>
void apply_transition_rows(Eigen::Matrix<double, 10, Cols>& m, double h, const Eigen::Matrix2d& s) {
  m.template topRows<3>() += h * m.template middleRows<3>(3);
  const Eigen::Matrix<double, 2, Cols> s1 = s * m.template middleRows<2>(kS1);
  const Eigen::Matrix<double, 2, Cols> s2 = s * m.template middleRows<2>(kS2);
  m.template middleRows<2>(kS1) = s1;
  m.template middleRows<2>(kS2) = s2;
}
}  // namespace

Eigen::Matrix2d swing_transition(double omega, double decay, double h) {
  // s(t) = e^{−at}(A cos ωt + B sin ωt) with A = s(0), B = (ṡ(0) + a s(0)) / ω.
  const double e = std::exp(-decay * h);
  const double c = std::cos(omega * h);
  const double s = std::sin(omega * h);
  Eigen::Matrix2d phi;
  phi << c + decay / omega * s, s / omega, -(omega * omega + decay * decay) / omega * s, c - decay / omega * s;
  return e * phi;
}

SwingBasis swing_basis(const Eigen::Vector3d& velocity) {
  const double n = velocity.norm();
  const Eigen::Vector3d d = n > 0.0 ? Eigen::Vector3d(velocity / n) : Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Vector3d e1 = d.cross(Eigen::Vector3d::UnitY());
  if (e1.norm() < 1e-6) e1 = d.cross(Eigen::Vector3d::UnitX());
  SwingBasis b;
  b.e1 = e1.normalized();
  b.e2 = d.cross(b.e1).normalized();
  return b;
}

SwingFilter::SwingFilter(const State10& x, const Cov10& p, std::int64_t t_ns, const SwingModel& model)
    : x_(x), p_(p), t_ns_(t_ns), model_(model) {
  relinearise();
}

Eigen::Vector3d SwingFilter::swing() const { return x_[kS1] * basis_.e1 + x_[kS2] * basis_.e2; }

Cov10 SwingFilter::noise(double h) const {
  Cov10 q = Cov10::Zero();
  q.topLeftCorner<6, 6>() = process_noise(h, model_.q_path);
  const double a = std::abs(h);
  Eigen::Matrix2d w;
  w << a * a * a / 3.0, h * a / 2.0, h * a / 2.0, a;
  q.block<2, 2>(kS1, kS1) = model_.q_swing * w;
  q.block<2, 2>(kS2, kS2) = model_.q_swing * w;
  return q;
}

double SwingFilter::swing_power() const {
  return 0.5 * (x_[kS1] * x_[kS1] + x_[kS2] * x_[kS2]);
}

void SwingFilter::predict_to(std::int64_t t_ns) {
  if (t_ns == t_ns_) return;
  const double h = seconds_between(t_ns_, t_ns);
  // Φ = diag([[I, hI], [0, I]], S, S): applied block by block, O(n²) instead of a dense Φ P Φᵀ
  // (this runs per hypothesis and view on the tracker thread).
  const Eigen::Matrix2d s = swing_transition(model_.omega, model_.decay, h);
  apply_transition_rows(x_, h, s);
  x_.head<6>() += gravity_input(h);
  apply_transition_rows(p_, h, s);   // Φ P
  Cov10 pt = p_.transpose();
  apply_transition_rows(pt, h, s);   // Φ (Φ P)ᵀ = (Φ P Φᵀ)ᵀ
  p_ = 0.5 * (pt + pt.transpose()) + noise(h);
  t_ns_ = t_ns;
  relinearise();
}

Eigen::Matrix<double, 2, 10> SwingFilter::observation(const Eigen::Matrix<double, 2, 3>& h) const {
  Eigen::Matrix<double, 2, 10> o = Eigen::Matrix<double, 2, 10>::Zero();
  o.leftCols<3>() = h;
  o.middleCols<3>(3) = h * lever_jacobian_;
  o.col(kS1) = h * basis_.e1;
  o.col(kS2) = h * basis_.e2;
  return o;
}

void SwingFilter::relinearise() {
  // The flight centre p − L v/|v|: ∂(v/|v|)/∂v = (I − d dᵀ)/|v|. The basis' own dependence on
  // the velocity is second order (the swing is small and the basis turns slowly): not
  // linearised. Both are taken at the predicted state, once per prediction.
  const Eigen::Vector3d v = x_.segment<3>(3);
  const double speed = v.norm();
  basis_ = swing_basis(v);
  lever_jacobian_.setZero();
  if (model_.lever_m != 0.0 && speed > 0.0) {
    const Eigen::Vector3d d = v / speed;
    lever_jacobian_ = -model_.lever_m / speed * (Eigen::Matrix3d::Identity() - d * d.transpose());
  }
}

Eigen::Vector3d SwingFilter::flight_centre() const {
  const Eigen::Vector3d v = x_.segment<3>(3);
  const double speed = v.norm();
  const Eigen::Vector3d behind = speed > 0.0 ? Eigen::Vector3d(model_.lever_m / speed * v) : Eigen::Vector3d::Zero();
  return x_.head<3>() - behind + swing();
}

Eigen::Vector2d SwingFilter::innovation(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b) const {
  return -(h * flight_centre() + b);
}

Eigen::Matrix2d SwingFilter::predicted_covariance(const Eigen::Matrix<double, 2, 3>& h) const {
  const Eigen::Matrix<double, 2, 10> o = observation(h);
  return o.lazyProduct(p_).lazyProduct(o.transpose());
}

double SwingFilter::mahalanobis2(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                                 const Eigen::Matrix2d& r) const {
  const Eigen::Matrix<double, 2, 10> o = observation(h);
  const Eigen::Vector2d y = innovation(h, b);
  const Eigen::Matrix2d s = o.lazyProduct(p_).lazyProduct(o.transpose()) + r;
  return y.dot(s.ldlt().solve(y));
}

double SwingFilter::update_with_likelihood(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                                           const Eigen::Matrix2d& r) {
  const Eigen::Matrix<double, 2, 10> o = observation(h);
  const Eigen::Vector2d y = innovation(h, b);
  const Eigen::Matrix<double, 10, 2> ph = p_.lazyProduct(o.transpose());
  const Eigen::Matrix2d s = o.lazyProduct(ph) + r;
  const Eigen::Matrix2d s_inv = s.inverse();
  const double log_likelihood =
      -0.5 * (y.dot(s_inv * y) + std::log(s.determinant())) - std::log(2.0 * std::numbers::pi);
  const Eigen::Matrix<double, 10, 2> k = ph * s_inv;
  x_ += k * y;
  // P − K S Kᵀ = P − K (P Hᵀ)ᵀ, symmetrised: 20× cheaper than the Joseph form at 10 states, and
  // a 2-row update of a well-conditioned P stays positive definite in double precision.
  const Cov10 p = p_ - k.lazyProduct(ph.transpose());
  p_ = 0.5 * (p + p.transpose());
  return log_likelihood;
}

void SwingFilter::update(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r) {
  update_with_likelihood(h, b, r);
}

std::optional<HitPrediction> SwingFilter::predict_hit(double tip_ratio, double tip_lead_m,
                                                     double min_approach_speed) const {
  const double z = x_[2];
  const double vz = x_[5];
  if (!(z > 0.0) || !(vz < -min_approach_speed)) return std::nullopt;
  // The centre of mass' z is linear in time (gravity along y), so its crossing time is exact;
  // the tip, tip_lead_m ahead along the flight, crosses about tip_lead_m / speed earlier, and the
  // swing must be taken then (at 14 Hz it turns by 0.8 rad in those 9 ms).
  const double tau = -z / vz;
  const Eigen::Vector3d v_board(x_[3], x_[4] - kGravity * tau, vz);
  const double tau_tip = std::max(0.0, tau - tip_lead_m / v_board.norm());
  SwingFilter at = *this;
  at.predict_to(t_ns_ + static_cast<std::int64_t>(std::llround(tau_tip * 1e9)));
  const State10& xb = at.x_;
  const Eigen::Vector3d v = xb.segment<3>(3);
  const double speed = v.norm();
  const Eigen::Vector3d d = v / speed;
  const SwingBasis basis = swing_basis(v);
  // The tip T = p + L d − ratio · swing; from there it slides along the flight to z = 0.
  const Eigen::Vector3d tip = xb.head<3>() + tip_lead_m * d - tip_ratio * (xb[kS1] * basis.e1 + xb[kS2] * basis.e2);
  Eigen::Matrix<double, 2, 3> slide;
  slide << 1.0, 0.0, -v.x() / v.z(), 0.0, 1.0, -v.y() / v.z();
  Eigen::Matrix<double, 3, 10> dtip = Eigen::Matrix<double, 3, 10>::Zero();
  dtip.leftCols<3>().setIdentity();
  dtip.middleCols<3>(3) = tip_lead_m / speed * (Eigen::Matrix3d::Identity() - d * d.transpose());
  dtip.col(kS1) = -tip_ratio * basis.e1;
  dtip.col(kS2) = -tip_ratio * basis.e2;
  const Eigen::Matrix<double, 2, 10> j = slide * dtip;
  HitPrediction hit;
  hit.xy = slide * tip;
  const Eigen::Matrix2d cov = j.lazyProduct(at.p_).lazyProduct(j.transpose());
  hit.covariance = 0.5 * (cov + cov.transpose());
  hit.t_impact_ns = at.t_ns_ + static_cast<std::int64_t>(std::llround(-tip.z() / v.z() * 1e9));
  hit.velocity = v;
  return hit;
}

void SwingBank::start(const State6& x, const Cov6& p, std::int64_t t_ns, const SwingBankConfig& config) {
  n_ = static_cast<std::size_t>(std::clamp(config.hypotheses, 1, static_cast<int>(kMaxSwingHypotheses)));
  weight_floor_ = config.weight_floor;
  for (std::size_t i = 0; i < n_; ++i) {
    const double f = n_ == 1 ? config.f_min_hz
                             : config.f_min_hz + (config.f_max_hz - config.f_min_hz) * static_cast<double>(i) /
                                                     static_cast<double>(n_ - 1);
    SwingModel model;
    model.omega = 2.0 * std::numbers::pi * f;
    model.decay = config.decay;
    model.q_path = config.q_path;
    model.q_swing = config.q_swing;
    model.lever_m = config.lever_m;
    State10 x10 = State10::Zero();
    x10.head<6>() = x;
    Cov10 p10 = Cov10::Zero();
    p10.topLeftCorner<6, 6>() = p;
    const double s2 = config.swing_sigma_m * config.swing_sigma_m;
    const double rate2 = s2 * (model.omega * model.omega + model.decay * model.decay);
    p10(kS1, kS1) = p10(kS2, kS2) = s2;
    p10(kS1 + 1, kS1 + 1) = p10(kS2 + 1, kS2 + 1) = rate2;
    filters_[i] = SwingFilter(x10, p10, t_ns, model);
    weights_[i] = 1.0 / static_cast<double>(n_);
  }
}

void SwingBank::predict_to(std::int64_t t_ns) {
  for (std::size_t i = 0; i < n_; ++i) filters_[i].predict_to(t_ns);
}

double SwingBank::mahalanobis2(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                               const Eigen::Matrix2d& r) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n_; ++i) best = std::min(best, filters_[i].mahalanobis2(h, b, r));
  return best;
}

void SwingBank::update(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r) {
  std::array<double, kMaxSwingHypotheses> ll{};
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n_; ++i) {
    ll[i] = filters_[i].update_with_likelihood(h, b, r);
    top = std::max(top, ll[i]);
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    weights_[i] *= std::exp(ll[i] - top);
    sum += weights_[i];
  }
  for (std::size_t i = 0; i < n_; ++i) weights_[i] = std::max(weights_[i] / sum, weight_floor_);
}

std::optional<HitPrediction> SwingBank::predict_hit(double tip_ratio, double tip_lead_m,
                                                   double min_approach_speed) const {
  std::array<HitPrediction, kMaxSwingHypotheses> hits{};
  std::array<double, kMaxSwingHypotheses> w{};
  double sum = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const auto hit = filters_[i].predict_hit(tip_ratio, tip_lead_m, min_approach_speed);
    if (!hit) continue;
    hits[i] = *hit;
    w[i] = weights_[i];
    sum += w[i];
  }
  if (!(sum > 0.0)) return std::nullopt;
  HitPrediction out;
  out.xy.setZero();
  out.velocity.setZero();
  double t_impact = 0.0;
  const double t0 = static_cast<double>(filters_[0].time_ns());
  for (std::size_t i = 0; i < n_; ++i) {
    if (w[i] == 0.0) continue;
    const double wi = w[i] / sum;
    out.xy += wi * hits[i].xy;
    out.velocity += wi * hits[i].velocity;
    t_impact += wi * (static_cast<double>(hits[i].t_impact_ns) - t0);
  }
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < n_; ++i) {
    if (w[i] == 0.0) continue;
    const Eigen::Vector2d d = hits[i].xy - out.xy;
    cov += (w[i] / sum) * (hits[i].covariance + d * d.transpose());
  }
  out.covariance = 0.5 * (cov + cov.transpose());
  out.t_impact_ns = filters_[0].time_ns() + static_cast<std::int64_t>(std::llround(t_impact));
  return out;
}

void SwingBank::set_swing_power(double power, double noise_per_power) {
  for (std::size_t i = 0; i < n_; ++i) {
    const double w = filters_[i].omega();
    filters_[i].set_swing_noise(noise_per_power * w * w * w * power);
  }
}

const SwingFilter& SwingBank::best() const {
  std::size_t best = 0;
  for (std::size_t i = 1; i < n_; ++i) {
    if (weights_[i] > weights_[best]) best = i;
  }
  return filters_[best];
}

}  // namespace dartcatch::rt
