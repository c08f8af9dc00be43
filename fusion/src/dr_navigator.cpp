#include "navgw/fusion/dr_navigator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/heading.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

constexpr double kWheelsAtRestMps = 0.01;  // every wheel slower than this: the vehicle stands
constexpr double kStandardGravityMps2 = 9.80665;
constexpr double kStartHeightSigmaM = 10.0;  // of the start's height without a barometer

}  // namespace

DeadReckoningNavigator::DeadReckoningNavigator(const DrNavigatorConfig& config)
    : config_(config),
      inputs_(config.common.odometry, config.common.sample_intervals),
      detector_(nav::StationaryDetectorConfig{}),
      initial_heading_sigma_rad_(config.common.initial_heading_sigma_rad) {
  if (config_.common.initial_position)
    start(0.0, *config_.common.initial_position, config_.common.initial_heading_rad.value_or(0.0));
}

void DeadReckoningNavigator::update(const Measurement& measurement) {
  inputs_.dispatch(measurement, *this);
}

void DeadReckoningNavigator::continue_from(double t_s, const Solution& s) {
  start(t_s, {s.lat_rad, s.lon_rad, s.h_m}, s.heading_rad);
  initial_heading_sigma_rad_ = s.sigma_heading_rad;
  initial_position_sigma_m_ = std::hypot(s.sigma_north_m, s.sigma_east_m);
  distance_abs_m_ = 0.0;
  cross_track_sigma_m_ = 0.0;
  distance_before_m_ = 0.0;
}

std::uint8_t DeadReckoningNavigator::propagation_sensor() const noexcept {
  switch (config_.rate_source) {
    case RateSource::kImu:
      return kSensorImu;
    case RateSource::kEsc:
      return kSensorEsc;
    case RateSource::kNone:
      break;
  }
  return kSensorWheels;
}

bool DeadReckoningNavigator::bridge(double t_s, double gap_s) {
  // A rest that spans the gap is not one: the bias estimate at rest starts again.
  detector_.reset();
  rest_since_s_ = -1.0;
  last_rate_t_s_ = -1.0;
  if (!dr_) return false;
  Solution s;
  fill(t_s, s);
  grow_through_gap(s, gap_s);
  continue_from(t_s, s);
  distance_before_m_ = s.distance_m;
  return true;
}

void DeadReckoningNavigator::start(double t_s, const nav::Geodetic& position, double heading_rad) {
  nav::DeadReckoningConfig dc;
  dc.dimension = config_.common.has_baro ? nav::DrDimension::k3D : nav::DrDimension::k2D;
  dc.vertical_source = nav::VerticalSource::kHeight;
  dc.heading_source = config_.common.heading;
  dc.rate_sampling = config_.rate_source == RateSource::kImu ? nav::RateSampling::kIntervalMean
                                                             : nav::RateSampling::kInstantaneous;
  dc.declination_rad = config_.common.declination_rad;
  dc.compensate_earth_rotation = true;
  nav::DrInitialState init;
  init.t_s = t_s;
  init.heading_rad = heading_rad;
  init.speed_mps = inputs_.odometer_speed_mps();
  init.origin = position;
  origin_ = position;
  dr_.emplace(dc, init);
  t_start_s_ = t_s;
  last_distance_m_ = 0.0;
}

// The file comment's sigma_psi(t), t counted from the start or the latest bias estimate.
double DeadReckoningNavigator::heading_sigma_rad(double t_s) const noexcept {
  const double t = t_s - std::max(t_start_s_, bias_time_s_);
  const double sb = bias_sigma_radps();
  const double arw = config_.gyro_arw_radps_per_rthz;
  return std::sqrt(initial_heading_sigma_rad_ * initial_heading_sigma_rad_ + sb * sb * t * t +
                   arw * arw * std::max(t, 0.0));
}

double DeadReckoningNavigator::bias_sigma_radps() const noexcept {
  if (bias_sigma_from_rest_radps_) return *bias_sigma_from_rest_radps_;
  if (config_.odometry_bias) {
    const nav::OdometryGyroBias e = odo_bias_.estimate();
    if (e.samples > 0) return std::min(e.sigma_bias_radps, config_.gyro_bias_sigma_radps);
  }
  return config_.gyro_bias_sigma_radps;
}

void DeadReckoningNavigator::on(const WheelSample& sample) {
  nav::OdometryInput in = inputs_.odometry_input(sample);
  if (config_.rate_source != RateSource::kNone) in.yaw_rate_radps = omega_radps_.z();
  if (config_.rate_source != RateSource::kNone) {
    in.specific_force_x_mps2 = f_mps2_.x();
    if (levelled_) in.pitch_rad = level_.pitch_rad;
  }
  if (!inputs_.update_odometer(in)) return;
  if (inputs_.have_odometry()) inputs_.mark_used(kSensorWheels, sample.t_s);
  if (config_.rate_source == RateSource::kNone) step_dr(sample.t_s, std::nullopt, std::nullopt);
}

void DeadReckoningNavigator::on(const nav::ImuSample& sample) {
  f_mps2_ = sample.f_ib_b_mps2;
  inputs_.mark_used(kSensorImu, sample.t_s);
  rate_sample(sample.t_s, sample.omega_ib_b_radps, true);
}

void DeadReckoningNavigator::on(const EscSample& sample) {
  if (sample.accel_x_mps2) f_mps2_.x() = *sample.accel_x_mps2;
  if (sample.accel_y_mps2) f_mps2_.y() = *sample.accel_y_mps2;
  f_mps2_.z() = -kStandardGravityMps2;  // a level vehicle's vertical specific force: the ESC has no z axis
  inputs_.mark_used(kSensorEsc, sample.t_s);
  rate_sample(sample.t_s, nav::Vec3(0.0, 0.0, sample.yaw_rate_radps), false);
}

void DeadReckoningNavigator::update_standstill(double t_s, bool stationary, const nav::Vec3& omega_radps) {
  stationary_ = stationary;
  if (!stationary) {
    rest_since_s_ = -1.0;
    return;
  }
  if (rest_since_s_ < 0) {
    rest_since_s_ = t_s;
    at_rest_.reset();
  }
  nav::ImuSample s;
  s.t_s = t_s;
  s.omega_ib_b_radps = omega_radps;
  s.f_ib_b_mps2 = f_mps2_;
  at_rest_.add(s);
  if (!config_.standstill_bias || t_s - rest_since_s_ < config_.standstill_min_s || at_rest_.samples() < 20)
    return;
  const double lat = dr_ ? origin_.lat_rad : 0.0;
  const nav::GyroBiasEstimate e = at_rest_.estimate_levelled(lat);
  if (config_.rate_source == RateSource::kImu) {
    gyro_bias_radps_ = e.bias_radps;
    level_ = nav::level_from_specific_force(f_mps2_);
    levelled_ = true;
  } else {
    gyro_bias_radps_.z() = e.bias_radps.z();
  }
  bias_sigma_from_rest_radps_ = std::max(e.sigma_radps.z(), 1e-6);
  bias_time_s_ = t_s;
}

void DeadReckoningNavigator::rate_sample(double t_s, const nav::Vec3& omega_radps, bool full_triad) {
  const double dt = last_rate_t_s_ < 0 ? 0.0 : t_s - last_rate_t_s_;
  if (last_rate_t_s_ >= 0 && dt <= 0) return;
  last_rate_t_s_ = t_s;
  const bool have_odo = inputs_.have_odometry();
  const double max_wheel = inputs_.max_wheel_speed_mps();
  const bool wheels_at_rest = have_odo && max_wheel < kWheelsAtRestMps;
  bool stationary = wheels_at_rest;
  if (full_triad) {
    nav::ImuSample s{t_s, omega_radps, f_mps2_};
    stationary = detector_.update(s, have_odo ? std::optional<double>(max_wheel) : std::nullopt).stationary &&
                 (wheels_at_rest || !have_odo);
  }
  update_standstill(t_s, stationary, omega_radps);

  // The Earth rate seen by a perfect gyro at this attitude; the biases exclude it (GyroBiasAtRest and the
  // odometry estimator both remove it), the dead reckoner removes it again from what it is given.
  const nav::Mat3 C_b_n =
      nav::dcm_from_euler({level_.roll_rad, level_.pitch_rad, dr_ ? dr_->solution().heading_rad : 0.0});
  const nav::Vec3 earth_b = C_b_n.transpose() * nav::omega_ie_n(origin_.lat_rad);

  const nav::OdometryOutput& odo = inputs_.odometry();
  if (config_.odometry_bias && !stationary && have_odo && odo.yaw_rate_radps) {
    odo_bias_.add(omega_radps.z() - earth_b.z(), *odo.yaw_rate_radps, odo.speed_mps, dt);
    const nav::OdometryGyroBias e = odo_bias_.estimate();
    // Used only without a standstill estimate, and once the regression has separated bias and speed term.
    if (!bias_sigma_from_rest_radps_ && e.sigma_bias_radps < 0.5 * config_.gyro_bias_sigma_radps) {
      gyro_bias_radps_.z() = e.bias_radps;
      bias_time_s_ = t_s;
    }
  }
  // ZARU: at rest the heading holds; feed the rate a perfect gyro would measure.
  omega_radps_ = stationary ? earth_b : nav::Vec3(omega_radps - gyro_bias_radps_);
  if (!full_triad) omega_radps_.x() = omega_radps_.y() = 0.0;
  inputs_.set_event(kZuptActive | kZaruActive, stationary);
  if (full_triad) {
    step_dr(t_s, omega_radps_, std::nullopt);
  } else {
    step_dr(t_s, std::nullopt, omega_radps_.z());
  }
}

void DeadReckoningNavigator::step_dr(double t_s, const std::optional<nav::Vec3>& omega_nb,
                                     std::optional<double> yaw_rate) {
  if (!dr_) return;
  nav::DrInput in;
  in.t_s = t_s;
  in.speed_mps = inputs_.odometer_speed_mps();
  in.omega_ib_b_radps = omega_nb;
  in.yaw_rate_radps = yaw_rate;
  if (inputs_.have_odometry()) in.odometry_yaw_rate_radps = inputs_.odometry().yaw_rate_radps;
  in.magnetic_heading_rad = mag_heading_rad_;
  if (levelled_) {
    in.roll_rad = level_.roll_rad;
    in.pitch_rad = level_.pitch_rad;
  }
  in.height_m = baro_height_m_;
  const nav::DrSolution& sol = dr_->step(in);
  if (sol.has(nav::DrFlag::kTimeNotIncreasing)) return;
  const double ds = std::abs(sol.distance_m - last_distance_m_);
  last_distance_m_ = sol.distance_m;
  distance_abs_m_ += ds;
  cross_track_sigma_m_ += ds * heading_sigma_rad(t_s);
}

void DeadReckoningNavigator::on(const BaroSample& sample) {
  if (!config_.common.has_baro) return;
  const double pressure_pa = sample.pressure_pa;
  if (!baro_calibrated_) {
    if (config_.baro_qnh_pa) {
      altimeter_.set_qnh(*config_.baro_qnh_pa);
    } else if (config_.baro_standard) {
      altimeter_.use_standard();
    } else if (config_.baro_height_change_only) {
      altimeter_.start_height_change(pressure_pa);
    } else {
      if (!dr_) return;  // the reference height is the initial height: wait for the pose
      altimeter_.calibrate(pressure_pa, origin_.h_m);
    }
    baro_calibrated_ = true;
  }
  const nav::BaroHeight h = altimeter_.height(pressure_pa);
  if (!h.ok()) return;
  baro_height_m_ = h.mode == nav::BaroMode::kHeightChange ? origin_.h_m + h.height_m : h.height_m;
  inputs_.mark_used(kSensorBaro, sample.t_s);
}

void DeadReckoningNavigator::on(const MagSample& sample) {
  mag_heading_rad_ = nav::magnetic_heading_rad(sample.field_b, level_.roll_rad, level_.pitch_rad);
  if (config_.common.heading == nav::HeadingSource::kMagnetometer ||
      config_.common.heading == nav::HeadingSource::kGyroSmoothedMagnetic)
    inputs_.mark_used(kSensorMag, sample.t_s);
}

void DeadReckoningNavigator::on(const GnssSample& sample) {
  if (dr_) return;  // dead reckoning uses GNSS only to initialise
  double heading = config_.common.initial_heading_rad.value_or(0.0);
  if (sample.v_eb_n_mps && std::hypot(sample.v_eb_n_mps->x(), sample.v_eb_n_mps->y()) > 2.0) {
    heading = std::atan2(sample.v_eb_n_mps->y(), sample.v_eb_n_mps->x());  // course over ground
  }
  start(sample.t_s, {sample.lat_rad, sample.lon_rad, sample.h_m.value_or(0.0)}, heading);
  inputs_.mark_used(kSensorGnss, sample.t_s);
}

void DeadReckoningNavigator::fill(double t_s, Solution& out) const {
  inputs_.fill_status(t_s, out);
  out.speed_mps = inputs_.odometer_speed_mps();
  set_motion(out, omega_radps_, f_mps2_);
  out.gyro_bias_x_radps = gyro_bias_radps_.x();
  out.gyro_bias_y_radps = gyro_bias_radps_.y();
  out.gyro_bias_z_radps = gyro_bias_radps_.z();
  out.roll_rad = level_.roll_rad;
  out.pitch_rad = level_.pitch_rad;
  if (!dr_) {
    out.mode = NavMode::kInitialising;
    out.valid = 0;
    return;
  }
  const nav::DrSolution& sol = dr_->solution();
  const nav::Geodetic pos = sol.position.value_or(origin_);
  out.lat_rad = pos.lat_rad;
  out.lon_rad = pos.lon_rad;
  out.h_m = baro_height_m_.value_or(pos.h_m);
  out.heading_rad = wrap_two_pi(sol.heading_rad);
  const double cp = std::cos(level_.pitch_rad);
  out.vn_mps = out.speed_mps * std::cos(sol.heading_rad) * cp;
  out.ve_mps = out.speed_mps * std::sin(sol.heading_rad) * cp;
  out.vd_mps = -out.speed_mps * std::sin(level_.pitch_rad);
  out.distance_m = distance_before_m_ + sol.distance_m;
  out.dead_reckoning_s = t_s - t_start_s_;

  out.sigma_heading_rad = heading_sigma_rad(t_s);
  const double along = config_.odometer_scale_sigma * distance_abs_m_;
  const double sigma_h = std::hypot(initial_position_sigma_m_, std::hypot(along, cross_track_sigma_m_));
  out.sigma_north_m = out.sigma_east_m = sigma_h / std::numbers::sqrt2;
  // With the barometer its height; without, the start's height, wrong by the road's grade (at most
  // kGapTiltRad, taken as 3 sigma) over the distance driven.
  out.sigma_down_m =
      baro_height_m_ ? 1.0 : std::hypot(kStartHeightSigmaM, nav::kGapTiltRad / 3.0 * distance_abs_m_);
  const double sv = 0.05 + config_.odometer_scale_sigma * std::abs(out.speed_mps);
  out.sigma_vn_mps = out.sigma_ve_mps =
      std::hypot(sv, std::abs(out.speed_mps) * out.sigma_heading_rad) / std::numbers::sqrt2;
  out.sigma_vd_mps = 0.1;
  out.sigma_roll_rad = out.sigma_pitch_rad = levelled_ ? 0.002 : 0.05;

  const std::uint8_t timed_out = inputs_.timed_out();
  const bool wheels_ok = inputs_.have_odometry() && (timed_out & kSensorWheels) == 0;
  const bool rate_ok = config_.rate_source == RateSource::kNone ||
                       (timed_out & (config_.rate_source == RateSource::kImu ? kSensorImu : kSensorEsc)) == 0;
  out.valid = 0;
  if (levelled_) out.valid |= kAttitudeValid;
  if (rate_ok) out.valid |= kHeadingValid;
  if (wheels_ok) out.valid |= kVelocityValid;
  if (wheels_ok && rate_ok) out.valid |= kPositionValid | kAltitudeValid;  // the start's height carried on
  if (baro_height_m_ && (timed_out & kSensorBaro) == 0) out.valid |= kAltitudeValid;  // the barometer's
  if (bias_sigma_from_rest_radps_ || bias_time_s_ > 0) out.valid |= kCalibrationValid;
  if (levelled_ || bias_sigma_from_rest_radps_) out.valid |= kAlignmentConverged;
  const bool learning = config_.standstill_bias && stationary_ && !bias_sigma_from_rest_radps_ &&
                        config_.rate_source != RateSource::kNone;
  if (!wheels_ok || !rate_ok) {
    out.mode = NavMode::kInvalid;
  } else if (learning) {
    out.mode = NavMode::kAligning;
  } else {
    out.mode = NavMode::kDeadReckoning;
  }
  finish_validity(out, config_.common.validity);
}

}  // namespace navgw::gw
