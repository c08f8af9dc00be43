#include "navgw/gateway/state_file.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <system_error>

namespace navgw::gw {

std::optional<StoredState> read_state(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  toml::table t;
  try {
    t = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: {}", file.string(), e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
  StoredState s;
  const auto get = [&](const char* key, double lo, double hi) {
    const std::optional<double> v = t[key].value<double>();
    if (!v || !std::isfinite(*v) || *v < lo || *v > hi)
      throw ConfigError(
          fmt::format("{}: stored state: '{}' missing or outside [{}, {}]", file.string(), key, lo, hi));
    return *v;
  };
  s.latitude_deg = get("latitude_deg", -90, 90);
  s.longitude_deg = get("longitude_deg", -180, 180);
  s.height_m = get("height_m", -1000, 20000);
  s.heading_deg = get("heading_deg", -360, 360);
  return s;
}

void write_state(const std::filesystem::path& file, const Solution& s) {
  constexpr double kRadToDeg = 180.0 / std::numbers::pi;
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::system_error(errno, std::generic_category(), tmp.string());
    out << fmt::format(
        "# navgw: last solution, read at start-up when [init] source = \"stored\"\n"
        "latitude_deg = {:.9f}\nlongitude_deg = {:.9f}\nheight_m = {:.3f}\nheading_deg = {:.4f}\n"
        "solution_time_s = {:.3f}\n",
        s.lat_rad * kRadToDeg, s.lon_rad * kRadToDeg, s.h_m, s.heading_rad * kRadToDeg, s.t_s);
    if (!out.flush()) throw std::system_error(errno, std::generic_category(), tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

void apply_stored_state(Config& config) {
  if (config.init.source != InitSource::kStored || !config.init.state_file) return;
  if (const std::optional<StoredState> s = read_state(*config.init.state_file)) {
    config.init.latitude_deg = s->latitude_deg;
    config.init.longitude_deg = s->longitude_deg;
    config.init.height_m = s->height_m;
    config.init.heading_deg = s->heading_deg;
  }
}

}  // namespace navgw::gw
