#pragma once
// Planar Kalman filter for a car's ESC sensor cluster: one yaw-rate gyro about vehicle z and the wheel
// odometer, aided by GNSS, differential odometry, the standstill and (optionally) a magnetic heading.
// It is the reduced counterpart of ekf.hpp for vehicles without a six-axis IMU: the 2-D dead-reckoning
// mechanization of Groves (2013) §6.3.1 / §16.2 (heading from the gyro, position from the odometer speed
// along it) with its error sources as states.
//
// State (7, offsets in namespace planar_ekf):
//   N, E  [0, 1]  position of the vehicle reference point, NED metres through the curvilinear mapping of
//                 ekf.hpp (dN = (R_N + h) dL, dE = (R_E + h) cos L dlambda)
//   psi   [2]     heading (rad), vehicle x axis from north
//   b     [3]     yaw-rate bias (rad/s) and
//   k     [5]     yaw-rate scale-factor error of the gyro output w: omega_ib_z = (1 + k) (w - b)
//   s     [4]     odometer scale-factor error: true speed = (1 + s) * odometer speed (tyre radius)
//   d     [6]     left/right rear-wheel scale mismatch over the track (rad/m): the differential-odometry
//                 yaw rate errs by d * speed (nav-notes; odometry_gyro_bias.hpp)
// Every state is additive, so the closed-loop error-state filter and the total-state EKF coincide: the
// estimate is corrected after each update epoch and the linearisation stays about it.
//
// Mechanization over an interval dt with the gyro output w (about vehicle z, down, w.r.t. inertial space)
// and the odometer speed v held constant (the navigator calls predict() at every measurement time):
//   dpsi/dt = (1 + k) (w - b) + Omega_ie sin L + v_E tan L / (R_E + h)
//     (the body's rate w.r.t. the local-navigation frame, omega_nb_z = omega_ib_z - (omega_in_n)_z for a
//      level vehicle, Groves (2013) eqs. 2.123, 5.44; the tilt factor 1 / (cos roll cos pitch) is < 0.3 %
//      on roads and goes into k),
//   dN/dt = (1 + s) v cos(psi),  dE/dt = (1 + s) v sin(psi)   with the mid-interval heading (eq. 6.18).
// The along-track projection cos(pitch) of a constant grade is absorbed by s.
// The covariance propagates with Phi = I + F dt and Q dt from the yaw-rate noise density, the odometer
// speed noise and random walks of b, s, k and d (Groves (2013) §3.2.3, §14.2.6).
//
// Measurements (each a gated Joseph-form epoch, kalman.hpp):
//   GNSS position of the antenna (lever arm l in the vehicle frame, measurement `delay_s` old):
//     r_ant(t - delay) = r + C(psi) l - v_n delay      (velocity-based time alignment)
//   GNSS velocity (north, east) of the antenna: (1 + s) v [cos psi, sin psi] (lever-arm rotation term
//     neglected: omega * |l| is < 0.05 m/s at road yaw rates)
//   differential-odometry yaw rate (rear axle): omega_odo = omega_eb_z / (1 + s) + d v (the wheels' common
//     radius error scales it like the speed), omega_eb_z = (1 + k) (w - b) + Omega_ie sin L, so that the
//     bias stays observable without GNSS
//   zero angular rate at rest: (1 + k) (w - b) + Omega_ie sin L = 0
//   heading (magnetometer, or any external heading): psi
// Pure and deterministic; predict and every update are noexcept and allocation-free.
#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "navgw/nav/imu_grades.hpp"
#include "navgw/nav/kalman.hpp"
#include "navgw/nav/sample_interval.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

namespace planar_ekf {
inline constexpr int kNorth = 0;
inline constexpr int kEast = 1;
inline constexpr int kHeading = 2;
inline constexpr int kYawRateBias = 3;
inline constexpr int kOdoScale = 4;
inline constexpr int kYawRateScale = 5;
inline constexpr int kDiffOdometry = 6;
inline constexpr int kStateCount = 7;
}  // namespace planar_ekf

using PlanarEkfVector = kalman::Vector<planar_ekf::kStateCount>;
using PlanarEkfMatrix = kalman::Matrix<planar_ekf::kStateCount>;
using PlanarEkfRow = kalman::Row<planar_ekf::kStateCount>;

struct PlanarEkfState {
  double t_s = 0.0;
  Geodetic pos;              // vehicle reference point; h is carried, not estimated
  double heading_rad = 0.0;  // (-pi, pi]
  double yaw_rate_bias_radps = 0.0;
  double odo_scale_error = 0.0;
  double yaw_rate_scale_error = 0.0;
  double diff_odometry_radpm = 0.0;
};

// Continuous-time noise densities (1 sigma per sqrt(s)) and random walks.
struct PlanarEkfProcessNoise {
  double yaw_rate_noise_radps_per_rts = 1.0e-3;  // white noise of the gyro output (ARW), incl. quantization
  double speed_noise_mps_per_rts = 0.02;         // white noise of the odometer speed, integrated to position
  double yaw_rate_bias_rw_radps_per_rts = 2.0e-5;
  double odo_scale_rw_per_rts = 1.0e-5;
  double yaw_rate_scale_rw_per_rts = 1.0e-5;
  double diff_odometry_rw_radpm_per_rts = 1.0e-6;
};

struct PlanarEkfInitialSigma {
  double position_m = 10.0;
  double heading_rad = 0.1;
  double yaw_rate_bias_radps = 0.015;  // ~0.9 deg/s: an ESC cluster's offset is not small
  double odo_scale = 0.03;
  double yaw_rate_scale = 0.02;
  double diff_odometry_radpm = 0.002;  // 0.3 % mismatch on a 1.6 m track
};

// The yaw-rate terms from an IMU grade's z gyro (imu_grades.hpp): the white noise from its noise density,
// the bias random walk with the power spectral density 2 sigma^2 / tau + q_rw^2 of its Gauss-Markov
// instability (the short-term growth, as ekf.hpp models the bias error; Groves (2013) §14.2.6); the other
// terms keep their defaults.
[[nodiscard]] PlanarEkfProcessNoise planar_process_noise_from_imu(const ImuSensorConfig& imu) noexcept;
// Initial yaw-rate bias and scale-factor sigmas from the grade's turn-on bias and scale-factor sigmas.
[[nodiscard]] PlanarEkfInitialSigma planar_initial_sigma_from_imu(const ImuSensorConfig& imu) noexcept;

struct PlanarEkfMeasurementNoise {
  // Differential-odometry yaw rate: wheel-speed quantization over the track and the gyro's own noise at the
  // same instant, 1 sigma per sample.
  double odometry_yaw_rate_radps = 0.01;
  double zero_rate_radps = 0.005;  // gyro noise per sample at rest
  double heading_rad = 0.05;       // magnetic heading
};

enum class PlanarSensor : std::uint8_t {
  kGnssPosition,
  kGnssVelocity,
  kOdometryYawRate,
  kZeroRate,
  kHeading,
};
inline constexpr std::size_t kPlanarSensorCount = 5;
constexpr std::size_t sensor_index(PlanarSensor s) noexcept {
  return static_cast<std::size_t>(s);
}

struct PlanarEkfConfig {
  PlanarEkfProcessNoise process;
  PlanarEkfInitialSigma initial;
  PlanarEkfMeasurementNoise noise;
  std::array<SensorGate, kPlanarSensorCount> gates{
      SensorGate{5.0, 10},  // GNSS position: reset after 10 rejected epochs
      SensorGate{5.0, 0},   // GNSS velocity
      SensorGate{5.0, 0},   // differential odometry: a slipping wheel is rejected, never a reset
      SensorGate{5.0, 0},   // zero rate
      SensorGate{3.0, 0},   // heading (magnetometer)
  };
  Eigen::Vector2d gnss_lever_arm_v_m = Eigen::Vector2d::Zero();  // antenna w.r.t. the reference point (x, y)
  double min_speed_for_gnss_velocity_mps = 1.0;  // below it a GNSS course carries no heading information
  PlanarEkfVector sigma_floor = default_sigma_floor();
  PlanarEkfVector sigma_ceiling = default_sigma_ceiling();
  double max_horizontal_sigma_m = 50.0;  // position invalid beyond this 1-sigma horizontal radius

  [[nodiscard]] static PlanarEkfVector default_sigma_floor() noexcept;
  [[nodiscard]] static PlanarEkfVector default_sigma_ceiling() noexcept;
};

enum class PlanarEkfFlag : std::uint32_t {
  kNotInitialised = 1U << 0,
  kNonFiniteState = 1U << 1,
  kNonPositiveVariance = 1U << 2,
  kCovarianceCeiling = 1U << 3,
  kPositionInvalid = 1U << 4,
  kTimeNotIncreasing = 1U << 5,  // the last predict() went back in time and was ignored
};
constexpr std::uint32_t flag_bit(PlanarEkfFlag f) noexcept {
  return static_cast<std::uint32_t>(f);
}
inline constexpr std::uint32_t kPlanarEkfNumericalFaults =
    flag_bit(PlanarEkfFlag::kNonFiniteState) | flag_bit(PlanarEkfFlag::kNonPositiveVariance);

struct PlanarEkfInitialState {
  PlanarEkfState state;
  double sigma_position_m = 10.0;  // overrides PlanarEkfInitialSigma::position_m
  double sigma_heading_rad = 0.1;  // overrides PlanarEkfInitialSigma::heading_rad
};

// Measurement models: the predicted measurement and its Jacobian w.r.t. the state (J = dh/dx); tests check
// them against finite differences.
struct PlanarInputs {
  double yaw_rate_radps = 0.0;  // gyro output about vehicle z (down), w.r.t. inertial space
  double speed_mps = 0.0;       // odometer speed of the reference point (signed)
};
[[nodiscard]] Eigen::Vector2d planar_gnss_position_model(
    const PlanarEkfState& x, const PlanarInputs& u, const Eigen::Vector2d& lever_arm_v_m, double delay_s,
    Eigen::Matrix<double, 2, planar_ekf::kStateCount>* J) noexcept;
[[nodiscard]] Eigen::Vector2d planar_gnss_velocity_model(
    const PlanarEkfState& x, const PlanarInputs& u,
    Eigen::Matrix<double, 2, planar_ekf::kStateCount>* J) noexcept;
// omega_eb_z, or the differential-odometry rate omega_eb_z / (1 + s) + d v when with_diff_odometry.
[[nodiscard]] double planar_yaw_rate_model(const PlanarEkfState& x, const PlanarInputs& u,
                                           bool with_diff_odometry, PlanarEkfRow* J) noexcept;

class PlanarEkf {
 public:
  explicit PlanarEkf(const PlanarEkfConfig& config) noexcept;

  void initialize(const PlanarEkfInitialState& initial) noexcept;
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }

  // The latest inputs, held until the next call; they drive predict().
  void set_yaw_rate(double yaw_rate_radps) noexcept { u_.yaw_rate_radps = yaw_rate_radps; }
  void set_speed(double speed_mps) noexcept { u_.speed_mps = speed_mps; }
  // The height is carried, not estimated (baro or GNSS height from the navigator).
  void set_height(double h_m) noexcept { x_.pos.h_m = h_m; }
  // Propagates state and covariance to t_s with the held inputs; a time that does not increase is ignored
  // (and flagged). Call it at every measurement time before the update.
  void predict(double t_s) noexcept;
  // A gap of gap_s in the inputs (sample_interval.hpp) ending at t_s: nothing is integrated over it; the
  // state is held and moves to t_s (if later than its time), the position and heading variances take the
  // gap's growth (gap_growth() at the held speed) and the sensor errors their random walks over gap_s.
  void bridge_gap(double t_s, double gap_s) noexcept;

  // GNSS antenna position, its per-axis horizontal 1 sigma, and its age at the current time.
  UpdateResult update_gnss_position(const Geodetic& antenna, double sigma_m, double delay_s) noexcept;
  // GNSS north/east velocity; skipped (nothing fused) below min_speed_for_gnss_velocity_mps.
  UpdateResult update_gnss_velocity(const Eigen::Vector2d& v_ne_mps, double sigma_mps) noexcept;
  UpdateResult update_odometry_yaw_rate(double yaw_rate_radps) noexcept;
  UpdateResult update_zero_rate() noexcept;
  UpdateResult update_heading(double heading_rad) noexcept;

  [[nodiscard]] const PlanarEkfState& state() const noexcept { return x_; }
  [[nodiscard]] const PlanarEkfMatrix& covariance() const noexcept { return P_; }
  [[nodiscard]] PlanarEkfVector sigmas() const noexcept { return P_.diagonal().cwiseMax(0.0).cwiseSqrt(); }
  [[nodiscard]] double horizontal_sigma_m() const noexcept;
  [[nodiscard]] const PlanarInputs& inputs() const noexcept { return u_; }
  // The bias- and scale-corrected yaw rate w.r.t. the Earth, omega_eb_z (rad/s).
  [[nodiscard]] double yaw_rate_radps() const noexcept;
  [[nodiscard]] const SensorHealth& health(PlanarSensor s) const noexcept { return health_[sensor_index(s)]; }
  [[nodiscard]] std::uint32_t flags() const noexcept;
  [[nodiscard]] bool has(PlanarEkfFlag f) const noexcept { return (flags() & flag_bit(f)) != 0U; }
  [[nodiscard]] const PlanarEkfConfig& config() const noexcept { return config_; }

 private:
  template <int M>
  UpdateResult fuse(PlanarSensor sensor, const kalman::Vector<M>& innovation,
                    const Eigen::Matrix<double, M, planar_ekf::kStateCount>& H,
                    const kalman::Vector<M>& variance, int reset_first) noexcept;
  // The random walks of the sensor-error states over dt.
  void add_sensor_error_noise(double dt) noexcept;

  PlanarEkfConfig config_;
  PlanarEkfState x_;
  PlanarEkfMatrix P_ = PlanarEkfMatrix::Identity();
  PlanarEkfVector dx_ = PlanarEkfVector::Zero();
  PlanarInputs u_;
  std::array<SensorHealth, kPlanarSensorCount> health_{};
  bool initialized_ = false;
  bool time_not_increasing_ = false;
  bool non_positive_variance_ = false;
  bool ceiling_hit_ = false;
};

}  // namespace navgw::nav
