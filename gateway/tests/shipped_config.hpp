#pragma once
// The shipped example configurations (gateway/config/) as test inputs: read one, change it by text
// replacement (relative paths made absolute, keys switched), and write the variant next to the test's
// outputs, where load_config reads it.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace navgw::gw::test {

inline std::string shipped_config_text(const std::string& name) {
  std::ifstream in(std::string(NAVGW_SOURCE_DIR) + "/gateway/config/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces every occurrence of `from`; returns how many there were.
inline std::size_t replace_all(std::string& text, const std::string& from, const std::string& to) {
  std::size_t n = 0;
  for (std::size_t p = 0; (p = text.find(from, p)) != std::string::npos; p += to.size(), ++n)
    text.replace(p, from.size(), to);
  return n;
}

// vehicle_sensors.toml with the simulator's GNSS receiver (dbc/vehicle_sensors.dbc) mapped as an input.
inline void add_simulated_gnss(std::string& vehicle_sensors_text) {
  replace_all(vehicle_sensors_text, "[output]", R"([inputs.gnss]
bus = "vehicle"
latitude = "GNSS_POSITION.GNSS_LATITUDE"
longitude = "GNSS_POSITION.GNSS_LONGITUDE"
altitude = "GNSS_ALTITUDE.GNSS_ALTITUDE"
vel_n = "GNSS_VELOCITY.GNSS_VEL_N"
vel_e = "GNSS_VELOCITY.GNSS_VEL_E"
vel_d = "GNSS_VELOCITY.GNSS_VEL_D"
fix = "GNSS_ALTITUDE.GNSS_FIX_TYPE"
min_fix = 3

[output])");
}

// Writes `text` as NAVGW_TEST_OUTPUT_DIR/file_name and returns that path.
inline std::string write_test_config(const std::string& text, const std::string& file_name) {
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  const std::string path = std::string(NAVGW_TEST_OUTPUT_DIR) + "/" + file_name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace navgw::gw::test
