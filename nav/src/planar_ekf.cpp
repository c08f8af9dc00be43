// The planar ESC-cluster Kalman filter (planar_ekf.hpp): mechanization, covariance propagation,
// measurement models and gated updates.
#include "navgw/nav/planar_ekf.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

using namespace planar_ekf;

namespace {

using Jacobian2 = Eigen::Matrix<double, 2, kStateCount>;

// Earth rate about the local vertical seen by a level yaw gyro, Omega_ie sin L: omega_ie_n's down
// component is -Omega_ie sin L (Groves (2013) eq. 2.123), so omega_eb_z = omega_ib_z + Omega_ie sin L.
double earth_rate_z(const PlanarEkfState& x) noexcept {
  return wgs84::kEarthRate_radps * std::sin(x.pos.lat_rad);
}

double gyro_rate_ib_z(const PlanarEkfState& x, const PlanarInputs& u) noexcept {
  return (1.0 + x.yaw_rate_scale_error) * (u.yaw_rate_radps - x.yaw_rate_bias_radps);
}

}  // namespace

PlanarEkfProcessNoise planar_process_noise_from_imu(const ImuSensorConfig& imu) noexcept {
  PlanarEkfProcessNoise n;
  const InertialTriadErrors& g = imu.gyro;
  n.yaw_rate_noise_radps_per_rts = g.noise_density;
  const double gm_psd =
      g.bias_correlation_time_s > 0.0
          ? 2.0 * g.bias_instability_sigma * g.bias_instability_sigma / g.bias_correlation_time_s
          : 0.0;
  n.yaw_rate_bias_rw_radps_per_rts = std::sqrt(gm_psd + g.bias_random_walk * g.bias_random_walk);
  return n;
}

PlanarEkfInitialSigma planar_initial_sigma_from_imu(const ImuSensorConfig& imu) noexcept {
  PlanarEkfInitialSigma s;
  s.yaw_rate_bias_radps = std::hypot(imu.gyro.turn_on_bias_sigma, imu.gyro.bias_instability_sigma);
  s.yaw_rate_scale = std::max(imu.gyro.scale_factor_sigma, 1e-4);
  return s;
}

PlanarEkfVector PlanarEkfConfig::default_sigma_floor() noexcept {
  PlanarEkfVector f;
  f << 1e-3, 1e-3, 1e-5, 1e-7, 1e-6, 1e-6, 1e-8;
  return f;
}

PlanarEkfVector PlanarEkfConfig::default_sigma_ceiling() noexcept {
  PlanarEkfVector c;
  // Position 100 km, heading pi, bias 0.2 rad/s, scale factors 30 %, mismatch 0.02 rad/m (3 % on 1.6 m).
  c << 1e5, 1e5, 3.1416, 0.2, 0.3, 0.3, 0.02;
  return c;
}

Eigen::Vector2d planar_gnss_position_model(const PlanarEkfState& x, const PlanarInputs& u,
                                           const Eigen::Vector2d& l, double delay_s, Jacobian2* J) noexcept {
  const double c = std::cos(x.heading_rad), s = std::sin(x.heading_rad);
  const double v = (1.0 + x.odo_scale_error) * u.speed_mps;
  // r + C(psi) l - v_n delay, relative to the state's own position (r = 0).
  const Eigen::Vector2d h(c * l.x() - s * l.y() - v * c * delay_s, s * l.x() + c * l.y() - v * s * delay_s);
  if (J != nullptr) {
    J->setZero();
    (*J)(0, kNorth) = 1.0;
    (*J)(1, kEast) = 1.0;
    (*J)(0, kHeading) = -s * l.x() - c * l.y() + v * s * delay_s;
    (*J)(1, kHeading) = c * l.x() - s * l.y() - v * c * delay_s;
    (*J)(0, kOdoScale) = -u.speed_mps * c * delay_s;
    (*J)(1, kOdoScale) = -u.speed_mps * s * delay_s;
  }
  return h;
}

Eigen::Vector2d planar_gnss_velocity_model(const PlanarEkfState& x, const PlanarInputs& u,
                                           Jacobian2* J) noexcept {
  const double c = std::cos(x.heading_rad), s = std::sin(x.heading_rad);
  const double v = (1.0 + x.odo_scale_error) * u.speed_mps;
  if (J != nullptr) {
    J->setZero();
    (*J)(0, kHeading) = -v * s;
    (*J)(1, kHeading) = v * c;
    (*J)(0, kOdoScale) = u.speed_mps * c;
    (*J)(1, kOdoScale) = u.speed_mps * s;
  }
  return {v * c, v * s};
}

double planar_yaw_rate_model(const PlanarEkfState& x, const PlanarInputs& u, bool with_diff_odometry,
                             PlanarEkfRow* J) noexcept {
  const double omega_eb = gyro_rate_ib_z(x, u) + earth_rate_z(x);
  // The wheels' common radius error scales the differential rate like the speed: wheel speeds read
  // 1 / (1 + s) of the truth, so (s_L - s_R) / track reads omega / (1 + s).
  const double odo_gain = with_diff_odometry ? 1.0 / (1.0 + x.odo_scale_error) : 1.0;
  if (J != nullptr) {
    J->setZero();
    (*J)(kYawRateBias) = -(1.0 + x.yaw_rate_scale_error) * odo_gain;
    (*J)(kYawRateScale) = (u.yaw_rate_radps - x.yaw_rate_bias_radps) * odo_gain;
    if (with_diff_odometry) {
      (*J)(kOdoScale) = -omega_eb * odo_gain * odo_gain;
      (*J)(kDiffOdometry) = u.speed_mps;
    }
  }
  return omega_eb * odo_gain + (with_diff_odometry ? x.diff_odometry_radpm * u.speed_mps : 0.0);
}

PlanarEkf::PlanarEkf(const PlanarEkfConfig& config) noexcept : config_(config) {}

void PlanarEkf::initialize(const PlanarEkfInitialState& initial) noexcept {
  x_ = initial.state;
  x_.heading_rad = wrap_pi(x_.heading_rad);
  const PlanarEkfInitialSigma& s = config_.initial;
  PlanarEkfVector sigma;
  sigma << initial.sigma_position_m, initial.sigma_position_m, initial.sigma_heading_rad,
      s.yaw_rate_bias_radps, s.odo_scale, s.yaw_rate_scale, s.diff_odometry_radpm;
  P_ = sigma.cwiseAbs2().asDiagonal();
  dx_.setZero();
  health_ = {};
  time_not_increasing_ = non_positive_variance_ = ceiling_hit_ = false;
  initialized_ = true;
  kalman::condition<kStateCount>(P_, config_.sigma_floor, config_.sigma_ceiling, non_positive_variance_,
                                 ceiling_hit_);
}

void PlanarEkf::predict(double t_s) noexcept {
  if (!initialized_) return;
  const double dt = t_s - x_.t_s;
  time_not_increasing_ = dt < 0.0;
  if (!(dt > 0.0)) return;
  const double w_ib = gyro_rate_ib_z(x_, u_);
  const double one_s = 1.0 + x_.odo_scale_error;
  const double v = one_s * u_.speed_mps;
  const RadiiOfCurvature radii = radii_of_curvature(x_.pos.lat_rad);
  const double cos_lat = std::cos(x_.pos.lat_rad);
  // Transport rate about the vertical, -(omega_en_n)_z = v_E tan L / (R_E + h) (Groves (2013) eq. 5.44).
  const double transport_z =
      v * std::sin(x_.heading_rad) * std::tan(x_.pos.lat_rad) / (radii.R_E_m + x_.pos.h_m);
  const double rate = w_ib + earth_rate_z(x_) + transport_z;
  const double psi_mid = x_.heading_rad + 0.5 * rate * dt;
  const double c = std::cos(psi_mid), s = std::sin(psi_mid);
  x_.pos.lat_rad += v * c * dt / (radii.R_N_m + x_.pos.h_m);
  x_.pos.lon_rad += v * s * dt / ((radii.R_E_m + x_.pos.h_m) * cos_lat);
  x_.heading_rad = wrap_pi(x_.heading_rad + rate * dt);
  x_.t_s = t_s;

  // Phi = I + F dt: only the position and heading rows have off-diagonal terms.
  PlanarEkfMatrix Phi = PlanarEkfMatrix::Identity();
  Phi(kNorth, kHeading) = -v * s * dt;
  Phi(kNorth, kOdoScale) = u_.speed_mps * c * dt;
  Phi(kEast, kHeading) = v * c * dt;
  Phi(kEast, kOdoScale) = u_.speed_mps * s * dt;
  Phi(kHeading, kYawRateBias) = -(1.0 + x_.yaw_rate_scale_error) * dt;
  Phi(kHeading, kYawRateScale) = (u_.yaw_rate_radps - x_.yaw_rate_bias_radps) * dt;
  P_ = Phi * P_ * Phi.transpose();
  // Q dt: the yaw-rate noise on the heading, the speed noise along the track, random walks.
  const PlanarEkfProcessNoise& q = config_.process;
  const double qv = q.speed_noise_mps_per_rts * q.speed_noise_mps_per_rts * one_s * one_s * dt;
  P_(kNorth, kNorth) += qv * c * c;
  P_(kEast, kEast) += qv * s * s;
  P_(kNorth, kEast) += qv * c * s;
  P_(kEast, kNorth) += qv * c * s;
  const double qw = q.yaw_rate_noise_radps_per_rts * (1.0 + x_.yaw_rate_scale_error);
  P_(kHeading, kHeading) += qw * qw * dt;
  add_sensor_error_noise(dt);
  kalman::condition<kStateCount>(P_, config_.sigma_floor, config_.sigma_ceiling, non_positive_variance_,
                                 ceiling_hit_);
}

void PlanarEkf::add_sensor_error_noise(double dt) noexcept {
  const PlanarEkfProcessNoise& q = config_.process;
  P_(kYawRateBias, kYawRateBias) += q.yaw_rate_bias_rw_radps_per_rts * q.yaw_rate_bias_rw_radps_per_rts * dt;
  P_(kOdoScale, kOdoScale) += q.odo_scale_rw_per_rts * q.odo_scale_rw_per_rts * dt;
  P_(kYawRateScale, kYawRateScale) += q.yaw_rate_scale_rw_per_rts * q.yaw_rate_scale_rw_per_rts * dt;
  P_(kDiffOdometry, kDiffOdometry) +=
      q.diff_odometry_rw_radpm_per_rts * q.diff_odometry_rw_radpm_per_rts * dt;
}

void PlanarEkf::bridge_gap(double t_s, double gap_s) noexcept {
  if (!initialized_ || !(gap_s > 0.0)) return;
  const GapGrowth growth = gap_growth(gap_s, (1.0 + x_.odo_scale_error) * u_.speed_mps);
  P_(kNorth, kNorth) += growth.position_m * growth.position_m;
  P_(kEast, kEast) += growth.position_m * growth.position_m;
  P_(kHeading, kHeading) += growth.heading_rad * growth.heading_rad;
  add_sensor_error_noise(gap_s);
  x_.t_s = std::max(x_.t_s, t_s);
  kalman::condition<kStateCount>(P_, config_.sigma_floor, config_.sigma_ceiling, non_positive_variance_,
                                 ceiling_hit_);
}

template <int M>
UpdateResult PlanarEkf::fuse(PlanarSensor sensor, const kalman::Vector<M>& innovation,
                             const Eigen::Matrix<double, M, kStateCount>& H,
                             const kalman::Vector<M>& variance, int reset_first) noexcept {
  if (!initialized_) return {};
  const UpdateResult result =
      kalman::fuse<kStateCount, M>(P_, dx_, health_[sensor_index(sensor)],
                                   config_.gates[sensor_index(sensor)], innovation, H, variance, reset_first);
  if (!dx_.isZero(0.0)) {
    // Feedback: every state is additive; the position error moves the geodetic position.
    const RadiiOfCurvature radii = radii_of_curvature(x_.pos.lat_rad);
    x_.pos.lat_rad += dx_(kNorth) / (radii.R_N_m + x_.pos.h_m);
    x_.pos.lon_rad += dx_(kEast) / ((radii.R_E_m + x_.pos.h_m) * std::cos(x_.pos.lat_rad));
    x_.heading_rad = wrap_pi(x_.heading_rad + dx_(kHeading));
    x_.yaw_rate_bias_radps += dx_(kYawRateBias);
    x_.odo_scale_error += dx_(kOdoScale);
    x_.yaw_rate_scale_error += dx_(kYawRateScale);
    x_.diff_odometry_radpm += dx_(kDiffOdometry);
    dx_.setZero();
    kalman::condition<kStateCount>(P_, config_.sigma_floor, config_.sigma_ceiling, non_positive_variance_,
                                   ceiling_hit_);
  }
  return result;
}

UpdateResult PlanarEkf::update_gnss_position(const Geodetic& antenna, double sigma_m,
                                             double delay_s) noexcept {
  Jacobian2 H;
  const Eigen::Vector2d h = planar_gnss_position_model(x_, u_, config_.gnss_lever_arm_v_m, delay_s, &H);
  const Vec3 z = curvilinear_ned(antenna, x_.pos);
  return fuse<2>(PlanarSensor::kGnssPosition, Eigen::Vector2d(z.x() - h.x(), z.y() - h.y()), H,
                 Eigen::Vector2d::Constant(sigma_m * sigma_m), kNorth);
}

UpdateResult PlanarEkf::update_gnss_velocity(const Eigen::Vector2d& v_ne_mps, double sigma_mps) noexcept {
  if (!(std::abs(u_.speed_mps) >= config_.min_speed_for_gnss_velocity_mps)) return {};
  Jacobian2 H;
  const Eigen::Vector2d h = planar_gnss_velocity_model(x_, u_, &H);
  return fuse<2>(PlanarSensor::kGnssVelocity, Eigen::Vector2d(v_ne_mps - h), H,
                 Eigen::Vector2d::Constant(sigma_mps * sigma_mps), -1);
}

UpdateResult PlanarEkf::update_odometry_yaw_rate(double yaw_rate_radps) noexcept {
  PlanarEkfRow H;
  const double h = planar_yaw_rate_model(x_, u_, true, &H);
  const double s = config_.noise.odometry_yaw_rate_radps;
  return fuse<1>(PlanarSensor::kOdometryYawRate, kalman::Vector<1>(yaw_rate_radps - h), H,
                 kalman::Vector<1>(s * s), -1);
}

UpdateResult PlanarEkf::update_zero_rate() noexcept {
  PlanarEkfRow H;
  const double h = planar_yaw_rate_model(x_, u_, false, &H);
  const double s = config_.noise.zero_rate_radps;
  return fuse<1>(PlanarSensor::kZeroRate, kalman::Vector<1>(-h), H, kalman::Vector<1>(s * s), -1);
}

UpdateResult PlanarEkf::update_heading(double heading_rad) noexcept {
  PlanarEkfRow H = PlanarEkfRow::Zero();
  H(kHeading) = 1.0;
  const double s = config_.noise.heading_rad;
  return fuse<1>(PlanarSensor::kHeading, kalman::Vector<1>(wrap_pi(heading_rad - x_.heading_rad)), H,
                 kalman::Vector<1>(s * s), -1);
}

double PlanarEkf::horizontal_sigma_m() const noexcept {
  return std::sqrt(std::max(P_(kNorth, kNorth) + P_(kEast, kEast), 0.0));
}

double PlanarEkf::yaw_rate_radps() const noexcept {
  return gyro_rate_ib_z(x_, u_) + earth_rate_z(x_);
}

std::uint32_t PlanarEkf::flags() const noexcept {
  if (!initialized_) return flag_bit(PlanarEkfFlag::kNotInitialised);
  std::uint32_t f = 0;
  const bool finite = P_.allFinite() && std::isfinite(x_.pos.lat_rad) && std::isfinite(x_.pos.lon_rad) &&
                      std::isfinite(x_.heading_rad) && std::isfinite(x_.yaw_rate_bias_radps) &&
                      std::isfinite(x_.odo_scale_error) && std::isfinite(x_.yaw_rate_scale_error) &&
                      std::isfinite(x_.diff_odometry_radpm);
  if (!finite) f |= flag_bit(PlanarEkfFlag::kNonFiniteState);
  if (non_positive_variance_) f |= flag_bit(PlanarEkfFlag::kNonPositiveVariance);
  if (ceiling_hit_) f |= flag_bit(PlanarEkfFlag::kCovarianceCeiling);
  if (!(horizontal_sigma_m() <= config_.max_horizontal_sigma_m))
    f |= flag_bit(PlanarEkfFlag::kPositionInvalid);
  if (time_not_increasing_) f |= flag_bit(PlanarEkfFlag::kTimeNotIncreasing);
  return f;
}

}  // namespace navgw::nav
