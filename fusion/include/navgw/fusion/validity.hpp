// The one definition of the validity bits and accuracies of a published solution (NAV_STATUS, the FD
// frame; dbc/nav_output.dbc's comments and the README say the same). Every navigator states which
// quantities it has (Solution::valid as "available": estimated, from sensors that are not timed out) and
// their 1-sigma accuracies; finish_validity() then applies the same rule to all of them:
//   - a quantity is valid only if it is available, finite, and its accuracy is within the limit:
//       POSITION_VALID  hypot(sigma_north, sigma_east) <= max_position_sigma_m
//       ALTITUDE_VALID  sigma_down <= max_altitude_sigma_m
//       VELOCITY_VALID  hypot(sigma_vn, sigma_ve) <= max_velocity_sigma_mps
//       HEADING_VALID   sigma_heading <= max_heading_sigma_rad
//       ATTITUDE_VALID  max(sigma_roll, sigma_pitch) <= max_level_sigma_rad
//   - a non-finite state (or a latitude beyond +-90 deg) is a NUMERICAL_FAULT: every quantity is invalid,
//     the values are published as 0 and the mode as invalid, so that no NaN or inf reaches a file or the
//     bus;
//   - before a solution exists (mode initialising) nothing is valid;
//   - an accuracy of a quantity that is not valid is published as "not available" (the output encodes the
//     signal's VAL_ "not_available" raw value; output_quantities.cpp), never as 0.
#pragma once

#include "navgw/fusion/solution.hpp"

namespace navgw::gw {

struct ValidityLimits {
  double max_position_sigma_m = 50.0;   // navigation.max_position_sigma_m
  double max_altitude_sigma_m = 50.0;   // navigation.max_altitude_sigma_m
  double max_velocity_sigma_mps = 2.0;  // navigation.max_velocity_sigma_mps
  double max_heading_sigma_rad = 0.1;   // navigation.max_heading_sigma_deg (5.7 deg)
  double max_level_sigma_rad = 0.05;    // navigation.max_level_sigma_deg (2.9 deg)
};

void finish_validity(Solution& s, const ValidityLimits& limits) noexcept;

}  // namespace navgw::gw
