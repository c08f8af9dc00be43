#pragma once
// Stationary alignment aids: accelerometer levelling, stationary (zero-motion) detection from
// accelerometer / gyro / wheel statistics, and gyro bias estimation at rest (Groves (2013) §5.6).
//
// Frames: body x forward, y right, z down. At rest an accelerometer triad measures the specific force
// f_ib_b = -C_n_b g_n, i.e. it points up: a level body reads f = (0, 0, -g).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "navgw/nav/types.hpp"

namespace navgw::nav {

struct LevelAttitude {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

// Levelling from specific force at rest (Groves (2013) §5.6.2, coarse alignment):
//   roll  = atan2(-f_y, -f_z),   pitch = atan(f_x / sqrt(f_y^2 + f_z^2)).
// An accelerometer bias b along a horizontal axis tilts the result by b / g: 1 mrad per 1e-3 g.
[[nodiscard]] LevelAttitude level_from_specific_force(const Vec3& f_ib_b_mps2) noexcept;

// ---- Stationary detection -----------------------------------------------------------------------------

struct StationaryDetectorConfig {
  std::size_t window_samples = 100;     // samples in the moving window (clamped to 1..kMaxWindowSamples)
  double accel_std_max_mps2 = 0.05;     // per-axis standard deviation of f over the window
  double gyro_std_max_radps = 0.005;    // per-axis standard deviation of omega over the window
  double gyro_mean_max_radps = 0.02;    // |mean omega|: must cover the gyro bias plus Earth rate
  double gravity_mps2 = 9.80665;        // expected |f| at rest (normal gravity at the site if known)
  double gravity_tolerance_mps2 = 0.2;  // | |mean f| - g |
  double wheel_speed_max_mps = 0.01;    // any |wheel speed| above this means moving, immediately
};

enum class MotionReason : std::uint32_t {
  kWindowFilling = 1U << 0,  // fewer than window_samples since start / the last reset
  kAccelVariance = 1U << 1,
  kGyroVariance = 1U << 2,
  kGyroRate = 1U << 3,
  kGravityMagnitude = 1U << 4,  // mean |f| is not g: accelerating or an accelerometer fault
  kWheelsMoving = 1U << 5,
  kTimeNotIncreasing = 1U << 6,  // sample ignored
};
constexpr bool has_reason(std::uint32_t reasons, MotionReason r) noexcept {
  return (reasons & static_cast<std::uint32_t>(r)) != 0U;
}

struct StationaryStatus {
  bool stationary = false;
  std::uint32_t reasons = 0;  // MotionReason bits: why the vehicle is not declared stationary
  double stationary_since_s =
      0.0;  // first sample time of the current stationary period (valid if stationary)
  Vec3 mean_f_ib_b_mps2 = Vec3::Zero();
  Vec3 std_f_ib_b_mps2 = Vec3::Zero();
  Vec3 mean_omega_ib_b_radps = Vec3::Zero();
  Vec3 std_omega_ib_b_radps = Vec3::Zero();
  bool has(MotionReason r) const noexcept { return has_reason(reasons, r); }
};

// Window statistics over the last N IMU samples (a fixed ring buffer, no allocation). The vehicle is
// stationary when every test passes; the declared period starts at the oldest sample of the first window
// that passed, so a caller can collect alignment data from then on. The sums are kept running (a sample
// in, the oldest out: O(1) per sample at any window length) about a reference near the window's mean, and
// recomputed exactly from the ring once per window length so that rounding cannot accumulate.
class StationaryDetector {
 public:
  static constexpr std::size_t kMaxWindowSamples = 512;

  explicit StationaryDetector(const StationaryDetectorConfig& config) noexcept;

  // max_abs_wheel_speed_mps: the largest |wheel speed| at this time, when wheel speeds are available.
  StationaryStatus update(const ImuSample& imu, std::optional<double> max_abs_wheel_speed_mps) noexcept;
  void reset() noexcept;

 private:
  // Sums of (x - ref) and (x - ref)^2 over the ring for the specific force and the angular rate.
  struct Sums {
    Vec3 ref = Vec3::Zero();
    Vec3 sum = Vec3::Zero();
    Vec3 sum_sq = Vec3::Zero();
    void add(const Vec3& x) noexcept;
    void remove(const Vec3& x) noexcept;
  };
  void resum() noexcept;

  StationaryDetectorConfig config_;
  std::size_t window_;
  std::array<ImuSample, kMaxWindowSamples> ring_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  Sums f_;
  Sums omega_;
  bool was_stationary_ = false;
  double since_s_ = 0.0;
};

// ---- Gyro bias at rest ----------------------------------------------------------------------------------

struct GyroBiasEstimate {
  Vec3 bias_radps = Vec3::Zero();
  Vec3 sigma_radps = Vec3::Zero();  // standard error of the mean per axis (white-noise assumption)
  // Bound on the unremoved horizontal Earth rate left in the horizontal-axis estimates (rad/s); 0 when
  // the full attitude was supplied.
  double unremoved_earth_rate_radps = 0.0;
  std::size_t samples = 0;
  double duration_s = 0.0;
};

// Averages gyro outputs while stationary. At rest the gyros measure the Earth rate,
// omega_ib_b = C_n_b omega_ie_n + b_g, so the bias is the mean minus the Earth rate in the body frame
// (Groves (2013) §5.6.2 and eq. 2.123 for omega_ie_n).
class GyroBiasAtRest {
 public:
  void add(const ImuSample& imu) noexcept;
  void reset() noexcept;
  std::size_t samples() const noexcept { return n_; }

  // With the full attitude (heading known) the whole Earth rate is removed.
  [[nodiscard]] GyroBiasEstimate estimate(double lat_rad, const Mat3& C_b_n) const noexcept;
  // With levelling only (heading unknown): removes the vertical Earth-rate component, -omega_ie sin(L) along
  // the down direction -f/|f| taken from the mean specific force; the horizontal component (magnitude
  // omega_ie cos(L), direction set by the unknown heading) stays in the horizontal axes and is reported in
  // unremoved_earth_rate_radps.
  [[nodiscard]] GyroBiasEstimate estimate_levelled(double lat_rad) const noexcept;

 private:
  GyroBiasEstimate statistics() const noexcept;

  std::size_t n_ = 0;
  double t_first_s_ = 0.0;
  double t_last_s_ = 0.0;
  Vec3 omega_ref_radps_ = Vec3::Zero();  // first sample: sums are taken about it for numerical accuracy
  Vec3 sum_domega_ = Vec3::Zero();
  Vec3 sum_domega_sq_ = Vec3::Zero();
  Vec3 sum_f_mps2_ = Vec3::Zero();
};

}  // namespace navgw::nav
