#include "navgw/gateway/state_file.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <system_error>
#include <utility>

namespace navgw::gw {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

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
  if (const toml::table* cal = t["calibration"].as_table()) {
    // One value within its bound, else nullopt and a warning naming the key.
    const auto bounded = [&](const char* key, double value, double bound) -> std::optional<double> {
      if (std::isfinite(value) && std::abs(value) <= bound) return value;
      s.warnings.push_back(fmt::format("{}: stored calibration '{}' = {} is outside [-{}, {}]: ignored",
                                       file.string(), key, value, bound, bound));
      return std::nullopt;
    };
    const auto number = [&](const char* key) { return (*cal)[key].value<double>(); };
    const CalibrationBounds& b = kCalibrationBounds;
    if (const auto v = number("odo_scale_error"))
      s.calibration.odo_scale_error = bounded("calibration.odo_scale_error", *v, b.odo_scale_error);
    if (const auto v = number("mount_yaw_deg"))
      s.calibration.mount_yaw_rad = bounded("calibration.mount_yaw_deg", *v * kDegToRad, b.mount_yaw_rad);
    if (const toml::array* g = (*cal)["gyro_bias_dps"].as_array(); g != nullptr && g->size() == 3) {
      std::array<double, 3> bias{};
      bool ok = true;
      for (std::size_t i = 0; i < 3; ++i) {
        const std::optional<double> v = (*g)[i].value<double>();
        const std::optional<double> within =
            v ? bounded("calibration.gyro_bias_dps", *v * kDegToRad, b.gyro_bias_radps) : std::nullopt;
        ok = ok && within.has_value();
        bias[i] = within.value_or(0.0);
      }
      if (ok) s.calibration.gyro_bias_radps = bias;
    }
  }
  return s;
}

void write_state(const std::filesystem::path& file, const Solution& s) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::system_error(errno, std::generic_category(), tmp.string());
    out << fmt::format(
        "# navgw: last solution, read at start-up when [init] source = \"stored\"\n"
        "latitude_deg = {:.9f}\nlongitude_deg = {:.9f}\nheight_m = {:.3f}\nheading_deg = {:.4f}\n"
        "solution_time_s = {:.3f}\n",
        s.lat_rad * kRadToDeg, s.lon_rad * kRadToDeg, s.h_m, s.heading_rad * kRadToDeg, s.t_s);
    // The calibration only once a filter has learned it (CALIBRATION_VALID): a half-converged estimate
    // would be a worse start than none, and dead reckoning (also when it carries the solution behind an
    // unusable filter) estimates no odometer scale or mounting.
    if ((s.valid & kCalibrationValid) != 0 && s.filter != FilterKind::kDeadReckoning) {
      out << fmt::format(
          "\n# learned by the filter; each value is checked against a sanity bound when read\n"
          "[calibration]\nodo_scale_error = {:.6f}\nmount_yaw_deg = {:.4f}\n"
          "gyro_bias_dps = [{:.6f}, {:.6f}, {:.6f}]\n",
          s.odo_scale_error, s.mount_yaw_rad * kRadToDeg, s.gyro_bias_x_radps * kRadToDeg,
          s.gyro_bias_y_radps * kRadToDeg, s.gyro_bias_z_radps * kRadToDeg);
    }
    if (!out.flush()) throw std::system_error(errno, std::generic_category(), tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

std::vector<std::string> apply_stored_state(Config& config) {
  if (config.init.source != InitSource::kStored || !config.init.state_file) return {};
  std::optional<StoredState> s = read_state(*config.init.state_file);
  if (!s) return {};
  config.init.latitude_deg = s->latitude_deg;
  config.init.longitude_deg = s->longitude_deg;
  config.init.height_m = s->height_m;
  config.init.heading_deg = s->heading_deg;
  config.init.heading_configured = true;
  config.init.calibration = s->calibration;
  return std::move(s->warnings);
}

}  // namespace navgw::gw
