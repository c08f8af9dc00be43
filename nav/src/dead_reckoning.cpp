#include "navgw/nav/dead_reckoning.hpp"

#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

void set_flag(std::uint32_t& flags, DrFlag f) noexcept {
  flags |= static_cast<std::uint32_t>(f);
}

// sin(x) / x with its Taylor series near 0 (error < 1e-17 below |x| = 1e-4).
double sinc(double x) noexcept {
  return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

// Wraps only when outside [-pi, pi]: wrap_pi's fmod round trip would add an ulp of pi to every step.
double keep_in_pi(double angle_rad) noexcept {
  return (angle_rad > kPi || angle_rad < -kPi) ? wrap_pi(angle_rad) : angle_rad;
}

}  // namespace

double heading_rate_from_body_rate(const Vec3& omega_nb_b_radps, double roll_rad, double pitch_rad) noexcept {
  return (omega_nb_b_radps.y() * std::sin(roll_rad) + omega_nb_b_radps.z() * std::cos(roll_rad)) /
         std::cos(pitch_rad);
}

DeadReckoner::DeadReckoner(const DeadReckoningConfig& config, const DrInitialState& initial) noexcept
    : config_(config),
      mag_filter_(config.mag_filter, initial.t_s, wrap_pi(initial.heading_rad)),
      speed_prev_mps_(initial.speed_mps),
      v_n_mps_(initial.speed_mps * Vec3(std::cos(initial.heading_rad), std::sin(initial.heading_rad), 0.0)) {
  solution_.t_s = initial.t_s;
  solution_.heading_rad = wrap_pi(initial.heading_rad);
  solution_.position = initial.origin;
}

std::optional<double> DeadReckoner::heading_rate(const DrInput& in) const noexcept {
  const bool compensate = config_.compensate_earth_rotation && solution_.position.has_value();
  switch (config_.heading_source) {
    case HeadingSource::kGyro:
    case HeadingSource::kGyroSmoothedMagnetic: {
      // The body rate w.r.t. NED: omega_nb_b = omega_ib_b - b_g - C_n_b (omega_ie_n + omega_en_n), the same
      // decomposition as the NED attitude update (Groves (2013) §5.4.1).
      Vec3 omega_in_n = Vec3::Zero();
      if (compensate) {
        omega_in_n = omega_ie_n(solution_.position->lat_rad) + omega_en_n(*solution_.position, v_n_mps_);
      }
      if (in.omega_ib_b_radps) {
        const double roll = in.roll_rad.value_or(0.0);
        const double pitch = in.pitch_rad.value_or(0.0);
        Vec3 omega_nb_b = *in.omega_ib_b_radps - config_.gyro_bias_radps;
        if (compensate) {
          omega_nb_b -= dcm_from_euler({roll, pitch, solution_.heading_rad}).transpose() * omega_in_n;
        }
        return heading_rate_from_body_rate(omega_nb_b, roll, pitch);
      }
      if (in.yaw_rate_radps) return *in.yaw_rate_radps - config_.gyro_bias_radps.z() - omega_in_n.z();
      return std::nullopt;
    }
    case HeadingSource::kDifferentialOdometry: {
      // The wheels turn with the ground: only the transport rate separates their rate from the heading rate.
      if (!in.odometry_yaw_rate_radps) return std::nullopt;
      const double transport_z = compensate ? omega_en_n(*solution_.position, v_n_mps_).z() : 0.0;
      return *in.odometry_yaw_rate_radps - transport_z;
    }
    case HeadingSource::kMagnetometer:
      return std::nullopt;
  }
  return std::nullopt;
}

const DrSolution& DeadReckoner::step(const DrInput& in) noexcept {
  solution_.flags = 0;
  if (!(in.t_s > solution_.t_s)) {
    set_flag(solution_.flags, DrFlag::kTimeNotIncreasing);
    return solution_;
  }
  const double dt_s = in.t_s - solution_.t_s;
  const double ds_m = in.distance_m ? *in.distance_m : 0.5 * (speed_prev_mps_ + in.speed_mps) * dt_s;
  speed_prev_mps_ = in.speed_mps;

  if (config_.dimension != DrDimension::k1D) {
    const double psi_prev = solution_.heading_rad;
    const std::optional<double> rate = heading_rate(in);
    std::optional<double> mean_rate = rate;
    if (rate && rate_prev_radps_ && config_.rate_sampling == RateSampling::kInstantaneous) {
      mean_rate = 0.5 * (*rate_prev_radps_ + *rate);
    }
    rate_prev_radps_ = rate;
    const std::optional<double> mag_true =
        in.magnetic_heading_rad
            ? std::optional<double>(true_heading_rad(*in.magnetic_heading_rad, config_.declination_rad))
            : std::nullopt;
    double psi = psi_prev;
    switch (config_.heading_source) {
      case HeadingSource::kGyro:
      case HeadingSource::kDifferentialOdometry:
        if (mean_rate) {
          psi = keep_in_pi(psi_prev + *mean_rate * dt_s);
        } else {
          set_flag(solution_.flags, DrFlag::kHeadingInputMissing);
        }
        break;
      case HeadingSource::kMagnetometer:
        if (mag_true) {
          psi = *mag_true;
        } else {
          set_flag(solution_.flags, DrFlag::kHeadingInputMissing);
        }
        break;
      case HeadingSource::kGyroSmoothedMagnetic:
        if (!mean_rate && !mag_true) set_flag(solution_.flags, DrFlag::kHeadingInputMissing);
        psi = mag_filter_.step(in.t_s, mean_rate.value_or(0.0), mag_true);
        break;
    }
    advance_position(ds_m, dt_s, psi_prev, wrap_pi(psi - psi_prev), in);
    solution_.heading_rad = psi;
  }
  solution_.distance_m += ds_m;
  solution_.t_s = in.t_s;
  return solution_;
}

void DeadReckoner::advance_position(double ds_m, double dt_s, double heading_prev_rad, double dpsi_rad,
                                    const DrInput& in) noexcept {
  // Chord of the step's arc: mid-point heading, length ds sinc(dpsi / 2).
  const double psi_mid = heading_prev_rad + 0.5 * dpsi_rad;
  const double chord = sinc(0.5 * dpsi_rad);
  double horizontal_m = ds_m;
  double down_m = 0.0;
  if (config_.dimension == DrDimension::k3D) {
    if (config_.vertical_source == VerticalSource::kPitch) {
      if (in.pitch_rad) {
        const double pitch_mid = pitch_prev_rad_ ? 0.5 * (*pitch_prev_rad_ + *in.pitch_rad) : *in.pitch_rad;
        horizontal_m = ds_m * std::cos(pitch_mid);
        down_m = -ds_m * std::sin(pitch_mid);
      } else {
        set_flag(solution_.flags, DrFlag::kVerticalInputMissing);
      }
      pitch_prev_rad_ = in.pitch_rad;
    } else {
      path_m_ += std::abs(ds_m);
      if (in.height_m) {
        update_grade(*in.height_m);
      } else {
        set_flag(solution_.flags, DrFlag::kVerticalInputMissing);
      }
      horizontal_m = ds_m * std::sqrt(1.0 - sin_grade_ * sin_grade_);
      down_m = -std::abs(ds_m) * sin_grade_;
    }
  }
  horizontal_m *= chord;
  const Vec3 dr_n(horizontal_m * std::cos(psi_mid), horizontal_m * std::sin(psi_mid), down_m);
  solution_.r_n_m += dr_n;
  v_n_mps_ = dr_n / dt_s;

  if (solution_.position) {
    // Curvilinear update with the radii at the mid-step latitude and height (Groves (2013) eq. 2.111
    // integrated by the mid-point rule).
    Geodetic& pos = *solution_.position;
    const RadiiOfCurvature r0 = radii_of_curvature(pos.lat_rad);
    const double h_mid = pos.h_m - 0.5 * dr_n.z();
    const double lat_mid = pos.lat_rad + 0.5 * dr_n.x() / (r0.R_N_m + pos.h_m);
    const RadiiOfCurvature r = radii_of_curvature(lat_mid);
    pos.lat_rad += dr_n.x() / (r.R_N_m + h_mid);
    pos.lon_rad = keep_in_pi(pos.lon_rad + dr_n.y() / ((r.R_E_m + h_mid) * std::cos(lat_mid)));
    pos.h_m -= dr_n.z();
  }
}

void DeadReckoner::update_grade(double h_m) noexcept {
  // A grade steeper than 1:2 is no road: the height source glitched.
  constexpr double kMaxSinGrade = 0.5;
  const std::size_t n = heights_.size();
  const std::size_t newest = (heights_next_ + n - 1) % n;
  if (heights_count_ == 0 || path_m_ - heights_[newest].path_m >= config_.grade_baseline_m / 16.0) {
    heights_[heights_next_] = {path_m_, h_m};
    heights_next_ = (heights_next_ + 1) % n;
    heights_count_ = std::min(heights_count_ + 1, n);
  }
  // The newest sample at least one baseline behind; until there is one the grade stays as it is (level).
  for (std::size_t k = 1; k <= heights_count_; ++k) {
    const HeightSample& old = heights_[(heights_next_ + n - k) % n];
    const double span_m = path_m_ - old.path_m;
    if (span_m < config_.grade_baseline_m) continue;
    const double sin_grade = (h_m - old.h_m) / span_m;
    if (std::abs(sin_grade) > kMaxSinGrade) {
      set_flag(solution_.flags, DrFlag::kHeightChangeExceedsDistance);
    } else {
      sin_grade_ = sin_grade;
    }
    return;
  }
}

}  // namespace navgw::nav
