#include "navgw/fusion/validity.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>

namespace navgw::gw {
namespace {

bool all_finite(std::initializer_list<double> values) noexcept {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

void finish_validity(Solution& s, const ValidityLimits& limits) noexcept {
  constexpr std::uint8_t kQuantities =
      kAttitudeValid | kHeadingValid | kVelocityValid | kPositionValid | kAltitudeValid;
  const bool finite = all_finite({s.lat_rad,        s.lon_rad,         s.h_m,
                                  s.vn_mps,         s.ve_mps,          s.vd_mps,
                                  s.roll_rad,       s.pitch_rad,       s.heading_rad,
                                  s.sigma_north_m,  s.sigma_east_m,    s.sigma_down_m,
                                  s.sigma_vn_mps,   s.sigma_ve_mps,    s.sigma_vd_mps,
                                  s.sigma_roll_rad, s.sigma_pitch_rad, s.sigma_heading_rad,
                                  s.speed_mps,      s.distance_m}) &&
                      std::abs(s.lat_rad) <= 0.5 * std::numbers::pi;
  if (!finite) {
    const Solution kept = s;
    s = Solution{};
    s.t_s = kept.t_s;
    s.used = kept.used;
    s.timed_out = kept.timed_out;
    s.events = kept.events;
    s.filter = kept.filter;
    s.time_faults = kept.time_faults;
    s.time_discontinuity = kept.time_discontinuity;
    s.mode = NavMode::kInvalid;
    s.valid = kNumericalFault;
    return;
  }
  if (s.mode == NavMode::kInitialising) s.valid = static_cast<std::uint8_t>(s.valid & ~kQuantities);
  const auto keep_if = [&](std::uint8_t bit, bool within) {
    if (!within) s.valid = static_cast<std::uint8_t>(s.valid & ~bit);
  };
  keep_if(kAttitudeValid, std::max(s.sigma_roll_rad, s.sigma_pitch_rad) <= limits.max_level_sigma_rad);
  keep_if(kHeadingValid, s.sigma_heading_rad <= limits.max_heading_sigma_rad);
  keep_if(kVelocityValid, std::hypot(s.sigma_vn_mps, s.sigma_ve_mps) <= limits.max_velocity_sigma_mps);
  keep_if(kPositionValid, std::hypot(s.sigma_north_m, s.sigma_east_m) <= limits.max_position_sigma_m);
  keep_if(kAltitudeValid, s.sigma_down_m <= limits.max_altitude_sigma_m);
}

}  // namespace navgw::gw
