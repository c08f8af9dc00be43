// The navigator: what turns measurements (measurement.hpp: SI units, vehicle frame) into a Solution. The
// caller hands it every measurement in time order through update() and asks for the solution with fill().
// Implementations: DeadReckoningNavigator (dr_navigator.hpp), InsNavigator (ins_navigator.hpp, the
// strapdown filter), PlanarNavigator (planar_navigator.hpp, the ESC filter); FallbackNavigator
// (fallback_navigator.hpp) runs dead reckoning behind a filter and DelayAlignedNavigator
// (delay_aligner.hpp) puts any of them on a delayed fusion horizon. The gateway's navigator factory
// (gateway/navigator_factory.hpp) builds them from the configuration.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>

#include "navgw/fusion/calibration.hpp"
#include "navgw/fusion/measurement.hpp"
#include "navgw/fusion/solution.hpp"
#include "navgw/fusion/validity.hpp"
#include "navgw/nav/dead_reckoning.hpp"
#include "navgw/nav/kalman.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/sample_interval.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::gw {

class Navigator {
 public:
  Navigator() = default;
  Navigator(const Navigator&) = delete;
  Navigator& operator=(const Navigator&) = delete;
  virtual ~Navigator() = default;

  // One measurement, in time order per sensor.
  virtual void update(const Measurement& measurement) = 0;

  // The solution as of the latest measurement, reported for t_s (the measurements' time base). Every
  // field but t_s is written: the time the solution is published for is the publisher's (the pipeline
  // stamps it on the absolute sensor time base).
  virtual void fill(double t_s, Solution& out) const = 0;
};

// What every navigator is configured with: the wheel odometer, the start, the heading and height sources,
// the stored calibration.
struct CommonNavigatorConfig {
  nav::OdometryConfig odometry;                   // geometry, wheel radii, input kind, sign convention
  std::optional<nav::Geodetic> initial_position;  // nullopt: the first GNSS fix
  std::optional<double> initial_heading_rad;      // nullopt: from the sensors (magnetometer, GNSS course)
  double initial_heading_sigma_rad = 0.035;       // 2 deg, the default of [init] heading_sigma_deg
  nav::HeadingSource heading = nav::HeadingSource::kGyro;
  bool has_magnetometer = false;
  double declination_rad = 0.0;  // magnetic to true heading
  bool has_baro = false;
  StoredCalibration calibration;               // the filters' starting calibration (the state file's)
  nav::SampleIntervalConfig sample_intervals;  // the time rule: when a step is a gap
  ValidityLimits validity;                     // the accuracies a valid quantity keeps (validity.hpp)

  // The filters take heading updates (and their start) from the magnetometer.
  [[nodiscard]] bool heading_from_magnetometer() const noexcept {
    return has_magnetometer && (heading == nav::HeadingSource::kMagnetometer ||
                                heading == nav::HeadingSource::kGyroSmoothedMagnetic);
  }
};

// A sensor counts as used for kUsedHoldS after its last contribution (SBG's convention for "used" bits).
inline constexpr double kUsedHoldS = 3.0;

// The USED bits of the status frame: when each sensor (SensorBit) last contributed.
class SensorUse {
 public:
  void mark(std::uint8_t sensor_bit, double t_s) noexcept {
    used_at_s_[static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(sensor_bit)))] = t_s;
  }
  // The SensorBits of the sensors that contributed within kUsedHoldS before t_s.
  [[nodiscard]] std::uint8_t recent(double t_s) const noexcept {
    std::uint8_t bits = 0;
    for (std::size_t i = 0; i < used_at_s_.size(); ++i)
      if (used_at_s_[i] > 0 && t_s - used_at_s_[i] <= kUsedHoldS) bits |= static_cast<std::uint8_t>(1U << i);
    return bits;
  }

 private:
  std::array<double, 8> used_at_s_{};  // per SensorBit position
};

// Sets or clears one EventBit of a solution's event byte.
inline void set_event(std::uint8_t& events, std::uint8_t bit, bool on) noexcept {
  events = static_cast<std::uint8_t>((events & ~bit) | (on ? bit : 0U));
}

// The outcome of a GNSS fix's filter epochs (position, then velocity): any component rejected, any fused.
struct GnssOutcome {
  bool rejected = false;
  bool used = false;
  void add(const nav::UpdateResult& r) noexcept {
    rejected = rejected || r.rejected > 0;
    used = used || r.fused > 0;
  }
};

// A solution's angular rate and specific force, vehicle frame.
inline void set_motion(Solution& out, const nav::Vec3& rate_v_radps, const nav::Vec3& f_v_mps2) noexcept {
  out.rate_x_radps = rate_v_radps.x();
  out.rate_y_radps = rate_v_radps.y();
  out.rate_z_radps = rate_v_radps.z();
  out.accel_x_mps2 = f_v_mps2.x();
  out.accel_y_mps2 = f_v_mps2.y();
  out.accel_z_mps2 = f_v_mps2.z();
}

// A solution held through a gap of gap_s seconds without measurements (nav::gap_growth, whose growths
// add in quadrature to its 1-sigma accuracies): what a navigator hands on when it restarts from it.
inline void grow_through_gap(Solution& s, double gap_s) noexcept {
  const nav::GapGrowth g = nav::gap_growth(gap_s, s.speed_mps);
  const auto grow = [](double& sigma, double by) { sigma = std::hypot(sigma, by); };
  grow(s.sigma_north_m, g.position_m);
  grow(s.sigma_east_m, g.position_m);
  grow(s.sigma_down_m, nav::kGapTiltRad * g.position_m);
  grow(s.sigma_vn_mps, g.velocity_mps);
  grow(s.sigma_ve_mps, g.velocity_mps);
  grow(s.sigma_vd_mps, g.velocity_mps);
  grow(s.sigma_roll_rad, g.level_rad);
  grow(s.sigma_pitch_rad, g.level_rad);
  grow(s.sigma_heading_rad, g.heading_rad);
}

// A heading in [0, 2 pi), as the output publishes it.
[[nodiscard]] inline double wrap_two_pi(double a) noexcept {
  const double w = std::fmod(a, 2.0 * std::numbers::pi);
  return w < 0 ? w + 2.0 * std::numbers::pi : w;
}

}  // namespace navgw::gw
