#include "navgw/fusion/planar_navigator.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/baro.hpp"
#include "navgw/nav/heading.hpp"

namespace navgw::gw {
namespace {

constexpr double kWheelsAtRestS = 1.0;           // wheels silent this long before a standstill is declared
constexpr double kGyroCalibratedRadps = 5.0e-4;  // yaw-rate bias known to 0.03 deg/s: calibration valid
constexpr double kHeadingValidRad = 0.1;

}  // namespace

PlanarNavigator::PlanarNavigator(const PlanarNavigatorConfig& config)
    : config_(config), ekf_(config.ekf), odometer_(config.odometry) {
  if (config_.initial_position) {
    height_m_ = config_.initial_position->h_m;
    height_known_ = true;
    start_height_sigma_m_ = config_.initial_position_sigma_m;
  }
}

void PlanarNavigator::note(const nav::UpdateResult& r, std::uint8_t rejected_event) {
  set_event(events_, rejected_event, r.rejected > 0);
}

void PlanarNavigator::try_initialize(double t_s) {
  if (ekf_.initialized() || !have_yaw_rate_) return;
  const std::optional<nav::Geodetic> position = config_.initial_position ? config_.initial_position : fix_;
  if (!position) return;
  std::optional<double> heading = config_.initial_heading_rad;
  double sigma_heading = config_.initial_heading_sigma_rad;
  if (config_.heading_from_magnetometer && mag_heading_rad_) {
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
  init.state.odo_scale_error = config_.calibration.odo_scale_error.value_or(0.0);
  if (config_.calibration.gyro_bias_radps)
    init.state.yaw_rate_bias_radps = (*config_.calibration.gyro_bias_radps)[2];
  init.sigma_position_m =
      config_.initial_position ? config_.initial_position_sigma_m : fix_sigma_horizontal_m_;
  init.sigma_heading_rad = sigma_heading;
  ekf_.initialize(init);
  ekf_.set_yaw_rate(yaw_rate_radps_);
  ekf_.set_speed(have_odo_ ? odo_.speed_mps : 0.0);
  height_m_ = position->h_m;
  height_known_ = true;
  start_height_sigma_m_ = config_.initial_position ? config_.initial_position_sigma_m : fix_sigma_vertical_m_;
  if (baro_height_m_) baro_offset_m_ = *baro_height_m_ - height_m_;
  start_t_s_ = t_s;
}

void PlanarNavigator::on_imu(const nav::ImuSample&) {}

void PlanarNavigator::on_esc(const EscSample& sample) {
  used_.mark(kSensorEsc, sample.t_s);
  accel_x_mps2_ = sample.accel_x_mps2;
  accel_y_mps2_ = sample.accel_y_mps2;
  ekf_.predict(sample.t_s);
  yaw_rate_radps_ = sample.yaw_rate_radps;
  have_yaw_rate_ = true;
  ekf_.set_yaw_rate(sample.yaw_rate_radps);
  try_initialize(sample.t_s);
  if (!ekf_.initialized()) return;
  stationary_ = have_odo_ && sample.t_s - wheels_moving_at_s_ > kWheelsAtRestS;
  set_event(events_, kZaruActive, false);
  if (stationary_) {
    (void)ekf_.update_zero_rate();
    events_ |= kZaruActive;
  }
}

void PlanarNavigator::on_wheels(const WheelSample& sample) {
  nav::OdometryInput in = odometry_input(sample, config_.speed_scale, gear_, steering_rad_);
  if (ekf_.initialized()) {
    in.yaw_rate_radps = ekf_.yaw_rate_radps();
  } else if (have_yaw_rate_) {
    in.yaw_rate_radps = yaw_rate_radps_;
  }
  in.specific_force_x_mps2 = accel_x_mps2_;
  const nav::OdometryOutput out = odometer_.update(in);
  if (out.has(nav::OdometryFlag::kTimeNotIncreasing)) return;
  odo_ = out;
  have_odo_ = out.usable();
  double max_wheel_mps = 0.0;
  for (double s : out.wheel_speed_mps)
    max_wheel_mps = std::max(max_wheel_mps, std::abs(s));
  if (max_wheel_mps > 0.0) {
    wheels_moving_at_s_ = sample.t_s;
    moved_ = moved_ || ekf_.initialized();
  }
  if (have_odo_) distance_m_ += out.distance_m;
  last_wheel_t_s_ = sample.t_s;
  const bool slip = out.usable() && !out.trusted();
  set_event(events_, kWheelSlip, slip);
  ekf_.predict(sample.t_s);
  // A slipping wheel's speed is not the vehicle's: hold the last trusted speed through the slip.
  if (out.trusted()) ekf_.set_speed(out.speed_mps);
  if (!ekf_.initialized() || !out.trusted()) return;
  used_.mark(kSensorWheels, sample.t_s);
  if (out.yaw_rate_radps && max_wheel_mps > 0.0) {
    const nav::UpdateResult r = ekf_.update_odometry_yaw_rate(*out.yaw_rate_radps);
    note(r, kOdometerRejected);
  }
}

void PlanarNavigator::on_gear(double t_s, nav::Gear gear) {
  gear_ = gear;
  used_.mark(kSensorGear, t_s);
}

void PlanarNavigator::on_steering(double t_s, double road_wheel_angle_rad) {
  steering_rad_ = road_wheel_angle_rad;
  used_.mark(kSensorSteering, t_s);
}

void PlanarNavigator::on_baro(double t_s, double pressure_pa) {
  if (!config_.has_baro) return;
  const double h = nav::isa_pressure_altitude_m(pressure_pa);
  if (!std::isfinite(h)) return;
  baro_height_m_ = h;
  if (!ekf_.initialized()) return;
  if (!baro_offset_m_) baro_offset_m_ = h - height_m_;
  // The height change since the start: the ISA altitude's offset from the true height (weather) is
  // constant over a drive.
  height_m_ = h - *baro_offset_m_;
  ekf_.set_height(height_m_);
  used_.mark(kSensorBaro, t_s);
}

void PlanarNavigator::on_mag(double t_s, const nav::Vec3& field_b) {
  // The planar filter has no roll and pitch: the heading is that of a level vehicle, whose error on a
  // road (tilt of a few degrees) is the tilt times the tangent of the dip, within the 3-sigma gate.
  mag_heading_rad_ =
      nav::true_heading_rad(nav::magnetic_heading_rad(field_b, 0.0, 0.0), config_.declination_rad);
  try_initialize(t_s);
  if (!config_.heading_from_magnetometer || !ekf_.initialized()) return;
  ekf_.predict(t_s);
  const nav::UpdateResult r = ekf_.update_heading(*mag_heading_rad_);
  note(r, kMagRejected);
  if (r.fused > 0) used_.mark(kSensorMag, t_s);
}

void PlanarNavigator::on_gnss(const GnssSample& sample) {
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
  ekf_.predict(sample.t_s);
  if (sample.h_m && !config_.has_baro) {
    height_m_ = *sample.h_m;
    gnss_height_ = true;
    ekf_.set_height(height_m_);
  }
  GnssOutcome outcome;
  outcome.add(ekf_.update_gnss_position(*fix_, sample.sigma_horizontal_m, sample.age_s));
  if (sample.v_eb_n_mps)
    outcome.add(ekf_.update_gnss_velocity(sample.v_eb_n_mps->head<2>(), sample.sigma_velocity_mps));
  set_event(events_, kGnssRejected, outcome.rejected);
  if (outcome.used) {
    used_.mark(kSensorGnss, sample.t_s);
    last_gnss_t_s_ = sample.t_s;
  }
}

void PlanarNavigator::on_timeouts(double, std::uint8_t timed_out) {
  timed_out_ = timed_out;
}

void PlanarNavigator::fill(double t_s, Solution& out) const {
  out.t_s = t_s;
  out.timed_out = timed_out_;
  out.events = events_;
  out.used = used_.recent(t_s);
  const nav::PlanarEkfState& x = ekf_.state();
  out.speed_mps = have_odo_ ? odo_.speed_mps * (1.0 + x.odo_scale_error) : 0.0;
  out.distance_m = distance_m_ * (1.0 + x.odo_scale_error);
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
  const double v = odo_.speed_mps;
  const double var_along = v * v * P(kOdoScale, kOdoScale);
  const double var_across = out.speed_mps * out.speed_mps * P(kHeading, kHeading);
  out.sigma_vn_mps = std::sqrt(var_along * c * c + var_across * sn * sn);
  out.sigma_ve_mps = std::sqrt(var_along * sn * sn + var_across * c * c);
  out.sigma_vd_mps = 0.0;
  out.sigma_roll_rad = out.sigma_pitch_rad = 0.0;
  out.sigma_heading_rad = s(kHeading);
  out.dead_reckoning_s = t_s - std::max(last_gnss_t_s_, start_t_s_);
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
  const bool rate_ok = (timed_out_ & kSensorEsc) == 0;
  // Roll and pitch are not estimated: the attitude stays invalid, the heading carries the information.
  out.valid = 0;
  if (rate_ok && !fault) {
    out.valid |= kVelocityValid;
    if (height_known_) out.valid |= kAltitudeValid;
    if (out.sigma_heading_rad < kHeadingValidRad) out.valid |= kHeadingValid;
    if ((flags & nav::flag_bit(nav::PlanarEkfFlag::kPositionInvalid)) == 0U) out.valid |= kPositionValid;
  }
  if (s(kYawRateBias) < kGyroCalibratedRadps) out.valid |= kCalibrationValid;
  if (fault) out.valid |= kNumericalFault;
  if (fault || !rate_ok) {
    out.mode = NavMode::kInvalid;
  } else if (!moved_) {
    out.mode = NavMode::kAligning;
  } else if (t_s - last_gnss_t_s_ <= kUsedHoldS) {
    out.mode = NavMode::kNavigating;
  } else {
    out.mode = NavMode::kDeadReckoning;
  }
}

}  // namespace navgw::gw
