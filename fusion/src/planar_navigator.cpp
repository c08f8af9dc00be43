#include "navgw/fusion/planar_navigator.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/baro.hpp"
#include "navgw/nav/heading.hpp"

namespace navgw::gw {
namespace {

constexpr double kGyroCalibratedRadps = 5.0e-4;  // yaw-rate bias known to 0.03 deg/s: calibration valid

}  // namespace

PlanarNavigator::PlanarNavigator(const PlanarNavigatorConfig& config)
    : config_(config), ekf_(config.ekf), inputs_(config.common.odometry, config.common.sample_intervals) {
  if (config_.common.initial_position) {
    height_m_ = config_.common.initial_position->h_m;
    height_known_ = true;
    start_height_sigma_m_ = config_.initial_position_sigma_m;
  }
}

void PlanarNavigator::update(const Measurement& measurement) {
  inputs_.dispatch(measurement, *this);
}

void PlanarNavigator::try_initialize(double t_s) {
  if (ekf_.initialized() || !have_yaw_rate_) return;
  const CommonNavigatorConfig& common = config_.common;
  const std::optional<nav::Geodetic> position = common.initial_position ? common.initial_position : fix_;
  if (!position) return;
  std::optional<double> heading = common.initial_heading_rad;
  double sigma_heading = common.initial_heading_sigma_rad;
  if (common.heading_from_magnetometer() && mag_heading_rad_) {
    heading = mag_heading_rad_;
    sigma_heading = config_.ekf.noise.heading_rad;
  } else if (!heading && course_rad_) {
    // The GNSS course is the heading of a car that does not slip sideways; its error is the velocity
    // error across the track over the speed.
    heading = course_rad_;
    sigma_heading = course_sigma_rad_;
  }
  if (!heading) return;
  nav::PlanarEkfInitialState init;
  init.state.t_s = t_s;
  init.state.pos = *position;
  init.state.heading_rad = *heading;
  // A stored calibration is the best start; its prior sigma stays, as tyres or load may have changed.
  init.state.odo_scale_error = common.calibration.odo_scale_error.value_or(0.0);
  if (common.calibration.gyro_bias_radps)
    init.state.yaw_rate_bias_radps = (*common.calibration.gyro_bias_radps)[2];
  init.sigma_position_m =
      common.initial_position ? config_.initial_position_sigma_m : fix_sigma_horizontal_m_;
  init.sigma_heading_rad = sigma_heading;
  ekf_.initialize(init);
  ekf_.set_yaw_rate(yaw_rate_radps_);
  ekf_.set_speed(inputs_.odometer_speed_mps());
  height_m_ = position->h_m;
  height_known_ = true;
  start_height_sigma_m_ = common.initial_position ? config_.initial_position_sigma_m : fix_sigma_vertical_m_;
  if (baro_height_m_) baro_offset_m_ = *baro_height_m_ - height_m_;
  start_t_s_ = t_s;
}

bool PlanarNavigator::bridge(double t_s, double gap_s) {
  if (!ekf_.initialized()) return false;
  ekf_.bridge_gap(t_s, gap_s);
  return true;
}

void PlanarNavigator::predict_to(double t_s) {
  if (t_s - yaw_rate_t_s_ <= inputs_.gap_bound_s(kSensorEsc)) ekf_.predict(t_s);
}

void PlanarNavigator::on(const EscSample& sample) {
  inputs_.mark_used(kSensorEsc, sample.t_s);
  accel_x_mps2_ = sample.accel_x_mps2;
  accel_y_mps2_ = sample.accel_y_mps2;
  ekf_.predict(sample.t_s);
  yaw_rate_radps_ = sample.yaw_rate_radps;
  yaw_rate_t_s_ = sample.t_s;
  have_yaw_rate_ = true;
  ekf_.set_yaw_rate(sample.yaw_rate_radps);
  try_initialize(sample.t_s);
  if (!ekf_.initialized()) return;
  stationary_ = inputs_.have_odometry() && inputs_.wheels_silent(sample.t_s);
  inputs_.set_event(kZaruActive, false);
  if (stationary_) {
    (void)ekf_.update_zero_rate();
    inputs_.set_event(kZaruActive, true);
  }
}

void PlanarNavigator::on(const WheelSample& sample) {
  nav::OdometryInput in = inputs_.odometry_input(sample);
  if (ekf_.initialized()) {
    in.yaw_rate_radps = ekf_.yaw_rate_radps();
  } else if (have_yaw_rate_) {
    in.yaw_rate_radps = yaw_rate_radps_;
  }
  in.specific_force_x_mps2 = accel_x_mps2_;
  if (!inputs_.update_odometer(in)) return;
  const nav::OdometryOutput& out = inputs_.odometry();
  const double max_wheel_mps = inputs_.max_wheel_speed_mps();
  if (max_wheel_mps > 0.0) moved_ = moved_ || ekf_.initialized();
  predict_to(sample.t_s);
  // A slipping wheel's speed is not the vehicle's: hold the last trusted speed through the slip.
  if (out.trusted()) ekf_.set_speed(out.speed_mps);
  if (!ekf_.initialized() || !out.trusted()) return;
  inputs_.mark_used(kSensorWheels, sample.t_s);
  if (out.yaw_rate_radps && max_wheel_mps > 0.0) {
    const nav::UpdateResult r = ekf_.update_odometry_yaw_rate(*out.yaw_rate_radps);
    inputs_.note(r, kOdometerRejected);
  }
}

void PlanarNavigator::on(const BaroSample& sample) {
  if (!config_.common.has_baro) return;
  const double h = nav::isa_pressure_altitude_m(sample.pressure_pa);
  if (!std::isfinite(h)) return;
  baro_height_m_ = h;
  if (!ekf_.initialized()) return;
  if (!baro_offset_m_) baro_offset_m_ = h - height_m_;
  // The height change since the start: the ISA altitude's offset from the true height (weather) is
  // constant over a drive.
  height_m_ = h - *baro_offset_m_;
  ekf_.set_height(height_m_);
  inputs_.mark_used(kSensorBaro, sample.t_s);
}

void PlanarNavigator::on(const MagSample& sample) {
  // The planar filter has no roll and pitch: the heading is that of a level vehicle, whose error on a
  // road (tilt of a few degrees) is the tilt times the tangent of the dip, within the 3-sigma gate.
  mag_heading_rad_ = nav::true_heading_rad(nav::magnetic_heading_rad(sample.field_b, 0.0, 0.0),
                                           config_.common.declination_rad);
  try_initialize(sample.t_s);
  if (!config_.common.heading_from_magnetometer() || !ekf_.initialized()) return;
  predict_to(sample.t_s);
  const nav::UpdateResult r = ekf_.update_heading(*mag_heading_rad_);
  inputs_.note(r, kMagRejected);
  if (r.fused > 0) inputs_.mark_used(kSensorMag, sample.t_s);
}

void PlanarNavigator::on(const GnssSample& sample) {
  fix_ = nav::Geodetic{sample.lat_rad, sample.lon_rad, sample.h_m.value_or(height_m_)};
  fix_sigma_horizontal_m_ = sample.sigma_horizontal_m;
  fix_sigma_vertical_m_ = sample.sigma_vertical_m;
  if (sample.v_eb_n_mps) {
    const double speed = std::hypot(sample.v_eb_n_mps->x(), sample.v_eb_n_mps->y());
    if (speed >= config_.min_course_speed_mps) {
      course_rad_ = std::atan2(sample.v_eb_n_mps->y(), sample.v_eb_n_mps->x());
      // The course's error is the velocity error across the track over the speed.
      course_sigma_rad_ = sample.sigma_velocity_mps / speed;
    }
  }
  try_initialize(sample.t_s);
  if (!ekf_.initialized()) return;
  predict_to(sample.t_s);
  if (sample.h_m && !config_.common.has_baro) {
    height_m_ = *sample.h_m;
    gnss_height_ = true;
    ekf_.set_height(height_m_);
  }
  GnssOutcome outcome;
  outcome.add(ekf_.update_gnss_position(*fix_, sample.sigma_horizontal_m, sample.age_s));
  if (sample.v_eb_n_mps)
    outcome.add(ekf_.update_gnss_velocity(sample.v_eb_n_mps->head<2>(), sample.sigma_velocity_mps));
  inputs_.note_gnss(sample.t_s, outcome);
}

void PlanarNavigator::fill(double t_s, Solution& out) const {
  inputs_.fill_status(t_s, out);
  const nav::PlanarEkfState& x = ekf_.state();
  inputs_.fill_odometry(x.odo_scale_error, out);
  out.rate_x_radps = out.rate_y_radps = 0.0;
  out.rate_z_radps = ekf_.initialized() ? ekf_.yaw_rate_radps() : yaw_rate_radps_;
  out.accel_x_mps2 = accel_x_mps2_.value_or(0.0);
  out.accel_y_mps2 = accel_y_mps2_.value_or(0.0);
  out.accel_z_mps2 = 0.0;
  out.filter = FilterKind::kPlanar;
  if (!ekf_.initialized()) {
    out.mode = NavMode::kInitialising;
    out.valid = 0;
    return;
  }
  using namespace nav::planar_ekf;
  const nav::PlanarEkfVector s = ekf_.sigmas();
  out.lat_rad = x.pos.lat_rad;
  out.lon_rad = x.pos.lon_rad;
  out.h_m = height_m_;
  const double c = std::cos(x.heading_rad), sn = std::sin(x.heading_rad);
  out.vn_mps = out.speed_mps * c;
  out.ve_mps = out.speed_mps * sn;
  out.vd_mps = 0.0;
  out.roll_rad = out.pitch_rad = 0.0;
  out.heading_rad = wrap_two_pi(x.heading_rad);
  out.sigma_north_m = s(kNorth);
  out.sigma_east_m = s(kEast);
  // The barometer carries the height change; the absolute error is that of the starting height.
  out.sigma_down_m = gnss_height_ ? fix_sigma_vertical_m_ : start_height_sigma_m_;
  // Velocity: the odometer scale along the track, the heading across it.
  const nav::PlanarEkfMatrix& P = ekf_.covariance();
  const double v = inputs_.odometry().speed_mps;
  const double var_along = v * v * P(kOdoScale, kOdoScale);
  const double var_across = out.speed_mps * out.speed_mps * P(kHeading, kHeading);
  out.sigma_vn_mps = std::sqrt(var_along * c * c + var_across * sn * sn);
  out.sigma_ve_mps = std::sqrt(var_along * sn * sn + var_across * c * c);
  out.sigma_vd_mps = 0.0;
  out.sigma_roll_rad = out.sigma_pitch_rad = 0.0;
  out.sigma_heading_rad = s(kHeading);
  out.dead_reckoning_s = inputs_.dead_reckoning_s(t_s, start_t_s_);
  out.odo_scale_error = x.odo_scale_error;
  out.mount_yaw_rad = 0.0;
  out.baro_bias_m = baro_offset_m_.value_or(0.0);
  out.gyro_bias_x_radps = out.gyro_bias_y_radps = 0.0;
  out.gyro_bias_z_radps = x.yaw_rate_bias_radps;
  out.accel_bias_x_mps2 = out.accel_bias_y_mps2 = out.accel_bias_z_mps2 = 0.0;

  using nav::PlanarSensor;
  const auto health = [&](PlanarSensor sensor) -> const nav::SensorHealth& { return ekf_.health(sensor); };
  out.pos_test_ratio = health(PlanarSensor::kGnssPosition).last_test_ratio;
  out.vel_test_ratio = health(PlanarSensor::kGnssVelocity).last_test_ratio;
  out.odo_test_ratio = health(PlanarSensor::kOdometryYawRate).last_test_ratio;
  out.hgt_test_ratio = 0.0;
  out.mag_test_ratio = health(PlanarSensor::kHeading).last_test_ratio;
  out.filter_resets = 0;
  for (std::size_t i = 0; i < nav::kPlanarSensorCount; ++i)
    out.filter_resets += ekf_.health(static_cast<PlanarSensor>(i)).resets;
  out.gnss_rejects =
      health(PlanarSensor::kGnssPosition).rejected + health(PlanarSensor::kGnssVelocity).rejected;
  out.odo_rejects =
      health(PlanarSensor::kOdometryYawRate).rejected + health(PlanarSensor::kZeroRate).rejected;
  out.baro_rejects = 0;
  out.mag_rejects = health(PlanarSensor::kHeading).rejected;
  out.imu_clipped = false;
  const std::uint32_t flags = ekf_.flags();
  const bool fault = (flags & nav::kPlanarEkfNumericalFaults) != 0U;
  const bool rate_ok = (inputs_.timed_out() & kSensorEsc) == 0;
  // The speed is the wheels': without them the prediction runs on a held speed.
  const bool wheels_ok = (inputs_.timed_out() & kSensorWheels) == 0;
  // Roll and pitch are not estimated: the attitude stays invalid, the heading carries the information.
  out.valid = 0;
  if (rate_ok && !fault) {
    out.valid |= kHeadingValid;
    if (height_known_) out.valid |= kAltitudeValid;
    if (wheels_ok) out.valid |= kVelocityValid;
    if (wheels_ok && (flags & nav::flag_bit(nav::PlanarEkfFlag::kPositionInvalid)) == 0U)
      out.valid |= kPositionValid;
  }
  if (s(kYawRateBias) < kGyroCalibratedRadps) out.valid |= kCalibrationValid;
  if (fault) out.valid |= kNumericalFault;
  out.mode = inputs_.filter_mode(t_s, rate_ok && !fault, moved_);
  finish_validity(out, config_.common.validity);
}

}  // namespace navgw::gw
