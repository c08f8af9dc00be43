#include "navgw/gateway/state_file.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "navgw/gateway/atomic_file.hpp"

namespace navgw::gw {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// The last line of every state file: a file cut short (a copy, a file system without ordered writes)
// could still parse, with a number cut to fewer digits; without this line it is refused.
constexpr std::string_view kEndLine = "# end of the navgw state\n";

}  // namespace

std::optional<StoredState> read_state(const std::filesystem::path& file) {
  const auto refuse = [&](const std::string& reason) {
    throw ConfigError(fmt::format("{}: {}", file.string(), reason));
  };
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(file, ec);
  if (status.type() == std::filesystem::file_type::not_found) return std::nullopt;
  if (ec) refuse(fmt::format("cannot be read: {}", ec.message()));
  if (status.type() != std::filesystem::file_type::regular) refuse("is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) refuse(fmt::format("cannot be read: {}", ec.message()));
  if (size > kMaxStateFileBytes)
    refuse(fmt::format("is {} bytes, more than a state file's {}", size, kMaxStateFileBytes));
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || in.bad()) refuse(fmt::format("cannot be read: {}", std::generic_category().message(errno)));
  if (text.str().find_first_not_of(" \t\r\n") == std::string::npos) refuse("is empty");
  if (!text.str().ends_with(kEndLine))
    refuse(fmt::format("is truncated: its last line is not '{}'", kEndLine.substr(0, kEndLine.size() - 1)));
  toml::table t;
  try {
    t = toml::parse(text.str(), file.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: {}", file.string(), e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
  StoredState s;
  // lo/hi inclusive unless `open`.
  const auto get = [&](const char* key, double lo, double hi, bool open) {
    const std::optional<double> v = t[key].value<double>();
    if (!v) refuse(fmt::format("stored state: '{}' is missing or not a number", key));
    const bool inside = open ? (*v > lo && *v < hi) : (*v >= lo && *v <= hi);
    if (!std::isfinite(*v) || !inside)
      refuse(fmt::format("stored state: '{}' = {} is outside {}{}, {}{}", key, *v, open ? "(" : "[", lo, hi,
                         open ? ")" : "]"));
    return *v;
  };
  const PoseBounds& p = kPoseBounds;
  s.latitude_deg = get("latitude_deg", -p.latitude_deg, p.latitude_deg, true);
  s.longitude_deg = get("longitude_deg", -p.longitude_deg, p.longitude_deg, false);
  s.height_m = get("height_m", p.height_min_m, p.height_max_m, false);
  s.heading_deg = get("heading_deg", -p.heading_deg, p.heading_deg, false);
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

bool storable(const Solution& s) noexcept {
  const PoseBounds& p = kPoseBounds;
  const double lat_deg = s.lat_rad * kRadToDeg;
  const double lon_deg = s.lon_rad * kRadToDeg;
  const double heading_deg = s.heading_rad * kRadToDeg;
  // Written with 9, 3 and 4 decimals: a value at a bound stays inside it (NaN fails every comparison).
  return (s.mode == NavMode::kNavigating || s.mode == NavMode::kCoasting ||
          s.mode == NavMode::kDeadReckoning) &&
         (s.valid & kPositionValid) != 0 && (s.valid & kHeadingValid) != 0 &&
         (s.valid & kNumericalFault) == 0 && std::abs(lat_deg) < p.latitude_deg - 1e-9 &&
         std::abs(lon_deg) <= p.longitude_deg && s.h_m >= p.height_min_m && s.h_m <= p.height_max_m &&
         std::abs(heading_deg) <= p.heading_deg;
}

void write_state(const std::filesystem::path& file, const Solution& s) {
  AtomicFile f(file);
  std::ostream& out = f.stream();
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
  out << kEndLine;
  f.commit();
}

void check_state_file_writable(const std::filesystem::path& file) {
  const auto refuse = [&](const std::string& reason) {
    throw ConfigError(fmt::format("init.state_file = \"{}\": {}", file.string(), reason));
  };
  try {
    // What a writer killed mid-write left (one per kill), then a temporary file beside it, removed
    // again: the directory exists and takes new files.
    remove_temporaries(file);
    const AtomicFile probe(file);
  } catch (const std::system_error& e) {
    refuse(fmt::format("cannot be written: {}", e.code().message()));
  }
}

std::vector<std::string> apply_stored_state(Config& config) {
  if (config.init.source != InitSource::kStored || !config.init.state_file) return {};
  std::optional<StoredState> s;
  try {
    s = read_state(*config.init.state_file);
  } catch (const ConfigError& e) {
    return {fmt::format("state file not used: {}; starting from the configured [init] pose", e.what())};
  }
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
