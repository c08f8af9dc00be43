#pragma once
// Test-only reader for the Groves motion profiles (testdata/groves_profiles/Profile_N.csv): no
// header, columns t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg. The nav library has no I/O,
// so this lives with the tests.
#include <string>
#include <vector>

#include "navgw/nav/types.hpp"

namespace navgw::nav::test {

// Throws std::runtime_error (with the line number) if the file cannot be read or a row is malformed.
[[nodiscard]] std::vector<NavState> read_groves_profile(const std::string& path);

// Path of Profile_<index>.csv in the test data root (NAVGW_TESTDATA).
[[nodiscard]] std::string groves_profile_path(int index);

}  // namespace navgw::nav::test
