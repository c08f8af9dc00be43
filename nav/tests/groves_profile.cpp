#include "groves_profile.hpp"

#include <array>
#include <charconv>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "navgw/nav/rotation.hpp"

namespace navgw::nav::test {

std::vector<NavState> read_groves_profile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<NavState> states;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty() || line == "\r") continue;
    std::array<double, 10> v{};
    std::string_view rest = line;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::size_t comma = rest.find(',');
      const std::string_view field = rest.substr(0, comma);
      // from_chars does not accept a leading '+'; the profiles use plain decimal and E notation.
      const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v[i]);
      if (ec != std::errc() || (ptr != field.data() + field.size() && *ptr != '\r')) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": bad number in column " +
                                 std::to_string(i + 1));
      }
      if ((comma == std::string_view::npos) != (i + 1 == v.size())) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 10 columns");
      }
      if (comma != std::string_view::npos) rest.remove_prefix(comma + 1);
    }
    NavState s;
    s.t_s = v[0];
    s.pos = {v[1] * kDegToRad, v[2] * kDegToRad, v[3]};
    s.v_eb_n_mps = Vec3(v[4], v[5], v[6]);
    s.C_b_n = dcm_from_euler({v[7] * kDegToRad, v[8] * kDegToRad, v[9] * kDegToRad});
    states.push_back(s);
  }
  return states;
}

std::string groves_profile_path(int index) {
  return std::string(NAVGW_TESTDATA) + "/groves_profiles/Profile_" + std::to_string(index) + ".csv";
}

}  // namespace navgw::nav::test
