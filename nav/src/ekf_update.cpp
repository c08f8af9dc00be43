// EKF initialisation, gated Joseph-form measurement updates, feedback, covariance conditioning and
// integrity flags.
#include <algorithm>
#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"

namespace navgw::nav {

using namespace ekf;

Ekf::Ekf(const EkfConfig& config) noexcept : config_(config), ins_(NavState{}) {
  context_.mount_roll_rad = config.mount_roll_rad;
  context_.imu_lever_arm_v_m = config.imu_lever_arm_v_m;
  context_.gnss_lever_arm_b_m = config.gnss_lever_arm_b_m;
}

void Ekf::initialize(const EkfInitialState& initial) noexcept {
  x_.nav = initial.nav;
  x_.gyro_bias_radps = initial.gyro_bias_radps;
  x_.accel_bias_mps2 = initial.accel_bias_mps2;
  x_.odo_scale_error = initial.odo_scale_error;
  x_.mount_pitch_rad = initial.mount_pitch_rad;
  x_.mount_yaw_rad = initial.mount_yaw_rad;
  x_.baro_bias_m = initial.baro_bias_m;
  const EkfInitialSigma& s = config_.initial;
  EkfVector sigma;
  sigma.segment<3>(kPos).setConstant(s.position_m);
  if (initial.sigma_height_m > 0.0) sigma(kPos + 2) = initial.sigma_height_m;
  if (initial.sigma_horizontal_m > 0.0) sigma.segment<2>(kPos).setConstant(initial.sigma_horizontal_m);
  sigma.segment<3>(kVel).setConstant(s.velocity_mps);
  // dpsi is resolved in NED: its north and east components tilt the body, the down component is heading.
  sigma.segment<3>(kAtt) = Vec3(initial.sigma_level_rad, initial.sigma_level_rad, initial.sigma_heading_rad);
  sigma.segment<3>(kGyroBias).setConstant(s.gyro_bias_radps);
  sigma.segment<3>(kAccelBias).setConstant(s.accel_bias_mps2);
  sigma(kOdoScale) = s.odo_scale;
  sigma(kMountPitch) = sigma(kMountYaw) = s.mount_rad;
  sigma(kBaroBias) = s.baro_bias_m;
  P_ = sigma.cwiseAbs2().asDiagonal();
  if (initial.level_from_specific_force) correlate_level_with_accel_bias(initial.sigma_level_rad);
  if (initial.baro_bias_from_height) correlate_baro_bias_with_height();
  dx_.setZero();
  gyro_noise_corr_.setZero();
  pending_ = PendingPropagation{};
  f_reference_b_mps2_ = -(x_.nav.C_b_n.transpose() * gravity_n(x_.nav.pos));
  ins_ = PrecisionNedIns(x_.nav);
  x_.nav = ins_.state();  // the mechanization's orthonormal attitude
  ins_stale_ = false;
  health_ = {};
  bad_imu_ = non_positive_variance_ = ceiling_hit_ = false;
  clipped_imu_increments_ = 0;
  clipped_at_s_ = -std::numeric_limits<double>::infinity();
  absolute_heading_t_s_ = -std::numeric_limits<double>::infinity();
  initialized_ = true;
  condition_covariance();
}

// Levelling at rest (Groves (2013) §5.6.2) finds the attitude that turns the bias-corrected mean specific
// force f~ - b^ = f - dba into (0, 0, -g) in NED. With C^_b_n = (I + [dpsi x]) C_b_n (ekf.hpp) the
// horizontal components of (I + [dpsi x]) (C_b_n f - C_b_n dba) = (0, 0, -g) + dpsi x (0, 0, -g) - C_b_n dba
// vanish when
//   dpsi_N = (C_b_n dba)_E / g,   dpsi_E = -(C_b_n dba)_N / g,   i.e. dpsi_NE = A dba,
// so the level error is a linear function of the accelerometer bias error plus the noise of the mean. An
// independent prior for both would let the filter believe that an observation of the apparent tilt
// (dpsi_NE - A dba, all that ZUPT and levelling see at rest) halves each variance, where truly neither
// changes: NEES above the chi-square band for roll, pitch and the horizontal biases until manoeuvres
// separate them. The prior is therefore P_psi = A P_ba A^T + sigma_n^2 I, P_psi,ba = A P_ba, with sigma_n^2
// the part of sigma_level^2 that the bias does not explain.
void Ekf::correlate_level_with_accel_bias(double sigma_level_rad) noexcept {
  const Vec3 g_n = gravity_n(x_.nav.pos);
  const double g = std::max(g_n.norm(), 1.0);
  Eigen::Matrix<double, 2, 3> A;
  A.row(0) = x_.nav.C_b_n.row(1) / g;
  A.row(1) = -x_.nav.C_b_n.row(0) / g;
  const Mat3 P_ba = P_.block<3, 3>(kAccelBias, kAccelBias);
  const Eigen::Matrix<double, 2, 3> P_psi_ba = A * P_ba;
  const Eigen::Matrix2d P_bias_part = P_psi_ba * A.transpose();
  const double noise_var = std::max(sigma_level_rad * sigma_level_rad - P_bias_part.trace() / 2.0, 0.0);
  P_.block<2, 2>(kAtt, kAtt) = P_bias_part + noise_var * Eigen::Matrix2d::Identity();
  P_.block<2, 3>(kAtt, kAccelBias) = P_psi_ba;
  P_.block<3, 2>(kAccelBias, kAtt) = P_psi_ba.transpose();
}

// A baro bias calibrated at the initial height, b^ = z - h^ with the reading z = h + b + n (baro_model),
// has the error db = b^ - b = -(h^ - h) + n = dr_D + n (dr_D = -(h^ - h), ekf.hpp): the height's error
// plus the reading's noise. With independent priors the baro readings, which observe dr_D - db = -n,
// would merge the two priors as if they were two independent estimates of one error: the height would
// seem known to (1 / sigma_h^2 + 1 / sigma_b^2)^(-1/2), better than its source, and later height
// measurements (GNSS) would be weighed against that phantom information. So P_bb = P_DD + sigma_n^2 and
// the bias inherits the height's row, with sigma_n the baro measurement noise.
void Ekf::correlate_baro_bias_with_height() noexcept {
  const double var_n = config_.noise.baro_height_m * config_.noise.baro_height_m;
  P_.row(kBaroBias) = P_.row(kPos + 2);
  P_.col(kBaroBias) = P_.col(kPos + 2);
  P_(kBaroBias, kBaroBias) = P_(kPos + 2, kPos + 2) + var_n;
}

template <int M>
UpdateResult Ekf::fuse(EkfSensor sensor, const Eigen::Matrix<double, M, 1>& innovation,
                       const EkfJacobian<M>& H, const Eigen::Matrix<double, M, 1>& variance, int reset_state,
                       const Eigen::Matrix<double, kStateCount, M>* noise_corr) noexcept {
  if (!initialized_) return {};
  propagate_pending();
  static const EkfVector kHeadingConsidered = [] {
    EkfVector m = EkfVector::Ones();
    m(kAtt + 2) = 0.0;
    return m;
  }();
  // The measurements a rotation of the whole solution about the vertical leaves unchanged.
  const bool yaw_invariant = sensor == EkfSensor::kOdometer || sensor == EkfSensor::kNonHolonomic ||
                             sensor == EkfSensor::kZeroVelocity || sensor == EkfSensor::kOdometryYawRate ||
                             sensor == EkfSensor::kBaro;
  const EkfVector* mask = yaw_invariant && !heading_aided() ? &kHeadingConsidered : nullptr;
  const UpdateResult result = kalman::fuse<kStateCount, M, 3>(
      P_, dx_, health_[sensor_index(sensor)], config_.gates[sensor_index(sensor)], innovation, H, variance,
      reset_state, noise_corr, &gyro_noise_corr_, mask);
  const bool absolute = sensor == EkfSensor::kGnssPosition || sensor == EkfSensor::kGnssVelocity ||
                        sensor == EkfSensor::kMagHeading;
  if (absolute && result.fused > 0) absolute_heading_t_s_ = imu_t_s_;
  apply_feedback();
  return result;
}

void Ekf::apply_feedback() noexcept {
  if (dx_.isZero(0.0)) return;
  x_ = correct(x_, dx_);
  dx_.setZero();
  ins_stale_ = true;
  condition_covariance();
}

void Ekf::condition_covariance() noexcept {
  kalman::condition<kStateCount>(P_, config_.sigma_floor, config_.sigma_ceiling, non_positive_variance_,
                                 ceiling_hit_);
}

bool Ekf::heading_aided() const noexcept {
  return imu_t_s_ - absolute_heading_t_s_ <= kAbsoluteHeadingHoldS;
}

double Ekf::horizontal_sigma_m() const noexcept {
  return std::sqrt(std::max(P_(kPos, kPos) + P_(kPos + 1, kPos + 1), 0.0));
}

std::uint32_t Ekf::flags() const noexcept {
  std::uint32_t f = 0;
  if (!initialized_) return flag_bit(EkfFlag::kNotInitialised);
  const bool finite = P_.allFinite() && x_.nav.v_eb_n_mps.allFinite() && x_.nav.C_b_n.allFinite() &&
                      std::isfinite(x_.nav.pos.lat_rad) && std::isfinite(x_.nav.pos.lon_rad) &&
                      std::isfinite(x_.nav.pos.h_m) && x_.gyro_bias_radps.allFinite() &&
                      x_.accel_bias_mps2.allFinite() && std::isfinite(x_.odo_scale_error) &&
                      std::isfinite(x_.mount_pitch_rad) && std::isfinite(x_.mount_yaw_rad) &&
                      std::isfinite(x_.baro_bias_m);
  if (!finite) f |= flag_bit(EkfFlag::kNonFiniteState);
  if (non_positive_variance_) f |= flag_bit(EkfFlag::kNonPositiveVariance);
  if (ceiling_hit_) f |= flag_bit(EkfFlag::kCovarianceCeiling);
  if (!(horizontal_sigma_m() <= config_.max_horizontal_sigma_m)) f |= flag_bit(EkfFlag::kPositionInvalid);
  if (bad_imu_) f |= flag_bit(EkfFlag::kBadImu);
  if (imu_t_s_ - clipped_at_s_ < config_.imu_range.flag_hold_s) f |= flag_bit(EkfFlag::kImuClipped);
  return f;
}

// ---- Measurement epochs
// ------------------------------------------------------------------------------------

UpdateResult Ekf::update_odometer(double speed_mps, bool use_speed) noexcept {
  EkfJacobian<3> H;
  UpdateResult total;
  if (imu_t_s_ - clipped_at_s_ < config_.imu_range.constraint_holdoff_s) return total;
  if (use_speed && std::isfinite(speed_mps)) {
    const Vec3 h = odometer_nhc_model(x_, context_, &H);
    const double sigma =
        std::hypot(config_.noise.odometer_speed_mps, config_.noise.odometer_speed_rel * speed_mps);
    total = fuse<1>(EkfSensor::kOdometer, Eigen::Matrix<double, 1, 1>(speed_mps - h.x()), H.topRows<1>(),
                    Eigen::Matrix<double, 1, 1>(sigma * sigma), -1);
  }
  // The constraints with the state after the speed update's feedback.
  const Vec3 h = odometer_nhc_model(x_, context_, &H);
  const double sy = config_.noise.nhc_lateral_mps, sz = config_.noise.nhc_vertical_mps;
  const UpdateResult nhc = fuse<2>(EkfSensor::kNonHolonomic, Eigen::Vector2d(-h.y(), -h.z()),
                                   H.bottomRows<2>(), Eigen::Vector2d(sy * sy, sz * sz), -1);
  total.fused = static_cast<std::uint8_t>(total.fused + nhc.fused);
  total.rejected = static_cast<std::uint8_t>(total.rejected + nhc.rejected);
  return total;
}

UpdateResult Ekf::update_zero_velocity() noexcept {
  EkfJacobian<3> H;
  const Vec3 h = zero_velocity_model(x_, &H);
  const double s2 = config_.noise.zero_velocity_mps * config_.noise.zero_velocity_mps;
  return fuse<3>(EkfSensor::kZeroVelocity, Vec3(-h), H, Vec3::Constant(s2), -1);
}

namespace {
constexpr double kGyrocompassingBiasRadps = 0.01 * wgs84::kEarthRate_radps;
}  // namespace

UpdateResult Ekf::update_zero_rate(const Vec3& sample_sigma_radps) noexcept {
  EkfJacobian<3> H;
  const Vec3 h = zero_rate_model(x_, context_, &H);
  // The heading's share of the Earth rate's projection C_n_b omega_ie is gyrocompassing: omega_ie cos L, 5e-5
  // rad/s per rad of heading at 48 deg, against which a gyro bias b reads as b / (omega_ie cos L) rad of
  // heading. Below a bias wander of 1 % of the Earth rate (0.15 deg/h: tactical and navigation grades) that
  // is a heading of better than ~0.6 deg and the update uses it; a MEMS unit's bias (2-10 deg/h) would make
  // it tens of degrees, and a filter reading the heading from it while unaided takes the horizontal biases
  // for heading. The update then still corrects the heading through the bias it measures (the heading error
  // that bias built since the last stop).
  if (!heading_aided() && !(config_.process.gyro_bias_sigma_radps < kGyrocompassingBiasRadps))
    H.col(kAtt + 2).setZero();
  Vec3 variance;
  for (int i = 0; i < 3; ++i) {
    const double floor = config_.noise.zero_rate_radps;
    const double sigma =
        std::isfinite(sample_sigma_radps(i)) ? std::max(std::abs(sample_sigma_radps(i)), floor) : floor;
    variance(i) = sigma * sigma;
  }
  // The ZARU's noise is (minus) the white noise of the gyro output that the last prediction integrated into
  // the attitude: the update must not count that sample twice (predict() keeps the correlation, and each
  // scalar update, these three included, carries it forward for the components still to come). The shared
  // part cannot exceed the variance used: with R below the gyro's white-noise variance ARW^2 / dt (a
  // configuration that contradicts the process noise) all of R is taken as gyro noise, scaling the
  // correlation by the least R / (ARW^2 / dt), which keeps the joint covariance of error and noise positive.
  propagate_pending();  // the correlation and ARW^2 / dt are set there
  const double least = variance.minCoeff();
  if (least < gyro_noise_var_radps2_) gyro_noise_corr_ *= least / gyro_noise_var_radps2_;
  return fuse<3>(EkfSensor::kZeroRate, Vec3(-h), H, variance, -1, &gyro_noise_corr_);
}

UpdateResult Ekf::update_baro(double height_m) noexcept {
  EkfJacobian<1> H;
  const double h = baro_model(x_, &H);
  const double s = config_.noise.baro_height_m;
  return fuse<1>(EkfSensor::kBaro, Eigen::Matrix<double, 1, 1>(height_m - h), H,
                 Eigen::Matrix<double, 1, 1>(s * s), kBaroBias);
}

UpdateResult Ekf::update_mag_heading(double true_heading_rad) noexcept {
  EkfJacobian<1> H;
  const double h = heading_model(x_, &H);
  const double s = config_.noise.mag_heading_rad;
  return fuse<1>(EkfSensor::kMagHeading, Eigen::Matrix<double, 1, 1>(wrap_pi(true_heading_rad - h)), H,
                 Eigen::Matrix<double, 1, 1>(s * s), -1);
}

UpdateResult Ekf::update_gnss_position(const Geodetic& antenna, const Vec3& sigma_ned_m) noexcept {
  EkfJacobian<3> H;
  const Vec3 h = gnss_position_model(x_, context_, x_.nav.pos, &H);
  const Vec3 z = curvilinear_ned(antenna, x_.nav.pos);
  return fuse<3>(EkfSensor::kGnssPosition, Vec3(z - h), H, Vec3(sigma_ned_m.cwiseAbs2()), kPos);
}

UpdateResult Ekf::update_gnss_velocity(const Vec3& v_antenna_n_mps, const Vec3& sigma_ned_mps) noexcept {
  EkfJacobian<3> H;
  const Vec3 h = gnss_velocity_model(x_, context_, &H);
  return fuse<3>(EkfSensor::kGnssVelocity, Vec3(v_antenna_n_mps - h), H, Vec3(sigma_ned_mps.cwiseAbs2()),
                 kVel);
}

UpdateResult Ekf::update_odometry_yaw_rate(double yaw_rate_radps) noexcept {
  EkfJacobian<1> H;
  const double h = odometry_yaw_rate_model(x_, context_, &H);
  const double s = config_.noise.odometry_yaw_rate_radps;
  return fuse<1>(EkfSensor::kOdometryYawRate, Eigen::Matrix<double, 1, 1>(yaw_rate_radps - h), H,
                 Eigen::Matrix<double, 1, 1>(s * s), -1);
}

}  // namespace navgw::nav
