#include "navgw/nav/alignment.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/earth.hpp"

namespace navgw::nav {

LevelAttitude level_from_specific_force(const Vec3& f_ib_b_mps2) noexcept {
  const double fx = f_ib_b_mps2.x(), fy = f_ib_b_mps2.y(), fz = f_ib_b_mps2.z();
  return {std::atan2(-fy, -fz), std::atan(fx / std::hypot(fy, fz))};
}

StationaryDetector::StationaryDetector(const StationaryDetectorConfig& config) noexcept
    : config_(config), window_(std::clamp<std::size_t>(config.window_samples, 1, kMaxWindowSamples)) {}

void StationaryDetector::reset() noexcept {
  next_ = 0;
  count_ = 0;
  was_stationary_ = false;
  since_s_ = 0.0;
  f_ = Sums{};
  omega_ = Sums{};
}

void StationaryDetector::Sums::add(const Vec3& x) noexcept {
  const Vec3 d = x - ref;
  sum += d;
  sum_sq += d.cwiseAbs2();
}

void StationaryDetector::Sums::remove(const Vec3& x) noexcept {
  const Vec3 d = x - ref;
  sum -= d;
  sum_sq -= d.cwiseAbs2();
}

// Exact sums of the ring's samples about their mean (two passes).
void StationaryDetector::resum() noexcept {
  Vec3 mean_f = Vec3::Zero(), mean_w = Vec3::Zero();
  for (std::size_t i = 0; i < count_; ++i) {
    mean_f += ring_[i].f_ib_b_mps2;
    mean_w += ring_[i].omega_ib_b_radps;
  }
  const double n = static_cast<double>(count_);
  f_ = Sums{mean_f / n};
  omega_ = Sums{mean_w / n};
  for (std::size_t i = 0; i < count_; ++i) {
    f_.add(ring_[i].f_ib_b_mps2);
    omega_.add(ring_[i].omega_ib_b_radps);
  }
}

StationaryStatus StationaryDetector::update(const ImuSample& imu,
                                            std::optional<double> max_abs_wheel_speed_mps) noexcept {
  StationaryStatus status;
  auto set = [&status](MotionReason r) { status.reasons |= static_cast<std::uint32_t>(r); };
  if (count_ > 0) {
    const ImuSample& newest = ring_[(next_ + window_ - 1) % window_];
    if (!(imu.t_s > newest.t_s)) {
      set(MotionReason::kTimeNotIncreasing);
      return status;
    }
  } else {
    // The first sample is the reference until the first exact resum.
    f_ = Sums{imu.f_ib_b_mps2};
    omega_ = Sums{imu.omega_ib_b_radps};
  }
  if (count_ == window_) {
    f_.remove(ring_[next_].f_ib_b_mps2);
    omega_.remove(ring_[next_].omega_ib_b_radps);
  }
  ring_[next_] = imu;
  f_.add(imu.f_ib_b_mps2);
  omega_.add(imu.omega_ib_b_radps);
  next_ = (next_ + 1) % window_;
  count_ = std::min(count_ + 1, window_);
  if (next_ == 0) resum();

  if (max_abs_wheel_speed_mps && std::abs(*max_abs_wheel_speed_mps) > config_.wheel_speed_max_mps) {
    set(MotionReason::kWheelsMoving);
  }
  if (count_ < window_) set(MotionReason::kWindowFilling);

  const double n = static_cast<double>(count_);
  status.mean_f_ib_b_mps2 = f_.ref + f_.sum / n;
  status.mean_omega_ib_b_radps = omega_.ref + omega_.sum / n;
  // Sum of squared deviations from the mean: sum (x - ref)^2 - n (mean - ref)^2, never below 0.
  const Vec3 ss_f = (f_.sum_sq - f_.sum.cwiseAbs2() / n).cwiseMax(0.0);
  const Vec3 ss_w = (omega_.sum_sq - omega_.sum.cwiseAbs2() / n).cwiseMax(0.0);
  const double dof = count_ > 1 ? n - 1.0 : 1.0;
  status.std_f_ib_b_mps2 = (ss_f / dof).cwiseSqrt();
  status.std_omega_ib_b_radps = (ss_w / dof).cwiseSqrt();

  if (status.std_f_ib_b_mps2.maxCoeff() > config_.accel_std_max_mps2) set(MotionReason::kAccelVariance);
  if (status.std_omega_ib_b_radps.maxCoeff() > config_.gyro_std_max_radps) set(MotionReason::kGyroVariance);
  if (status.mean_omega_ib_b_radps.norm() > config_.gyro_mean_max_radps) set(MotionReason::kGyroRate);
  if (std::abs(status.mean_f_ib_b_mps2.norm() - config_.gravity_mps2) > config_.gravity_tolerance_mps2) {
    set(MotionReason::kGravityMagnitude);
  }

  status.stationary = status.reasons == 0U;
  if (status.stationary && !was_stationary_)
    since_s_ = ring_[next_ % window_].t_s;  // oldest in the full ring
  was_stationary_ = status.stationary;
  status.stationary_since_s = status.stationary ? since_s_ : 0.0;
  return status;
}

void GyroBiasAtRest::add(const ImuSample& imu) noexcept {
  if (n_ == 0) {
    omega_ref_radps_ = imu.omega_ib_b_radps;
    t_first_s_ = imu.t_s;
  }
  const Vec3 d = imu.omega_ib_b_radps - omega_ref_radps_;
  sum_domega_ += d;
  sum_domega_sq_ += d.cwiseAbs2();
  sum_f_mps2_ += imu.f_ib_b_mps2;
  t_last_s_ = imu.t_s;
  ++n_;
}

void GyroBiasAtRest::reset() noexcept {
  *this = GyroBiasAtRest{};
}

GyroBiasEstimate GyroBiasAtRest::statistics() const noexcept {
  GyroBiasEstimate e;
  e.samples = n_;
  if (n_ == 0) return e;
  const double n = static_cast<double>(n_);
  e.bias_radps = omega_ref_radps_ + sum_domega_ / n;
  if (n_ > 1) {
    const Vec3 var = (sum_domega_sq_ - sum_domega_.cwiseAbs2() / n) / (n - 1.0);
    e.sigma_radps = (var.cwiseMax(0.0) / n).cwiseSqrt();
  }
  e.duration_s = t_last_s_ - t_first_s_;
  return e;
}

GyroBiasEstimate GyroBiasAtRest::estimate(double lat_rad, const Mat3& C_b_n) const noexcept {
  GyroBiasEstimate e = statistics();
  if (n_ == 0) return e;
  e.bias_radps -= C_b_n.transpose() * omega_ie_n(lat_rad);
  return e;
}

GyroBiasEstimate GyroBiasAtRest::estimate_levelled(double lat_rad) const noexcept {
  GyroBiasEstimate e = statistics();
  if (n_ == 0) return e;
  const Vec3 down_b = -sum_f_mps2_.normalized();
  // omega_ie_n has the down component -omega_ie sin(L): remove exactly that along down_b.
  e.bias_radps += down_b * (wgs84::kEarthRate_radps * std::sin(lat_rad));
  e.unremoved_earth_rate_radps = wgs84::kEarthRate_radps * std::cos(lat_rad);
  return e;
}

}  // namespace navgw::nav
