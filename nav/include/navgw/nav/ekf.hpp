#pragma once
// Error-state extended Kalman filter (EKF) for a land vehicle: the precision NED strapdown mechanization
// (ins.hpp) aided by odometer speed, non-holonomic constraints, zero-velocity / zero-angular-rate updates,
// barometric height, magnetic heading, GNSS position and velocity, and the differential-odometry yaw rate.
// Closed loop (Groves (2013) §14.1.4): after every update epoch the estimated errors are fed back into the
// total state and the error state returns to zero, so the linearisation stays about the best estimate.
//
// Error state (19 states, offsets in namespace ekf below). Every state is "estimate minus truth",
// dx = x^ - x, and the feedback subtracts it (correct()):
//   dr   [0..2]   IMU position error in NED metres, defined through the curvilinear errors
//                 dr = [(R_N + h) dL, (R_E + h) cos L dlambda, -dh] (Groves (2013) eq. 2.119 linearised)
//   dv   [3..5]   NED velocity error v^ - v (m/s)
//   dpsi [6..8]   attitude error in Groves' convention (§5.6.1, §14.2.1): C^_b_n = (I + [dpsi x]) C_b_n,
//                 resolved in NED (rad); "psi-angle" small-angle error of the body-to-NED matrix
//   dbg  [9..11]  gyro bias error (rad/s), IMU body frame
//   dba  [12..14] accelerometer bias error (m/s^2), IMU body frame
//   ds   [15]     odometer scale-factor error: true speed = (1 + s) * odometer speed
//   dmu  [16, 17] IMU-to-vehicle mounting pitch and yaw (rad); the mounting roll is fixed (configured),
//                 being unobservable from the vehicle-frame velocity constraints
//   dbb  [18]     barometer bias (m): baro height = h + b
//
// Process model: F of Groves (2013) §14.2.4 (local-navigation-frame error equations, eqs. 14.63-14.70 in
// the book's curvilinear form) rewritten for the NED-metre position error; the biases are first-order
// Gauss-Markov processes (Groves §14.2.6) or random walks; the odometer scale, mounting angles and baro
// bias are random walks. Phi = I + F dt (Groves §3.2.3) applied in second-order exact form
// P+ = Phi P Phi^T + Q dt, with F's block sparsity exploited (ekf_predict.cpp). Q also carries the IMU
// errors without states (scale factors, cross-coupling, g-sensitivity) as attitude and velocity noise that
// grows with the manoeuvre (unestimated_imu_noise).
//
// Measurement updates are sequences of scalar updates (all measurement noises here are uncorrelated
// between components), each in the Joseph form P+ = (I - K H) P (I - K H)^T + K R K^T (Groves eq. 3.58);
// the zero-rate update, whose noise is the gyro sample the prediction has just integrated, uses its
// correlation with the attitude error (Simon (2006) §7.1) instead of counting that sample twice. Each
// scalar update is gated by its normalised innovation |y| / sqrt(H P H^T + R) (5 sigma default, 3 sigma for
// the magnetometer). A sensor whose innovations fail the gate `reset_after_rejects` times in a row is reset
// (GNSS position/velocity and baro by default: the observed state takes the measured value, PX4 EKF2's
// policy) or only flagged (odometer, constraints, magnetometer: a slipping wheel or a disturbed field must
// not drag the INS). IMU increments at the sensor's range (a shock) are detected, flagged and de-weighted
// (EkfImuRange).
//
// Without absolute aiding (no GNSS position or velocity and no magnetic heading fused within
// kAbsoluteHeadingHoldS) nothing observes the absolute heading: a rotation of the whole solution about the
// vertical leaves every relative measurement (odometer, constraints, ZUPT, differential-odometry yaw rate,
// barometric height) unchanged. The EKF's linearisation about changing estimates nonetheless lets those
// updates move the heading and shrink its variance (the inconsistency Huang, Mourikis and Roumeliotis (2010)
// show for EKF SLAM): a perfect IMU with the exact start heading ended 0.1 deg off with its heading sigma
// down from 2.0 to 1.76 deg, and a consumer unit's heading was moved by degrees. So while unaided the IMU
// heading is a consider state of those updates (Schmidt-Kalman, kalman::fuse_scalar's gain mask): they do not
// correct it, its covariance stays consistent. The zero-rate update still corrects it, through the heading
// error that the gyro bias it measures has built since the last stop, but reads no heading from the Earth
// rate's projection below gyrocompassing grade (update_zero_rate).
//
// Pure and deterministic: time comes with the IMU increments, the filter never reads a clock; predict and
// every update are noexcept and allocation-free.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

#include "navgw/nav/imu_grades.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/kalman.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/nav/sample_interval.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

namespace ekf {
// How long a GNSS or magnetometer update keeps the heading aided (a 1 Hz receiver's fixes, with a missed
// one).
inline constexpr double kAbsoluteHeadingHoldS = 3.0;
inline constexpr int kPos = 0;
inline constexpr int kVel = 3;
inline constexpr int kAtt = 6;
inline constexpr int kGyroBias = 9;
inline constexpr int kAccelBias = 12;
inline constexpr int kOdoScale = 15;
inline constexpr int kMountPitch = 16;
inline constexpr int kMountYaw = 17;
inline constexpr int kBaroBias = 18;
inline constexpr int kStateCount = 19;
}  // namespace ekf

using EkfVector = Eigen::Matrix<double, ekf::kStateCount, 1>;
using EkfMatrix = Eigen::Matrix<double, ekf::kStateCount, ekf::kStateCount>;
using EkfRow = Eigen::Matrix<double, 1, ekf::kStateCount>;
template <int M>
using EkfJacobian = Eigen::Matrix<double, M, ekf::kStateCount>;

// The total (estimated) state.
struct EkfState {
  NavState nav;  // IMU position, NED velocity, C_b_n (b = IMU body frame)
  Vec3 gyro_bias_radps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  double odo_scale_error = 0.0;  // true speed = (1 + odo_scale_error) * odometer speed
  double mount_pitch_rad = 0.0;  // IMU axes w.r.t. vehicle axes (ImuMounting::from_euler convention)
  double mount_yaw_rad = 0.0;
  double baro_bias_m = 0.0;
};

// Closed-loop feedback: the state whose error relative to `estimate` is dx (see the file comment).
[[nodiscard]] EkfState correct(const EkfState& estimate, const EkfVector& dx) noexcept;
// Inverse of correct(): correct(estimate, error_between(estimate, truth)) == truth (to rounding).
[[nodiscard]] EkfVector error_between(const EkfState& estimate, const EkfState& truth) noexcept;

// IMU-to-vehicle mounting: C_b_v = dcm_from_euler({roll, pitch, yaw}) (imu_model.hpp's ImuMounting).
[[nodiscard]] Mat3 mounting_C_b_v(double roll_rad, double pitch_rad, double yaw_rad) noexcept;

// ---- Configuration ---------------------------------------------------------------------------------------

// Continuous-time noise of the IMU and of the slowly varying states, per axis (1 sigma).
struct EkfProcessNoise {
  double gyro_arw_rad_per_rts = 2.9e-5;     // angle random walk (0.1 deg/sqrt(h))
  double accel_vrw_mps_per_rts = 1.7e-3;    // velocity random walk (0.1 m/s/sqrt(h))
  double gyro_bias_sigma_radps = 9.7e-6;    // Gauss-Markov stationary sigma (2 deg/h)
  double gyro_bias_tau_s = 300.0;           // <= 0: no Gauss-Markov part
  double gyro_bias_rw_radps_per_rts = 0.0;  // random-walk part
  double accel_bias_sigma_mps2 = 3.5e-5;
  double accel_bias_tau_s = 300.0;
  double accel_bias_rw_mps2_per_rts = 0.0;
  double odo_scale_rw_per_rts = 1.0e-5;  // tyre wear / pressure / load changes
  double mount_rw_rad_per_rts = 1.0e-6;  // the mounting is constant; keeps the states adaptive
  double baro_bias_rw_m_per_rts = 0.02;  // weather drift, ~1 m in 40 min
  // IMU errors the filter has no states for (Groves (2013) §4.4.2, imu_model.hpp): scale factor and
  // cross-coupling (dimensionless, per element) and the gyro g-sensitivity (rad/s per m/s^2, per element).
  // The bias states absorb them at the specific force and rate of the alignment; away from it they add
  // M (u - u_ref), which unestimated_imu_noise() turns into attitude and velocity process noise.
  double gyro_scale_factor_sigma = 0.0;
  double gyro_cross_coupling_sigma = 0.0;
  double gyro_g_sensitivity_sigma = 0.0;
  double accel_scale_factor_sigma = 0.0;
  double accel_cross_coupling_sigma = 0.0;
  // Correlation time T of the turn rate and acceleration: the white-noise model's variance 2 sigma^2 u^2 T D
  // equals the true sigma^2 u^2 D^2 of a manoeuvre lasting D when T = D / 2; urban turns (90 deg at 20-60
  // km/h) and accelerations last D ~ 5-10 s, so T = 3 s.
  double manoeuvre_correlation_time_s = 3.0;
};

// Process noise and initial bias uncertainty matching an IMU grade (imu_grades.hpp): ARW/VRW from
// the noise densities, the Gauss-Markov part from the bias instability and correlation time, the random
// walk as given, the scale-factor, cross-coupling and g-sensitivity sigmas for unestimated_imu_noise().
// Each bias sigma gets `inflation` (>= 1) for the bias behaviour beyond the grade's nominal values, as
// filters are usually tuned (nav-notes: 10-20x the Allan instability for the bias).
[[nodiscard]] EkfProcessNoise process_noise_from_imu(const ImuSensorConfig& imu,
                                                     double bias_inflation) noexcept;

// Initial 1-sigma uncertainties (per axis).
struct EkfInitialSigma {
  double position_m = 10.0;
  double velocity_mps = 0.1;
  double level_rad = 0.01;  // roll and pitch
  double heading_rad = 0.1;
  double gyro_bias_radps = 1.2e-4;  // 25 deg/h
  double accel_bias_mps2 = 2.0e-3;  // 0.2 mg
  double odo_scale = 0.03;
  double mount_rad = 0.02;
  double baro_bias_m = 50.0;
};

// Initial sigmas for an IMU grade (imu_grades.hpp): each bias sigma is the grade's turn-on bias (the
// power-up offset the filter has to find) combined with its bias instability; the other sigmas keep their
// defaults above, which describe the installation, not the IMU.
[[nodiscard]] EkfInitialSigma initial_sigma_from_imu(const ImuSensorConfig& imu) noexcept;

enum class EkfSensor : std::uint8_t {
  kOdometer,      // forward speed at the vehicle reference point
  kNonHolonomic,  // zero lateral and vertical velocity of the reference point (vehicle frame)
  kZeroVelocity,  // ZUPT at rest
  kZeroRate,      // ZARU at rest
  kBaro,          // barometric height
  kMagHeading,    // magnetic (true) heading
  kGnssPosition,
  kGnssVelocity,
  kOdometryYawRate,  // differential-odometry yaw rate (observes the gyro bias)
};
inline constexpr std::size_t kEkfSensorCount = 9;
constexpr std::size_t sensor_index(EkfSensor s) noexcept {
  return static_cast<std::size_t>(s);
}
[[nodiscard]] std::string_view ekf_sensor_name(EkfSensor s) noexcept;

struct EkfMeasurementNoise {
  double odometer_speed_mps = 0.05;  // 1 sigma, plus odometer_speed_rel * |speed|
  double odometer_speed_rel = 0.002;
  double nhc_lateral_mps = 0.05;
  double nhc_vertical_mps = 0.05;
  double zero_velocity_mps = 0.01;
  // The least 1-sigma of the mean rate over one IMU interval at rest. The gyro's real scatter at rest (its
  // white noise and the engine's vibration, which a grade's ARW does not describe) is larger on most units
  // and is used instead when the caller measures it (update_zero_rate).
  double zero_rate_radps = 2.0e-4;
  double baro_height_m = 0.5;
  double mag_heading_rad = 0.05;
  double odometry_yaw_rate_radps = 0.01;  // left/right scale mismatch dominates (nav-notes)
};

// The IMU's measurement range: outputs saturate at +-range (Groves (2013) §4.4.5), so a shock beyond it
// (pothole, kerb strike) loses part of the increment. An axis whose mean rate over the increment is within
// clip_fraction of the range is taken as clipped, the increment is still integrated (its sign and lower
// bound are right), and the unknown excess over the range enters as extra process noise of the clipped
// axes: 1 sigma = excess_sigma_rel * range * dt of angle or velocity, resolved into NED. This is PX4 EKF2's
// practice (a clipped delta-velocity axis gets a large "bad accelerometer" noise instead of the sensor's),
// with the noise scaled to the range: the constraints and aiding that follow then absorb the error instead
// of rejecting it as an outlier. A range of 0 means unknown: no check.
struct EkfImuRange {
  double gyro_radps = 0.0;
  double accel_mps2 = 0.0;
  double clip_fraction = 0.999;   // a clipped output is quantized, so it may sit a few LSB inside the range
  double excess_sigma_rel = 1.0;  // allows a true peak of about twice the range
  double flag_hold_s = 1.0;       // EkfFlag::kImuClipped stays set this long after the last clipped sample
  // A clipped output means a shock, during which the body bounces on its suspension: the odometer speed and
  // the non-holonomic constraints do not hold for this long after it (update_odometer fuses nothing).
  double constraint_holdoff_s = 0.2;
};

struct EkfConfig {
  EkfProcessNoise process;
  EkfInitialSigma initial;
  EkfMeasurementNoise noise;
  std::array<SensorGate, kEkfSensorCount> gates{
      SensorGate{5.0, 0},   // odometer
      SensorGate{5.0, 0},   // non-holonomic
      SensorGate{5.0, 0},   // zero velocity
      SensorGate{5.0, 0},   // zero rate
      SensorGate{5.0, 20},  // baro
      SensorGate{3.0, 0},   // magnetometer
      SensorGate{5.0, 10},  // GNSS position
      SensorGate{5.0, 10},  // GNSS velocity
      SensorGate{5.0, 0},   // odometry yaw rate
  };
  double mount_roll_rad = 0.0;             // fixed IMU-to-vehicle roll
  Vec3 imu_lever_arm_v_m = Vec3::Zero();   // IMU position w.r.t. the vehicle reference point, vehicle frame
  Vec3 gnss_lever_arm_b_m = Vec3::Zero();  // antenna position w.r.t. the IMU, body frame
  // Covariance conditioning: each diagonal element is kept inside [floor^2, ceiling^2] (sigmas per state);
  // a ceiling scales the state's row and column, a floor adds to the diagonal, both keep P positive
  // semi-definite.
  EkfVector sigma_floor = default_sigma_floor();
  EkfVector sigma_ceiling = default_sigma_ceiling();
  double max_horizontal_sigma_m = 50.0;  // position invalid beyond this 1-sigma horizontal radius
  EkfImuRange imu_range;
  // The mechanization integrates every IMU increment; the covariance is propagated over the increments of
  // about this interval at once (Phi = I + F T, F at the interval's start with its mean specific force), and
  // before every measurement epoch, so that an update always sees the covariance of its time. A faster IMU
  // then costs mechanization steps only (PX4 EKF2 likewise accumulates IMU deltas to its filter rate). F
  // changes with the Earth and transport rates and with C_b_n f as the vehicle turns (below ~1 rad/s):
  // little over 10 ms. 0: every increment.
  double covariance_interval_s = 0.01;

  [[nodiscard]] static EkfVector default_sigma_floor() noexcept;
  [[nodiscard]] static EkfVector default_sigma_ceiling() noexcept;
};

// ---- Alignment ------------------------------------------------------------------------------------------

struct CoarseAlignment {
  Euler attitude;  // body w.r.t. NED
  double sigma_level_rad = 0.0;
  double sigma_heading_rad = 0.0;
};

// Coarse alignment at rest (Groves (2013) §5.6.2): roll and pitch by levelling the mean specific force
// (alignment.hpp), heading from an external source (configuration, stored heading, GNSS course,
// magnetometer) with its sigma. The level sigma is the accelerometer bias over gravity (1 mrad per mg)
// combined with the noise of the mean.
[[nodiscard]] CoarseAlignment coarse_alignment(const Vec3& mean_f_ib_b_mps2, double heading_rad,
                                               double sigma_heading_rad, double accel_bias_sigma_mps2,
                                               double mean_f_noise_sigma_mps2) noexcept;

// ---- Measurement models -----------------------------------------------------------------------------------
// Each returns the predicted measurement h(x) and, when J is non-null, its Jacobian with respect to the
// error state, J = d h(correct(x, dx)) / d dx at dx = 0, so that z - h(x^) = J dx + noise. Tests check every
// J against finite differences of h(correct(x, dx)).

// Everything a measurement model needs besides the state.
struct EkfContext {
  Vec3 omega_ib_b_radps = Vec3::Zero();  // latest raw (uncorrected) mean gyro output
  double mount_roll_rad = 0.0;
  Vec3 imu_lever_arm_v_m = Vec3::Zero();
  Vec3 gnss_lever_arm_b_m = Vec3::Zero();
};

// Vehicle-frame velocity of the reference point with the odometer scale applied to the forward axis:
//   v_v = C_b_v (C_n_b v_n + omega_eb_b x l_b),  l_b = -C_v_b l_v (reference point w.r.t. the IMU),
//   h = [v_v.x / (1 + s), v_v.y, v_v.z]: the odometer speed and the two non-holonomic constraints.
// omega_eb_b = omega_ib_b - b_g - C_n_b omega_ie_n (transport rate neglected, < 1e-5 rad/s).
[[nodiscard]] Vec3 odometer_nhc_model(const EkfState& x, const EkfContext& c, EkfJacobian<3>* J) noexcept;
// ZUPT: the IMU's NED velocity.
[[nodiscard]] Vec3 zero_velocity_model(const EkfState& x, EkfJacobian<3>* J) noexcept;
// ZARU: the body's angular rate w.r.t. the Earth, omega_ib_b - b_g - C_n_b omega_ie_n (zero at rest).
[[nodiscard]] Vec3 zero_rate_model(const EkfState& x, const EkfContext& c, EkfJacobian<3>* J) noexcept;
// Baro: h + b.
[[nodiscard]] double baro_model(const EkfState& x, EkfJacobian<1>* J) noexcept;
// Heading (yaw) of the IMU body, atan2(C_b_n(1,0), C_b_n(0,0)).
[[nodiscard]] double heading_model(const EkfState& x, EkfJacobian<1>* J) noexcept;
// GNSS antenna position in NED metres relative to `reference` through the same curvilinear mapping as the
// error state: r_ant = r_imu + C_b_n l_ant.
[[nodiscard]] Vec3 gnss_position_model(const EkfState& x, const EkfContext& c, const Geodetic& reference,
                                       EkfJacobian<3>* J) noexcept;
// GNSS antenna velocity, v + C_b_n (omega_eb_b x l_ant).
[[nodiscard]] Vec3 gnss_velocity_model(const EkfState& x, const EkfContext& c, EkfJacobian<3>* J) noexcept;
// Yaw rate w.r.t. the Earth about vehicle z (down): (C_b_v omega_eb_b).z.
[[nodiscard]] double odometry_yaw_rate_model(const EkfState& x, const EkfContext& c,
                                             EkfJacobian<1>* J) noexcept;

// NED-metre position of `pos` relative to `reference` in the error state's curvilinear mapping.
[[nodiscard]] Vec3 curvilinear_ned(const Geodetic& pos, const Geodetic& reference) noexcept;

// ---- Process model
// -----------------------------------------------------------------------------------------

// The error dynamics F (dx/dt = F dx + G w) at a state, for the bias-corrected specific force and angular
// rate (body frame); exposed so that tests can compare Phi = I + F dt with the mechanization.
// The bias errors are modelled as random walks whose power spectral density 2 sigma^2 / tau + q_rw^2
// matches the short-term growth of the Gauss-Markov instability: the simulated (and real) bias is a
// constant turn-on part plus the Gauss-Markov part, and b^ - b of a constant part does not decay, so a
// -1/tau term on the error state would wrongly forget the turn-on uncertainty (Groves (2013) §14.2.6).
[[nodiscard]] EkfMatrix error_dynamics(const EkfState& x, const Vec3& f_ib_b_mps2) noexcept;
// Phi P Phi^T with Phi = I + F dt, using the block sparsity of error_dynamics(): only the position,
// velocity and attitude rows of F are non-zero.
[[nodiscard]] EkfMatrix propagate_covariance(const EkfMatrix& P, const EkfMatrix& F, double dt_s) noexcept;
// Diagonal of the continuous process noise PSD Q (per state, units^2/s).
[[nodiscard]] EkfVector process_noise_psd(const EkfProcessNoise& noise) noexcept;
// Process noise of the unestimated scale-factor, cross-coupling and g-sensitivity errors (Groves (2013)
// §14.2.6 accounts for unestimated IMU errors in the system noise). At an angular rate w.r.t. the Earth u
// and a specific force change du from the alignment's (body frame) they add M u to the rate and specific
// force: errors that last as long as the manoeuvre, not biases that persist after it (the bias states would
// carry a turn's error into the straight after it). Each component is modelled as a Gauss-Markov process of
// variance sigma^2 u^2 (per matrix element) and the manoeuvre correlation time T, whose white equivalent
// for the integrated attitude and velocity errors has the PSD 2 sigma^2 u^2 T (body frame, per axis).
struct UnestimatedImuNoise {
  Vec3 attitude_psd_b = Vec3::Zero();  // rad^2/s
  Vec3 velocity_psd_b = Vec3::Zero();  // (m/s)^2/s
};
[[nodiscard]] UnestimatedImuNoise unestimated_imu_noise(const EkfProcessNoise& noise,
                                                        const Vec3& omega_eb_b_radps,
                                                        const Vec3& delta_f_b_mps2) noexcept;

// ---- Filter
// ------------------------------------------------------------------------------------------------

enum class EkfFlag : std::uint32_t {
  kNotInitialised = 1U << 0,
  kNonFiniteState = 1U << 1,       // NaN / Inf in the state or the covariance
  kNonPositiveVariance = 1U << 2,  // a diagonal element was <= 0 before conditioning
  kCovarianceCeiling = 1U << 3,    // a variance hit its ceiling (information lost)
  kPositionInvalid = 1U << 4,      // 1-sigma horizontal position above max_horizontal_sigma_m
  kBadImu = 1U << 5,               // the last IMU increment was rejected (StepStatus)
  kImuClipped = 1U << 6,           // an IMU axis was at its range within the last EkfImuRange::flag_hold_s
};
constexpr std::uint32_t flag_bit(EkfFlag f) noexcept {
  return static_cast<std::uint32_t>(f);
}
inline constexpr std::uint32_t kEkfNumericalFaults =
    flag_bit(EkfFlag::kNonFiniteState) | flag_bit(EkfFlag::kNonPositiveVariance);

struct EkfInitialState {
  NavState nav;
  Vec3 gyro_bias_radps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  double odo_scale_error = 0.0;
  double mount_pitch_rad = 0.0;
  double mount_yaw_rad = 0.0;
  double baro_bias_m = 0.0;
  double sigma_level_rad = 0.01;   // overrides EkfInitialSigma::level_rad
  double sigma_heading_rad = 0.1;  // overrides EkfInitialSigma::heading_rad
  // Roll and pitch levelled from the mean specific force at rest (coarse_alignment()). The level error is
  // then not independent of the accelerometer bias: it is the horizontal bias error over g (plus the noise
  // of the mean), and initialize() starts P with that correlation (see Ekf::initialize).
  bool level_from_specific_force = false;
  // > 0: the 1-sigma of the initial height, overriding EkfInitialSigma::position_m for the down axis (a
  // height from a GNSS fix has the fix's vertical accuracy, not its horizontal one).
  double sigma_height_m = 0.0;
  // > 0: the 1-sigma of the initial north and east position, overriding EkfInitialSigma::position_m (a
  // restart from a held solution keeps its accuracy).
  double sigma_horizontal_m = 0.0;
  // baro_bias_m was set as a baro height minus nav.pos.h_m (a "reference" calibration at the initial
  // height). Its error is then the height's error plus the noise of that baro reading, not independent of
  // it, and initialize() starts P with that correlation (see Ekf::initialize).
  bool baro_bias_from_height = false;
};

class Ekf {
 public:
  explicit Ekf(const EkfConfig& config) noexcept;

  void initialize(const EkfInitialState& initial) noexcept;
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }

  // Propagates the state over one raw IMU increment (the filter removes its bias estimates), and the
  // covariance once covariance_interval_s has accumulated.
  StepStatus predict(const ImuIncrement& imu) noexcept;

  // A gap of gap_s in the IMU's samples (sample_interval.hpp) ending at t_s: nothing is integrated over
  // it. The state is held and moves to t_s (if later than its time), the covariance takes the gap's growth
  // (gap_growth() at the held speed: position, velocity and attitude; the vertical by kGapTiltRad of the
  // horizontal; the sensor errors by their process noise over gap_s), and the mechanization restarts from
  // the held state. Before initialize(): nothing.
  void bridge_gap(double t_s, double gap_s) noexcept;

  // Measurement epochs at the current state time (the caller fuses measurements in time order, each
  // after the IMU increment that covers its time).
  // Odometer forward speed (signed, m/s, the vehicle reference point) together with the non-holonomic
  // constraints; `use_speed` false applies the constraints only (e.g. while a wheel slips). Within
  // EkfImuRange::constraint_holdoff_s of a clipped IMU increment nothing is fused (an empty result).
  UpdateResult update_odometer(double speed_mps, bool use_speed) noexcept;
  UpdateResult update_zero_velocity() noexcept;
  // ZARU with the noise per axis the larger of EkfMeasurementNoise::zero_rate_radps and
  // `sample_sigma_radps`, the standard deviation of the gyro's samples measured over the rest (the
  // stationary detector's window): a noise taken below the sensor's real scatter turns every sample's noise
  // into a bias correction, which the heading-bias correlation built since the last stop multiplies into
  // the heading and the distance into the position.
  UpdateResult update_zero_rate(const Vec3& sample_sigma_radps = Vec3::Zero()) noexcept;
  UpdateResult update_baro(double height_m) noexcept;
  UpdateResult update_mag_heading(double true_heading_rad) noexcept;
  UpdateResult update_gnss_position(const Geodetic& antenna, const Vec3& sigma_ned_m) noexcept;
  UpdateResult update_gnss_velocity(const Vec3& v_antenna_n_mps, const Vec3& sigma_ned_mps) noexcept;
  UpdateResult update_odometry_yaw_rate(double yaw_rate_radps) noexcept;

  [[nodiscard]] const EkfState& state() const noexcept { return x_; }
  // The covariance at the latest propagation: at most EkfConfig::covariance_interval_s behind the state.
  [[nodiscard]] const EkfMatrix& covariance() const noexcept { return P_; }
  [[nodiscard]] EkfVector sigmas() const noexcept { return P_.diagonal().cwiseMax(0.0).cwiseSqrt(); }
  [[nodiscard]] double horizontal_sigma_m() const noexcept;
  [[nodiscard]] const SensorHealth& health(EkfSensor s) const noexcept { return health_[sensor_index(s)]; }
  // IMU increments with at least one clipped axis since initialisation (EkfImuRange).
  [[nodiscard]] std::uint32_t clipped_imu_increments() const noexcept { return clipped_imu_increments_; }
  [[nodiscard]] std::uint32_t flags() const noexcept;
  [[nodiscard]] bool has(EkfFlag f) const noexcept { return (flags() & flag_bit(f)) != 0U; }
  // The latest bias-corrected angular rate and specific force (IMU body frame).
  [[nodiscard]] Vec3 omega_ib_b_radps() const noexcept {
    return context_.omega_ib_b_radps - x_.gyro_bias_radps;
  }
  [[nodiscard]] const Vec3& f_ib_b_mps2() const noexcept { return f_ib_b_mps2_; }
  [[nodiscard]] const EkfConfig& config() const noexcept { return config_; }
  [[nodiscard]] Mat3 C_b_v() const noexcept {
    return mounting_C_b_v(config_.mount_roll_rad, x_.mount_pitch_rad, x_.mount_yaw_rad);
  }

 private:
  // One gated measurement epoch (kalman.hpp) accumulated into dx_, then fed back. noise_corr: the
  // cross-covariance E[dx v] of the prior error with each component's measurement noise, or null; the
  // filter's own correlation with the current gyro noise (gyro_noise_corr_) follows every update.
  template <int M>
  UpdateResult fuse(EkfSensor sensor, const Eigen::Matrix<double, M, 1>& innovation, const EkfJacobian<M>& H,
                    const Eigen::Matrix<double, M, 1>& variance, int reset_state,
                    const Eigen::Matrix<double, ekf::kStateCount, M>* noise_corr = nullptr) noexcept;
  // True while an absolute heading aiding was fused within kAbsoluteHeadingHoldS (see the file comment).
  [[nodiscard]] bool heading_aided() const noexcept;
  void correlate_level_with_accel_bias(double sigma_level_rad) noexcept;
  void correlate_baro_bias_with_height() noexcept;
  void apply_feedback() noexcept;
  void condition_covariance() noexcept;
  void add_clipping_noise(const ImuIncrement& imu) noexcept;
  // Propagates the covariance over the increments integrated since the last propagation (if any).
  void propagate_pending() noexcept;

  // The increments integrated by the mechanization whose covariance propagation is still due.
  struct PendingPropagation {
    double dt_s = 0.0;
    double last_dt_s = 0.0;            // the latest increment's interval
    EkfState start;                    // the state at the interval's start (for F)
    Vec3 dtheta_b_rad = Vec3::Zero();  // bias-corrected sums
    Vec3 dv_b_mps = Vec3::Zero();
    Mat3 clipping_vel_n = Mat3::Zero();  // clipping noise to add (NED covariance)
    Mat3 clipping_att_n = Mat3::Zero();
  };

  EkfConfig config_;
  EkfState x_;
  EkfMatrix P_ = EkfMatrix::Identity();
  EkfVector dx_ = EkfVector::Zero();  // error estimate of the current epoch, fed back at its end
  // E[dx v] of the error state with v = -w, w the white noise of the latest gyro output (body axes), which
  // the last prediction integrated into the attitude and which a zero-rate update measures again.
  Eigen::Matrix<double, ekf::kStateCount, 3> gyro_noise_corr_ =
      Eigen::Matrix<double, ekf::kStateCount, 3>::Zero();
  double gyro_noise_var_radps2_ = 0.0;  // ARW^2 / dt of that output
  PendingPropagation pending_;
  PrecisionNedIns ins_;
  bool ins_stale_ = false;  // the mechanization must restart from x_.nav (after feedback)
  EkfContext context_;
  Vec3 f_ib_b_mps2_ = Vec3::Zero();
  Vec3 f_reference_b_mps2_ = Vec3::Zero();  // the specific force at rest at the initial attitude
  std::array<SensorHealth, kEkfSensorCount> health_{};
  bool initialized_ = false;
  bool bad_imu_ = false;
  bool non_positive_variance_ = false;
  bool ceiling_hit_ = false;
  std::uint32_t clipped_imu_increments_ = 0;
  double imu_t_s_ = 0.0;                                                    // time of the latest increment
  double absolute_heading_t_s_ = -std::numeric_limits<double>::infinity();  // latest GNSS / mag fused
  double clipped_at_s_ = -std::numeric_limits<double>::infinity();          // ... of the latest clipped one
};

}  // namespace navgw::nav
