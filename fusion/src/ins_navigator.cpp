#include "navgw/fusion/ins_navigator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "navgw/nav/baro.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/heading.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

constexpr double kAlignedTiltSigmaRad = 0.005;  // fine levelling done (0.3 deg)
// In-motion start: the specific force includes the vehicle's acceleration (up to ~3 m/s^2 in traffic,
// i.e. ~0.3 rad of apparent tilt, but typically < 0.5 m/s^2 on a cruise), so the levelling is coarse.
constexpr double kInMotionLevelSigmaRad = 0.05;
// A fix without a height: its vertical sigma, large enough to carry no information.
constexpr double kNoHeightSigmaM = 1e4;
constexpr double kInMotionMaxFixAgeS = 0.5;  // the GNSS velocity must describe the current motion
constexpr double kZuptIntervalS = 0.02;      // zero-velocity / zero-rate updates at most at 50 Hz
constexpr double kFirstIntervalS = 0.01;     // the interval of an IMU sample without a previous one
// The largest heading growth (1 sigma) a filter is carried through a gap with: 3 deg, where the
// linearised attitude error model still holds (small-angle error under 1 % at 3 sigma).
constexpr double kMaxCarriedHeadingRad = 0.05;

// A stored calibration is the filter's best start; the prior sigmas stay, as tyres, load or the
// mounting may have changed since.
void apply_calibration(const StoredCalibration& c, nav::EkfInitialState& init) {
  init.odo_scale_error = c.odo_scale_error.value_or(0.0);
  init.mount_yaw_rad = c.mount_yaw_rad.value_or(0.0);
  if (c.gyro_bias_radps)
    init.gyro_bias_radps =
        nav::Vec3((*c.gyro_bias_radps)[0], (*c.gyro_bias_radps)[1], (*c.gyro_bias_radps)[2]);
}

}  // namespace

AlignedFix align_late_fix(const nav::Geodetic& position, const std::optional<nav::Vec3>& v_n_mps,
                          double age_s, const nav::Vec3& v_now_n_mps, const nav::Vec3& a_now_n_mps) noexcept {
  AlignedFix out{position, v_n_mps};
  if (!(age_s > 0.0)) return out;
  const nav::RadiiOfCurvature radii = nav::radii_of_curvature(position.lat_rad);
  out.position.lat_rad += v_now_n_mps.x() * age_s / (radii.R_N_m + position.h_m);
  out.position.lon_rad +=
      v_now_n_mps.y() * age_s / ((radii.R_E_m + position.h_m) * std::cos(position.lat_rad));
  out.position.h_m -= v_now_n_mps.z() * age_s;
  if (out.v_n_mps) *out.v_n_mps += a_now_n_mps * age_s;
  return out;
}

InsNavigator::InsNavigator(const InsNavigatorConfig& config)
    : config_(config),
      ekf_(config.ekf),
      detector_(nav::StationaryDetectorConfig{}),
      inputs_(config.common.odometry, config.common.sample_intervals) {}

void InsNavigator::update(const Measurement& measurement) {
  inputs_.dispatch(measurement, *this);
}

void InsNavigator::initialize(double t_s, const nav::StationaryStatus& rest) {
  const nav::Geodetic position =
      restart_ ? restart_->position
               : config_.common.initial_position.value_or(fix_.value_or(nav::Geodetic{}));
  double heading = restart_ ? restart_->heading_rad : config_.common.initial_heading_rad.value_or(0.0);
  double sigma_heading = restart_ ? restart_->sigma_heading_rad : config_.common.initial_heading_sigma_rad;
  if (config_.common.heading_from_magnetometer() && mag_heading_rad_) {
    heading = *mag_heading_rad_;
    sigma_heading = config_.ekf.noise.mag_heading_rad;
  }
  const nav::CoarseAlignment a =
      nav::coarse_alignment(rest.mean_f_ib_b_mps2, heading, sigma_heading,
                            config_.ekf.initial.accel_bias_mps2, rest.std_f_ib_b_mps2.norm() / 10.0);
  nav::EkfInitialState init;
  init.nav.t_s = t_s;
  init.nav.pos = position;
  init.nav.C_b_n = nav::dcm_from_euler(a.attitude);
  init.sigma_level_rad = a.sigma_level_rad;
  init.sigma_heading_rad = a.sigma_heading_rad;
  init.level_from_specific_force = true;  // levelled at rest: the tilt error is the accel bias over g
  start_filter(t_s, init, restart_.has_value());
}

void InsNavigator::start_filter(double t_s, nav::EkfInitialState& init, bool held_position) {
  // A position from a GNSS fix has the fix's vertical accuracy as its height sigma.
  if (!config_.common.initial_position) init.sigma_height_m = fix_sigma_height_m_;
  if (baro_height_m_) {
    // The reference calibration at the initial height: the bias error is that height's error.
    init.baro_bias_m = *baro_height_m_ - init.nav.pos.h_m;
    init.baro_bias_from_height = true;
  }
  apply_calibration(config_.common.calibration, init);
  if (restart_) {
    // A restart after a gap keeps the sensor-error estimates, and a held position its grown accuracy.
    init.gyro_bias_radps = restart_->calibration.gyro_bias_radps;
    init.accel_bias_mps2 = restart_->calibration.accel_bias_mps2;
    init.odo_scale_error = restart_->calibration.odo_scale_error;
    init.mount_pitch_rad = restart_->calibration.mount_pitch_rad;
    init.mount_yaw_rad = restart_->calibration.mount_yaw_rad;
    if (held_position) {
      init.sigma_horizontal_m = restart_->sigma_horizontal_m;
      init.sigma_height_m = restart_->sigma_height_m;
    }
    restart_.reset();
  }
  // The heading above is the vehicle's (configured, magnetic or GNSS course); the IMU's differs by the
  // mounting yaw, C_b_n = C_v_n C_b_v: turn the attitude about the local vertical by it.
  init.nav.C_b_n = nav::dcm_from_euler({0.0, 0.0, init.mount_yaw_rad}) * init.nav.C_b_n;
  ekf_.initialize(init);
  start_t_s_ = t_s;
}

void InsNavigator::initialize_in_motion(double t_s) {
  // Groves (2013) §14.4.1: in motion the heading comes from the GNSS course (a car does not slip
  // sideways), the velocity from GNSS, the levelling from the current specific force with a wide sigma;
  // the filter's GNSS updates complete the alignment.
  const nav::Vec3& v = *fix_velocity_;
  const nav::LevelAttitude level = nav::level_from_specific_force(ekf_.f_ib_b_mps2());
  nav::EkfInitialState init;
  init.nav.t_s = t_s;
  init.nav.pos = restart_ ? *fix_ : config_.common.initial_position.value_or(*fix_);
  init.nav.v_eb_n_mps = v;
  init.nav.C_b_n = nav::dcm_from_euler({level.roll_rad, level.pitch_rad, std::atan2(v.y(), v.x())});
  init.sigma_level_rad = kInMotionLevelSigmaRad;
  init.sigma_heading_rad = fix_velocity_sigma_mps_ / std::hypot(v.x(), v.y());
  start_filter(t_s, init, false);
  moved_ = true;
}

bool InsNavigator::bridge(double t_s, double gap_s) {
  // A rest that spans the gap is not one.
  detector_.reset();
  stationary_ = false;
  const double cycle_s = inputs_.cycle_s(kSensorImu) > 0.0 ? inputs_.cycle_s(kSensorImu) : kFirstIntervalS;
  last_imu_t_s_ = std::max(last_imu_t_s_, t_s - cycle_s);
  if (!ekf_.initialized()) return false;
  const nav::GapGrowth growth = nav::gap_growth(gap_s, ekf_.state().nav.v_eb_n_mps.norm());
  if (growth.heading_rad <= kMaxCarriedHeadingRad) {
    ekf_.bridge_gap(last_imu_t_s_, gap_s);
    return true;
  }
  Solution held;
  fill(t_s, held);
  grow_through_gap(held, gap_s);
  restart_ = Restart{{held.lat_rad, held.lon_rad, held.h_m},
                     std::hypot(held.sigma_north_m, held.sigma_east_m) / std::numbers::sqrt2,
                     held.sigma_down_m,
                     held.heading_rad,
                     held.sigma_heading_rad,
                     ekf_.state()};
  ekf_ = nav::Ekf(config_.ekf);
  return true;
}

void InsNavigator::on(const nav::ImuSample& sample) {
  if (last_imu_t_s_ >= 0 && !(sample.t_s > last_imu_t_s_)) return;
  const double t_prev = last_imu_t_s_ < 0 ? sample.t_s - kFirstIntervalS : last_imu_t_s_;
  last_imu_t_s_ = sample.t_s;
  inputs_.mark_used(kSensorImu, sample.t_s);
  const bool have_odo = inputs_.have_odometry();
  const nav::StationaryStatus st = detector_.update(
      sample, have_odo ? std::optional<double>(inputs_.max_wheel_speed_mps()) : std::nullopt);
  stationary_ = st.stationary && (!have_odo || inputs_.wheels_silent(sample.t_s));
  if (!ekf_.initialized()) {
    (void)ekf_.predict(nav::to_increment(sample, t_prev));  // only keeps the latest rates for fill()
    // After a gap the filter starts again at rest only with a heading it can linearise about (held or
    // magnetic); without, it waits for a GNSS course (an EKF started with tens of degrees of heading
    // error converges to a confident wrong heading).
    const bool can_start = restart_ ? restart_->sigma_heading_rad <= kMaxCarriedHeadingRad ||
                                          (config_.common.heading_from_magnetometer() && mag_heading_rad_)
                                    : config_.common.initial_position || fix_;
    if (stationary_ && can_start) {
      initialize(sample.t_s, st);
    } else if (!stationary_ && fix_velocity_ && sample.t_s - fix_t_s_ <= kInMotionMaxFixAgeS &&
               std::hypot(fix_velocity_->x(), fix_velocity_->y()) >= config_.min_course_speed_mps) {
      initialize_in_motion(sample.t_s);
    }
    return;
  }
  (void)ekf_.predict(nav::to_increment(sample, t_prev));
  inputs_.set_event(kZuptActive | kZaruActive, false);
  if (stationary_) {
    // At most every kZuptIntervalS: consecutive IMU intervals at rest share their vibration, so fusing
    // every one of a fast IMU's samples as independent evidence would overstate it, at six scalar
    // updates per sample.
    if (sample.t_s - last_zupt_t_s_ >= kZuptIntervalS * (1.0 - 1e-6)) {
      (void)ekf_.update_zero_velocity();
      (void)ekf_.update_zero_rate(st.std_omega_ib_b_radps);
      last_zupt_t_s_ = sample.t_s;
    }
    inputs_.set_event(kZuptActive | kZaruActive, true);
  } else {
    moved_ = true;
  }
}

void InsNavigator::on(const EscSample& sample) {
  inputs_.mark_used(kSensorEsc, sample.t_s);
}

void InsNavigator::on(const WheelSample& sample) {
  nav::OdometryInput in = inputs_.odometry_input(sample);
  if (ekf_.initialized()) {
    const nav::Mat3 C_b_v = ekf_.C_b_v();
    in.yaw_rate_radps = (C_b_v * ekf_.omega_ib_b_radps()).z();
    in.specific_force_x_mps2 = (C_b_v * ekf_.f_ib_b_mps2()).x();
    in.pitch_rad = nav::euler_from_dcm(ekf_.state().nav.C_b_n).pitch_rad;
  }
  if (!inputs_.update_odometer(in)) return;
  if (!ekf_.initialized() || !inputs_.have_odometry()) return;
  const nav::OdometryOutput& out = inputs_.odometry();
  const nav::UpdateResult r = ekf_.update_odometer(out.speed_mps, out.trusted());
  inputs_.note(r, kOdometerRejected);
  if (r.fused > 0) inputs_.mark_used(kSensorWheels, sample.t_s);
}

void InsNavigator::on(const BaroSample& sample) {
  if (!config_.common.has_baro) return;
  const double h = nav::isa_pressure_altitude_m(sample.pressure_pa);
  if (!std::isfinite(h)) return;
  baro_height_m_ = h;
  if (!ekf_.initialized()) return;
  const nav::UpdateResult r = ekf_.update_baro(h);
  inputs_.note(r, kBaroRejected);
  if (r.fused > 0) inputs_.mark_used(kSensorBaro, sample.t_s);
}

void InsNavigator::on(const MagSample& sample) {
  const nav::Euler e = nav::euler_from_dcm(ekf_.state().nav.C_b_n);
  const double roll =
      ekf_.initialized() ? e.roll_rad : nav::level_from_specific_force(ekf_.f_ib_b_mps2()).roll_rad;
  const double pitch =
      ekf_.initialized() ? e.pitch_rad : nav::level_from_specific_force(ekf_.f_ib_b_mps2()).pitch_rad;
  mag_heading_rad_ = nav::true_heading_rad(nav::magnetic_heading_rad(sample.field_b, roll, pitch),
                                           config_.common.declination_rad);
  if (!config_.common.heading_from_magnetometer() || !ekf_.initialized()) return;
  const nav::UpdateResult r = ekf_.update_mag_heading(*mag_heading_rad_);
  inputs_.note(r, kMagRejected);
  if (r.fused > 0) inputs_.mark_used(kSensorMag, sample.t_s);
}

void InsNavigator::on(const GnssSample& sample) {
  AlignedFix fix{
      {sample.lat_rad, sample.lon_rad, sample.h_m.value_or(fix_ ? fix_->h_m : ekf_.state().nav.pos.h_m)},
      sample.v_eb_n_mps};
  if (ekf_.initialized()) {
    // The kinematic acceleration a = C_b_n f_ib_b + g (Groves (2013) eq. 5.54 without the Coriolis term,
    // 2 omega_ie x v < 3e-3 m/s^2 at road speeds).
    const nav::NavState& n = ekf_.state().nav;
    const nav::Vec3 a_n = n.C_b_n * ekf_.f_ib_b_mps2() + nav::gravity_n(n.pos);
    fix = align_late_fix(fix.position, fix.v_n_mps, sample.age_s, n.v_eb_n_mps, a_n);
  } else if (fix.v_n_mps) {
    // Before the filter starts (an in-motion start takes this fix) the fix's own velocity carries it
    // forward; its acceleration is not known yet.
    fix = align_late_fix(fix.position, fix.v_n_mps, sample.age_s, *fix.v_n_mps, nav::Vec3::Zero());
  }
  const nav::Geodetic& pos = fix.position;
  fix_ = pos;
  fix_t_s_ = sample.t_s;
  fix_velocity_ = fix.v_n_mps;
  fix_velocity_sigma_mps_ = sample.sigma_velocity_mps;
  // Without a height the vertical component carries no information: a large sigma keeps it harmless.
  const double sv = sample.h_m ? sample.sigma_vertical_m : kNoHeightSigmaM;
  fix_sigma_height_m_ = sv;
  if (!ekf_.initialized()) return;
  const double sh = sample.sigma_horizontal_m;
  GnssOutcome outcome;
  outcome.add(ekf_.update_gnss_position(pos, nav::Vec3(sh, sh, sv)));
  if (fix.v_n_mps)
    outcome.add(ekf_.update_gnss_velocity(*fix.v_n_mps, nav::Vec3::Constant(sample.sigma_velocity_mps)));
  inputs_.note_gnss(sample.t_s, outcome);
}

void InsNavigator::fill(double t_s, Solution& out) const {
  inputs_.fill_status(t_s, out);
  inputs_.fill_odometry(ekf_.state().odo_scale_error, out);

  const nav::Mat3 C_b_v = ekf_.C_b_v();
  set_motion(out, C_b_v * ekf_.omega_ib_b_radps(), C_b_v * ekf_.f_ib_b_mps2());
  out.filter = FilterKind::kStrapdown;
  if (!ekf_.initialized()) {
    out.mode = NavMode::kInitialising;
    out.valid = 0;
    return;
  }
  const nav::EkfState& x = ekf_.state();
  const nav::EkfVector s = ekf_.sigmas();
  using namespace nav::ekf;
  out.lat_rad = x.nav.pos.lat_rad;
  out.lon_rad = x.nav.pos.lon_rad;
  out.h_m = x.nav.pos.h_m;
  out.vn_mps = x.nav.v_eb_n_mps.x();
  out.ve_mps = x.nav.v_eb_n_mps.y();
  out.vd_mps = x.nav.v_eb_n_mps.z();
  // The vehicle's attitude: the IMU's with the estimated mounting removed, C_v_n = C_b_n C_v_b.
  const nav::Euler e = nav::euler_from_dcm(x.nav.C_b_n * C_b_v.transpose());
  out.roll_rad = e.roll_rad;
  out.pitch_rad = e.pitch_rad;
  out.heading_rad = wrap_two_pi(e.yaw_rad);
  out.sigma_north_m = s(kPos);
  out.sigma_east_m = s(kPos + 1);
  out.sigma_down_m = s(kPos + 2);
  out.sigma_vn_mps = s(kVel);
  out.sigma_ve_mps = s(kVel + 1);
  out.sigma_vd_mps = s(kVel + 2);
  // dpsi is resolved in NED: north/east tilt errors map to roll/pitch through the heading.
  const double ch = std::cos(e.yaw_rad), sh = std::sin(e.yaw_rad);
  const nav::Mat3 Pa = ekf_.covariance().block<3, 3>(kAtt, kAtt);
  const double var_roll = ch * ch * Pa(0, 0) + 2 * ch * sh * Pa(0, 1) + sh * sh * Pa(1, 1);
  const double var_pitch = sh * sh * Pa(0, 0) - 2 * ch * sh * Pa(0, 1) + ch * ch * Pa(1, 1);
  out.sigma_roll_rad = std::sqrt(std::max(var_roll, 0.0));
  out.sigma_pitch_rad = std::sqrt(std::max(var_pitch, 0.0));
  out.sigma_heading_rad = s(kAtt + 2);
  out.dead_reckoning_s = inputs_.dead_reckoning_s(t_s, start_t_s_);

  out.odo_scale_error = x.odo_scale_error;
  out.mount_yaw_rad = x.mount_yaw_rad;
  out.baro_bias_m = x.baro_bias_m;
  out.gyro_bias_x_radps = x.gyro_bias_radps.x();
  out.gyro_bias_y_radps = x.gyro_bias_radps.y();
  out.gyro_bias_z_radps = x.gyro_bias_radps.z();
  out.accel_bias_x_mps2 = x.accel_bias_mps2.x();
  out.accel_bias_y_mps2 = x.accel_bias_mps2.y();
  out.accel_bias_z_mps2 = x.accel_bias_mps2.z();

  using nav::EkfSensor;
  const auto health = [&](EkfSensor sensor) -> const nav::SensorHealth& { return ekf_.health(sensor); };
  out.pos_test_ratio = health(EkfSensor::kGnssPosition).last_test_ratio;
  out.vel_test_ratio = health(EkfSensor::kGnssVelocity).last_test_ratio;
  out.odo_test_ratio = std::max(health(EkfSensor::kOdometer).last_test_ratio,
                                health(EkfSensor::kNonHolonomic).last_test_ratio);
  out.hgt_test_ratio = health(EkfSensor::kBaro).last_test_ratio;
  out.mag_test_ratio = health(EkfSensor::kMagHeading).last_test_ratio;
  out.filter_resets = 0;
  for (std::size_t i = 0; i < nav::kEkfSensorCount; ++i)
    out.filter_resets += ekf_.health(static_cast<EkfSensor>(i)).resets;
  out.gnss_rejects = health(EkfSensor::kGnssPosition).rejected + health(EkfSensor::kGnssVelocity).rejected;
  out.odo_rejects = health(EkfSensor::kOdometer).rejected + health(EkfSensor::kNonHolonomic).rejected +
                    health(EkfSensor::kOdometryYawRate).rejected;
  out.baro_rejects = health(EkfSensor::kBaro).rejected;
  out.mag_rejects = health(EkfSensor::kMagHeading).rejected;
  const std::uint32_t flags = ekf_.flags();
  out.imu_clipped = (flags & nav::flag_bit(nav::EkfFlag::kImuClipped)) != 0U;
  const bool fault = (flags & nav::kEkfNumericalFaults) != 0U;
  const bool imu_ok =
      (inputs_.timed_out() & kSensorImu) == 0 && (flags & nav::flag_bit(nav::EkfFlag::kBadImu)) == 0U;
  out.valid = 0;
  if (imu_ok && !fault) {
    out.valid |= kAttitudeValid | kHeadingValid | kVelocityValid | kAltitudeValid;
    if ((flags & nav::flag_bit(nav::EkfFlag::kPositionInvalid)) == 0U) out.valid |= kPositionValid;
  }
  if (s(kGyroBias + 2) < 0.5 * config_.ekf.initial.gyro_bias_radps) out.valid |= kCalibrationValid;
  if (std::max(s(kAtt), s(kAtt + 1)) < kAlignedTiltSigmaRad) out.valid |= kAlignmentConverged;
  if (fault) out.valid |= kNumericalFault;
  out.mode = inputs_.filter_mode(t_s, imu_ok && !fault, moved_);
  finish_validity(out, config_.common.validity);
}

}  // namespace navgw::gw
