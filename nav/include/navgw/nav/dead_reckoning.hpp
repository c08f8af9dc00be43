#pragma once
// Odometry dead reckoning in 1-D (distance along track), 2-D (heading + speed -> local north/east) and 3-D
// (with pitch or a height source, optional curvilinear WGS84 position), heading from the gyro, from
// differential odometry, from the magnetometer or from the gyro-smoothed magnetic heading filter
// (Groves (2013) §6.3 and the course's dead-reckoning error table).
//
// Integration scheme (per step from t_prev to t_s):
//  - distance: the odometer's distance increment when given (tick counters: exact), otherwise the
//    trapezoid of the instantaneous speeds, ds = (v_prev + v) dt / 2;
//  - heading: rates that are means over the interval (types.hpp's ImuSample convention) integrate
//    exactly as omega dt; instantaneous samples (e.g. an ESC yaw-rate signal) by the trapezoid;
//  - position: the chord of the step with the mid-point heading psi_m = psi_prev + wrap(psi - psi_prev) / 2
//    and length ds sinc(dpsi / 2). For motion at a constant turn rate over the step (a circular arc,
//    including the straight line) this is the exact displacement, so DR on lines and circles has no
//    integration error at all and every error in the tests is the injected sensor error. A start-of-step
//    heading (Euler) would instead add a cross-track error of ds dpsi / 2 per step, growing with distance.
//
// Frames: vehicle x forward, y right, z down at the reference point (odometry.hpp); local NED position
// r_n_m from the start point; heading clockwise from north. Deterministic, allocation-free, noexcept.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "navgw/nav/heading.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

enum class DrDimension : std::uint8_t {
  k1D,  // along-track distance only (heading and position are not propagated)
  k2D,  // level: the whole distance is horizontal
  k3D,  // the increment is resolved with the pitch (or split by the height change)
};

enum class HeadingSource : std::uint8_t {
  kGyro,                  // integrate the (bias-corrected) gyro
  kDifferentialOdometry,  // integrate the differential-odometry yaw rate
  kMagnetometer,          // magnetic heading + declination, sample by sample
  kGyroSmoothedMagnetic,  // GyroMagHeadingFilter (heading.hpp)
};

enum class VerticalSource : std::uint8_t {
  kPitch,  // ds (cos(theta) cos(psi), cos(theta) sin(psi), -sin(theta)), theta the mid-step pitch
  // From a height source (baro): the road grade sin(gamma) = dh / ds over the last grade_baseline_m of
  // travel, then dD = -|ds| sin(gamma), horizontal ds cos(gamma). Differencing step by step would not do:
  // a barometer's noise (~0.1 m per sample) is as large as a 100 Hz step's 0.1-0.3 m of travel.
  kHeight,
};

enum class RateSampling : std::uint8_t {
  kIntervalMean,   // rate at t_s is the mean over (t_prev, t_s]
  kInstantaneous,  // rate at t_s is a sample at t_s
};

struct DeadReckoningConfig {
  DrDimension dimension = DrDimension::k2D;
  HeadingSource heading_source = HeadingSource::kGyro;
  VerticalSource vertical_source = VerticalSource::kPitch;
  RateSampling rate_sampling = RateSampling::kIntervalMean;
  Vec3 gyro_bias_radps = Vec3::Zero();  // subtracted from the gyro (its z component from yaw_rate_radps)
  double declination_rad = 0.0;         // added to magnetic headings
  GyroMagHeadingConfig mag_filter;      // kGyroSmoothedMagnetic
  double grade_baseline_m = 20.0;       // VerticalSource::kHeight: travel over which the grade is measured
  // With an origin: remove the Earth rate and transport rate from the gyro (omega_nb = omega_ib - C_n_b
  // omega_in_n) and the transport rate from the odometry yaw rate. At 45 deg latitude the Earth rate's
  // vertical component is 10.6 deg/h, as large as a consumer gyro's tuned bias.
  bool compensate_earth_rotation = true;
};

struct DrInitialState {
  double t_s = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;          // for the first trapezoid
  std::optional<Geodetic> origin;  // enables the curvilinear position and Earth-rotation compensation
};

struct DrInput {
  double t_s = 0.0;
  double speed_mps = 0.0;                // signed, reference point, along vehicle x
  std::optional<double> distance_m;      // distance over (t_prev, t_s]; replaces the speed trapezoid
  std::optional<Vec3> omega_ib_b_radps;  // gyro triad (vehicle-aligned body frame)
  std::optional<double> yaw_rate_radps;  // z gyro only (level-vehicle form); used without omega_ib_b
  std::optional<double> odometry_yaw_rate_radps;
  std::optional<double> magnetic_heading_rad;  // tilt-compensated (heading.hpp), declination not applied
  std::optional<double> roll_rad;
  std::optional<double> pitch_rad;
  std::optional<double> height_m;
};

enum class DrFlag : std::uint32_t {
  kTimeNotIncreasing = 1U << 0,            // step ignored, state unchanged
  kHeadingInputMissing = 1U << 1,          // the configured heading source gave nothing: heading held
  kVerticalInputMissing = 1U << 2,         // 3-D without pitch / height this step: increment taken level
  kHeightChangeExceedsDistance = 1U << 3,  // |dh| > 0.5 ds over the grade baseline (a height glitch):
                                           // the previous grade is kept
};
constexpr bool has_flag(std::uint32_t flags, DrFlag f) noexcept {
  return (flags & static_cast<std::uint32_t>(f)) != 0U;
}

struct DrSolution {
  double t_s = 0.0;
  double distance_m = 0.0;  // signed along-track distance since the start
  double heading_rad = 0.0;
  Vec3 r_n_m = Vec3::Zero();         // NED from the start point (down stays 0 in 2-D)
  std::optional<Geodetic> position;  // curvilinear position when an origin was given
  std::uint32_t flags = 0;           // of the last step
  bool has(DrFlag f) const noexcept { return has_flag(flags, f); }
};

// Heading rate of the body w.r.t. NED from its body rates w.r.t. NED (Euler-angle kinematics of the
// yaw-pitch-roll sequence): psi_dot = (omega_y sin(roll) + omega_z cos(roll)) / cos(pitch).
[[nodiscard]] double heading_rate_from_body_rate(const Vec3& omega_nb_b_radps, double roll_rad,
                                                 double pitch_rad) noexcept;

class DeadReckoner {
 public:
  DeadReckoner(const DeadReckoningConfig& config, const DrInitialState& initial) noexcept;

  const DrSolution& step(const DrInput& in) noexcept;
  const DrSolution& solution() const noexcept { return solution_; }
  const DeadReckoningConfig& config() const noexcept { return config_; }

 private:
  // Heading rate w.r.t. NED at this sample from the configured rate source, if it has an input.
  std::optional<double> heading_rate(const DrInput& in) const noexcept;
  void advance_position(double ds_m, double dt_s, double heading_prev_rad, double dpsi_rad,
                        const DrInput& in) noexcept;

  DeadReckoningConfig config_;
  DrSolution solution_;
  GyroMagHeadingFilter mag_filter_;
  double speed_prev_mps_;
  std::optional<double> rate_prev_radps_;
  std::optional<double> pitch_prev_rad_;
  // VerticalSource::kHeight: (path length |s|, height) samples at least grade_baseline_m / 16 apart, so
  // that the ring spans twice the baseline; the grade measured over the baseline.
  struct HeightSample {
    double path_m = 0.0;
    double h_m = 0.0;
  };
  std::array<HeightSample, 32> heights_{};
  std::size_t heights_next_ = 0;
  std::size_t heights_count_ = 0;
  double path_m_ = 0.0;
  double sin_grade_ = 0.0;
  void update_grade(double h_m) noexcept;
  Vec3 v_n_mps_;  // last step's mean velocity (initially from speed and heading), for the transport rate
};

}  // namespace navgw::nav
