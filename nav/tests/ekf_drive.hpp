#pragma once
// A simulated drive through the EKF: the simulator (sensor_sim.hpp) on a segment trajectory feeds IMU,
// wheel speeds, baro and GNSS to an Ekf the way a gateway would (coarse alignment at rest, ZUPT/ZARU when
// the stationary detector and the wheels agree, odometer + NHC, GNSS for a while, then none), and the
// run is scored against the exact truth. Shared by the EKF tests and the Monte-Carlo benchmark. FaultOptions
// add the magnetometer and injected faults (ekf_fault_test.cpp) and 1 Hz samples (ekf_golden_test.cpp).
#include <cstdint>
#include <optional>
#include <vector>

#include "navgw/nav/ekf.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::nav::test {

struct GnssJump {
  double start_s = 0.0;
  double duration_s = 0.0;
  Vec3 offset_ned_m = Vec3::Zero();
};

// ---- Fault injection and extra sensors (ekf_fault_test.cpp) ----------------------------------------------
// Times are seconds since the start of test_drive(), which is also the simulator's time base (it starts at
// t = 0), so the simulator's own events (ImuShockEvent, MagneticAnomalyEvent) use the same times.
struct TimeWindow {
  double start_s = 0.0;
  double duration_s = 0.0;
  [[nodiscard]] bool contains(double t_s) const noexcept {
    return t_s >= start_s && t_s < start_s + duration_s;
  }
};

// Added to the barometric height inside the window (door slam, tunnel, pressure fault).
struct BaroStep {
  TimeWindow window;
  double height_m = 0.0;
};

struct FaultOptions {
  std::vector<TimeWindow> wheel_dropouts;  // no wheel frames: the constraints alone, at the wheel rate
  std::vector<ImuShockEvent> imu_shocks;   // given to the simulated IMU
  bool imu_range_known = true;             // the filter knows the IMU's range (EkfImuRange)
  std::vector<BaroStep> baro_steps;
  bool magnetometer = false;      // fuse the tilt-compensated magnetic heading (calibrated, 25 Hz)
  bool mag_anomaly_check = true;  // samples check_magnetic_anomaly flags are not fused
  std::vector<MagneticAnomalyEvent> mag_anomalies;  // given to the simulated magnetometer
  double sample_period_s = 0.0;                     // > 0: record DriveResult::samples at this period
};

// The filter and the truth at one instant (DriveResult::samples).
struct DriveSample {
  double t_s = 0.0;
  EkfState state;
  EkfVector sigma = EkfVector::Zero();
  std::uint32_t flags = 0;
  double horizontal_error_m = 0.0;
  double height_error_m = 0.0;
  double heading_error_rad = 0.0;
  double truth_speed_mps = 0.0;
  std::array<SensorHealth, kEkfSensorCount> health{};  // counters so far
};

struct FaultResult {
  std::uint32_t imu_saturated_outputs =
      0;  // outputs the simulator clipped (its flag, hidden from the filter)
  std::uint32_t mag_anomalies_detected = 0;  // magnetometer samples not fused because of the anomaly check
  double baro_bias_m = 0.0;                  // final estimate
  double baro_bias_sigma_m = 0.0;
  std::uint32_t clipped_imu_increments = 0;  // Ekf::clipped_imu_increments()
  std::vector<DriveSample> samples;
};

struct DriveOptions {
  ImuGrade grade = ImuGrade::kIndustrial;
  std::uint64_t seed = 1;
  double gnss_off_after_s = 1e9;  // GNSS used until this time (s since the start)
  double drive_duration_s = 240.0;
  bool baro = true;
  // Errors the filter has no states for (scale factors, cross-coupling, g-sensitivity, correlated GNSS
  // error) switched off, so that the filter's models match the simulation: the NEES runs need that.
  bool matched_models = false;
  bool trust_odometer_flags = true;  // false: fuse the odometer speed even when the odometer flags slip
  double initial_heading_error_rad = 0.02;
  std::vector<GnssJump> gnss_jumps;
  std::vector<WheelSlipEvent> slip_events;
  double bias_inflation = 3.0;
  std::vector<double> nees_times_s;  // NEES of position, velocity, attitude at these times
  FaultOptions faults;
};

struct DriveResult {
  double distance_after_gnss_m = 0.0;  // path length since GNSS went off
  double max_horizontal_error_after_gnss_m = 0.0;
  double max_horizontal_error_with_gnss_m = 0.0;  // after the first 30 s of driving
  double max_heading_error_after_gnss_rad = 0.0;  // largest |heading error| since GNSS went off
  double max_height_error_after_gnss_m = 0.0;     // largest |height error| since GNSS went off
  // What the simulated GNSS and baro errors alone allow for the height (ekf_accuracy.cpp), from the truth:
  // the best linear unbiased estimate of a constant height offset from the vertical errors of the fixes
  // fused, first-order Gauss-Markov with the simulator's correlation time (the height error of an estimator
  // that knew every height change exactly and used the fixes optimally), and the change of the baro's
  // error (weather) from GNSS off to the end, each reading's error as the mean over one second.
  double gnss_height_offset_floor_m = 0.0;
  double baro_drift_after_gnss_m = 0.0;
  double final_horizontal_error_m = 0.0;
  double final_heading_error_rad = 0.0;
  double final_height_error_m = 0.0;
  double final_horizontal_sigma_m = 0.0;
  double odo_scale_truth = 0.0;
  double odo_scale_estimate = 0.0;
  double odo_scale_sigma = 0.0;
  // Effective gyro bias at the end, b_g + M_g omega + G_g f with the last IMU output (what the filter sees).
  Vec3 gyro_bias_truth_radps = Vec3::Zero();
  Vec3 gyro_bias_estimate_radps = Vec3::Zero();
  Vec3 gyro_bias_sigma_radps = Vec3::Zero();
  std::vector<double> nees;  // one per DriveOptions::nees_times_s
  // The whole error state (estimate minus truth) and the covariance at each of DriveOptions::nees_times_s,
  // for the NEES of other blocks (calibration states).
  std::vector<EkfVector> nees_error;
  std::vector<EkfMatrix> nees_covariance;
  std::vector<double> nees_speed_mps;  // the true speed at those times
  std::uint32_t flags = 0;
  std::array<SensorHealth, kEkfSensorCount> health{};
  FaultResult faults;
};

// A parked start (alignment), then a drive with turns, stops, a hill and speeds up to 60 km/h; repeated
// until drive_duration_s.
[[nodiscard]] TrajectorySpec test_drive(double drive_duration_s);

// The alignment at rest only: `rest_s` of standstill, returns the filter at the end.
struct RestResult {
  EkfState state;
  EkfVector sigma;
  // Truth with the biases the filter can observe at rest: the bias plus the scale-factor, cross-coupling
  // and g-sensitivity errors acting on the constant specific force and Earth rate (imu_model.hpp),
  // b_a + M_a f and b_g + M_g omega + G_g f.
  EkfState truth;
};
[[nodiscard]] RestResult run_at_rest(ImuGrade grade, std::uint64_t seed, double rest_s,
                                     double heading_error_rad);

[[nodiscard]] DriveResult run_drive(const DriveOptions& options);

// Estimate of a constant c from samples y_i = c + e_i with the first, interior and last samples weighted
// as given (weights in proportion to information).
[[nodiscard]] double weighted_constant_estimate(const std::vector<double>& y, double w_first,
                                                double w_interior, double w_last);
// The best linear unbiased estimate for e a stationary AR(1) sequence of coefficient phi (a first-order
// Gauss-Markov error sampled at a fixed rate, phi = exp(-dt / tau)): its inverse covariance is tridiagonal,
// so the estimate weighs the end samples by 1 / (1 + phi) and the interior ones by (1 - phi) / (1 + phi)
// (the plain mean for white errors, phi = 0).
[[nodiscard]] double ar1_constant_estimate(const std::vector<double>& y, double phi);

// Normalised estimation error squared of states [first, first + count): dx^T P^-1 dx over that block.
[[nodiscard]] double nees(const EkfVector& dx, const EkfMatrix& P, int first, int count);

// Two-sided 95 % band of the mean of `runs` NEES values of `dims` degrees of freedom each
// (chi-square quantiles by the Wilson-Hilferty approximation).
struct NeesBand {
  double lower = 0.0;
  double upper = 0.0;
};
[[nodiscard]] NeesBand nees_band_95(int dims, int runs) noexcept;

}  // namespace navgw::nav::test
