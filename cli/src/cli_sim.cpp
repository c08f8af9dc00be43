// `navgw sim`: the vehicle simulator. A scenario (built-in, a TOML file, or a Groves motion profile) becomes
// exact truth and sensor outputs (sim's trajectory.hpp, sensor_sim.hpp), which sim's frame_generator.hpp
// encodes into the frames of the bus contract dbc/vehicle_sensors.dbc (time base, latencies and signal
// conventions there); tools' sim_files.hpp writes them as a candump -L log, with the truth in the Groves
// layout beside it. This file reads the scenario and wires the options.
//
//   navgw sim [SCENARIO] [--scenario FILE.toml | --profile FILE.csv] [--grade G] [--seed N]
//             [--imu-rate HZ] [--truth-rate HZ] [--duration S] [--gnss] [--dbc FILE] [--out-log LOG]
//             [--interface NAME] [--start-time EPOCH_S] [--truth CSV] [--signals CSV] [--list]
//
// The truth and --signals rows are at start-time + t (t: seconds from the scenario start), on the log's
// time base, so `navgw replay --truth` compares without an offset.
//
// Scenario files (TOML; every key is checked, errors name the file, line and key path):
//   name = "my drive"
//   [start]    lat_deg, lon_deg (required), h_m, heading_deg, speed_mps, grade_percent
//   [vehicle]  wheelbase_m, track_front_m, track_rear_m, roll_deg_per_g, wheel_radius_m, steering_ratio
//   [[segment]] type = "straight" (distance_m | duration_s), "speed" (speed_kmh | speed_mps, accel_mps2),
//               "turn" (direction = "left" | "right", radius_m, angle_deg, transition_s), "stop"
//               (duration_s, park), "grade" (grade_percent, distance_m), "hill" (grade_percent,
//               length_m, transition_m)
//   [sensors]  grade = "industrial", gnss = true (or a [sensors.gnss] table)
//   [sensors.wheels]  radius_error_percent = [FL, FR, RL, RR], radius_common_sigma_percent,
//                     radius_individual_sigma_percent, pulses_per_revolution, speed_noise_mps,
//                     min_speed_mps; [[sensors.wheels.slip]] wheel = "FL", start_s, duration_s, slip_ratio
//   [sensors.baro]    qnh_hpa, drift_hpa_per_h, random_walk_pa_per_sqrt_s, noise_pa, bias_pa,
//                     geoid_height_m
//   [sensors.magnetometer] intensity_ut, inclination_deg, declination_deg, hard_iron_ut = [x, y, z],
//                     soft_iron = [[..], [..], [..]], noise_ut; [[sensors.magnetometer.anomaly]] start_s,
//                     duration_s, field_ned_ut = [n, e, d]
//   [sensors.gnss]    horizontal_sigma_m, vertical_sigma_m, velocity_sigma_mps, correlation_time_s,
//                     satellites; [[sensors.gnss.outage]] start_s, duration_s
//   [sensors.latency_ms] imu, esc, wheels, steering, gear, baro, magnetometer, gnss: each sensor's own
//                     delay from measurement to transmission (0..1000 ms, default 0), added to the bus
//                     latency: the frames carry the values of that much earlier
#include <fmt/format.h>

#include <toml++/toml.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/frame_generator.hpp"
#include "navgw/sim/scenarios.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/log_tools.hpp"
#include "navgw/tools/sim_files.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;
using nav::kRadToDeg;
using nav::SimStream;

constexpr double kMps_kmh = 3.6;

// ---------------------------------------------------------------------------------------------------------
// Scenario files

// One TOML table: keys are looked up by name and remembered, so that finish() can reject the others.
class TomlTable {
 public:
  TomlTable(const toml::table& table, std::string path, std::string file)
      : table_(table), path_(std::move(path)), file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::node& node, std::string_view key, std::string_view what) const {
    throw CliError(fmt::format("{}:{}: {}: {}", file_, node.source().begin.line, key_path(key), what));
  }
  [[noreturn]] void fail_here(std::string_view what) const {
    throw CliError(fmt::format("{}:{}: {}: {}", file_, table_.source().begin.line,
                               path_.empty() ? "(top level)" : path_, what));
  }
  [[nodiscard]] std::string key_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }
  [[nodiscard]] const toml::node* get(std::string_view key) {
    used_.emplace(key);
    return table_.get(key);
  }

  [[nodiscard]] double number(std::string_view key, double fallback) {
    const toml::node* n = get(key);
    return n != nullptr ? as_number(*n, key) : fallback;
  }
  [[nodiscard]] std::optional<double> maybe_number(std::string_view key) {
    const toml::node* n = get(key);
    return n != nullptr ? std::optional<double>(as_number(*n, key)) : std::nullopt;
  }
  [[nodiscard]] double required_number(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) fail_here(fmt::format("missing required key '{}'", key));
    return as_number(*n, key);
  }
  [[nodiscard]] bool boolean(std::string_view key, bool fallback) {
    const toml::node* n = get(key);
    if (n == nullptr) return fallback;
    if (const auto* b = n->as_boolean()) return b->get();
    fail(*n, key, "expected true or false");
  }
  [[nodiscard]] std::optional<std::string> string(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (const auto* s = n->as_string()) return s->get();
    fail(*n, key, "expected a string");
  }
  template <class E>
  [[nodiscard]] std::optional<E> choice(std::string_view key,
                                        std::initializer_list<std::pair<std::string_view, E>> options) {
    const std::optional<std::string> text = string(key);
    if (!text) return std::nullopt;
    std::string names;
    for (const auto& [name, value] : options) {
      if (*text == name) return value;
      names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", name);
    }
    fail(*table_.get(key), key, fmt::format("expected one of {}, found \"{}\"", names, *text));
  }
  template <std::size_t N>
  [[nodiscard]] std::optional<std::array<double, N>> numbers(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != N) fail(*n, key, fmt::format("expected an array of {} numbers", N));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i)
      out[i] = as_number(*a->get(i), fmt::format("{}[{}]", key, i));
    return out;
  }
  [[nodiscard]] std::optional<TomlTable> table(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    const toml::table* t = n->as_table();
    if (t == nullptr) fail(*n, key, "expected a table");
    return TomlTable(*t, key_path(key), file_);
  }
  // An array of tables ([[key]] sections), each handed to `each` with its index.
  template <class F>
  void tables(std::string_view key, F&& each) {
    const toml::node* n = get(key);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(*n, key, fmt::format("expected [[{}]] tables", key));
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::table* t = a->get(i)->as_table();
      if (t == nullptr) fail(*a->get(i), fmt::format("{}[{}]", key, i), "expected a table");
      TomlTable item(*t, fmt::format("{}[{}]", key_path(key), i), file_);
      each(item, i);
      item.finish();
    }
  }
  [[nodiscard]] std::uint32_t line() const { return table_.source().begin.line; }

  void finish() const {
    for (const auto& [key, node] : table_) {
      if (used_.count(std::string(key.str())) == 0) {
        throw CliError(
            fmt::format("{}:{}: {}: unknown key", file_, key.source().begin.line, key_path(key.str())));
      }
    }
  }

 private:
  [[nodiscard]] double as_number(const toml::node& n, std::string_view key) const {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    if (const auto* f = n.as_floating_point(); f != nullptr && std::isfinite(f->get())) return f->get();
    fail(n, key, "expected a finite number");
  }

  const toml::table& table_;
  std::string path_;
  std::string file_;
  std::set<std::string, std::less<>> used_;
};

// Each sensor's delay from measurement to transmission (scenario [sensors.latency_ms]).
struct SensorLatencies {
  double imu_s = 0.0, esc_s = 0.0, wheels_s = 0.0, steering_s = 0.0, gear_s = 0.0, baro_s = 0.0,
         magnetometer_s = 0.0, gnss_s = 0.0;
};

struct Scenario {
  std::string name;
  SensorLatencies latency;
  std::optional<nav::SegmentTrajectory> segments;
  std::optional<nav::ProfileTrajectory> profile;
  nav::ImuGrade grade = nav::ImuGrade::kIndustrial;
  nav::SimulatorConfig sensors;
  bool gnss = false;
};

// Appends the segment(s) of one [[segment]] table: a hill expands into five (nav::append_hill).
void read_segment(TomlTable& t, std::vector<nav::Segment>& out) {
  enum class Type { kStraight, kSpeed, kTurn, kStop, kGrade, kHill };
  const std::optional<Type> type = t.choice<Type>("type", {{"straight", Type::kStraight},
                                                           {"speed", Type::kSpeed},
                                                           {"turn", Type::kTurn},
                                                           {"stop", Type::kStop},
                                                           {"grade", Type::kGrade},
                                                           {"hill", Type::kHill}});
  if (!type) t.fail_here("missing required key 'type'");
  switch (*type) {
    case Type::kStraight:
      out.emplace_back(nav::StraightSegment{t.number("distance_m", 0.0), t.number("duration_s", 0.0)});
      return;
    case Type::kSpeed: {
      const std::optional<double> kmh = t.maybe_number("speed_kmh");
      const std::optional<double> mps = t.maybe_number("speed_mps");
      if (kmh.has_value() == mps.has_value()) t.fail_here("give exactly one of speed_kmh and speed_mps");
      out.emplace_back(nav::SpeedSegment{mps ? *mps : *kmh / kMps_kmh, t.required_number("accel_mps2")});
      return;
    }
    case Type::kTurn: {
      const std::optional<nav::TurnDirection> d = t.choice<nav::TurnDirection>(
          "direction", {{"left", nav::TurnDirection::kLeft}, {"right", nav::TurnDirection::kRight}});
      if (!d) t.fail_here("missing required key 'direction'");
      out.emplace_back(nav::TurnSegment{*d, t.required_number("radius_m"),
                                        t.required_number("angle_deg") * kDegToRad,
                                        t.number("transition_s", 0.0)});
      return;
    }
    case Type::kStop:
      out.emplace_back(nav::StopSegment{t.required_number("duration_s"), t.boolean("park", false)});
      return;
    case Type::kGrade:
      out.emplace_back(
          nav::GradeSegment{t.required_number("grade_percent") / 100.0, t.required_number("distance_m")});
      return;
    case Type::kHill: {
      const double grade = t.required_number("grade_percent") / 100.0;
      const double length = t.required_number("length_m");
      const double transition = t.required_number("transition_m");
      if (!(transition > 0.0 && length > 4.0 * transition))
        t.fail_here("a hill needs length_m > 4 transition_m > 0");
      nav::append_hill(out, grade, length, transition);
      return;
    }
  }
}

void read_wheels(TomlTable& t, nav::WheelSensorConfig& w) {
  if (auto e = t.numbers<4>("radius_error_percent")) {
    for (std::size_t i = 0; i < 4; ++i)
      w.radius_error_rel[i] = (*e)[i] / 100.0;
  }
  w.radius_error_common_sigma_rel =
      t.number("radius_common_sigma_percent", w.radius_error_common_sigma_rel * 100.0) / 100.0;
  w.radius_error_individual_sigma_rel =
      t.number("radius_individual_sigma_percent", w.radius_error_individual_sigma_rel * 100.0) / 100.0;
  const double teeth = t.number("pulses_per_revolution", w.pulses_per_revolution);
  if (!(teeth >= 1.0 && teeth <= 1000.0 && teeth == std::floor(teeth))) {
    t.fail(*t.get("pulses_per_revolution"), "pulses_per_revolution", "expected an integer 1..1000");
  }
  w.pulses_per_revolution = static_cast<std::uint32_t>(teeth);
  w.speed_noise_sigma_mps = t.number("speed_noise_mps", w.speed_noise_sigma_mps);
  w.min_speed_mps = t.number("min_speed_mps", w.min_speed_mps);
  t.tables("slip", [&](TomlTable& s, std::size_t) {
    const std::optional<nav::WheelPosition> wheel =
        s.choice<nav::WheelPosition>("wheel", {{"FL", nav::WheelPosition::kFrontLeft},
                                               {"FR", nav::WheelPosition::kFrontRight},
                                               {"RL", nav::WheelPosition::kRearLeft},
                                               {"RR", nav::WheelPosition::kRearRight}});
    if (!wheel) s.fail_here("missing required key 'wheel'");
    w.slip_events.push_back({*wheel, s.required_number("start_s"), s.required_number("duration_s"),
                             s.required_number("slip_ratio")});
  });
}

void read_sensors(TomlTable& t, Scenario& s) {
  // `gnss = true` switches the receiver on with default errors; a [sensors.gnss] table (the same TOML key)
  // switches it on with its own.
  const toml::node* gnss_node = t.get("gnss");
  const bool gnss_table = gnss_node != nullptr && gnss_node->is_table();
  s.gnss = gnss_table || t.boolean("gnss", s.gnss);
  nav::SimulatorConfig& c = s.sensors;
  if (auto w = t.table("wheels")) {
    read_wheels(*w, c.wheels);
    w->finish();
  }
  if (auto b = t.table("baro")) {
    c.baro.sea_level_pressure_pa = b->number("qnh_hpa", c.baro.sea_level_pressure_pa / 100.0) * 100.0;
    c.baro.weather_drift_pa_per_s = b->number("drift_hpa_per_h", c.baro.weather_drift_pa_per_s * 36.0) / 36.0;
    c.baro.weather_random_walk_pa_per_sqrt_s =
        b->number("random_walk_pa_per_sqrt_s", c.baro.weather_random_walk_pa_per_sqrt_s);
    c.baro.noise_sigma_pa = b->number("noise_pa", c.baro.noise_sigma_pa);
    c.baro.bias_pa = b->number("bias_pa", c.baro.bias_pa);
    c.baro.geoid_height_m = b->number("geoid_height_m", c.baro.geoid_height_m);
    b->finish();
  }
  if (auto m = t.table("magnetometer")) {
    nav::MagnetometerSensorConfig& mag = c.magnetometer;
    mag.earth.field_strength = m->number("intensity_ut", mag.earth.field_strength);
    mag.earth.inclination_rad =
        m->number("inclination_deg", mag.earth.inclination_rad * kRadToDeg) * kDegToRad;
    mag.earth.declination_rad =
        m->number("declination_deg", mag.earth.declination_rad * kRadToDeg) * kDegToRad;
    if (auto h = m->numbers<3>("hard_iron_ut")) mag.hard_iron = nav::Vec3((*h)[0], (*h)[1], (*h)[2]);
    if (const toml::node* n = m->get("soft_iron")) {
      const toml::array* rows = n->as_array();
      if (rows == nullptr || rows->size() != 3) m->fail(*n, "soft_iron", "expected 3 rows of 3 numbers");
      for (std::size_t r = 0; r < 3; ++r) {
        const toml::array* row = rows->get(r)->as_array();
        if (row == nullptr || row->size() != 3) m->fail(*n, "soft_iron", "expected 3 rows of 3 numbers");
        for (std::size_t k = 0; k < 3; ++k) {
          const std::optional<double> v = row->get(k)->value<double>();
          if (!v || !std::isfinite(*v)) m->fail(*n, "soft_iron", "expected 3 rows of 3 numbers");
          mag.soft_iron(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = *v;
        }
      }
    }
    mag.noise_sigma = m->number("noise_ut", mag.noise_sigma);
    m->tables("anomaly", [&](TomlTable& a, std::size_t) {
      const std::optional<std::array<double, 3>> f = a.numbers<3>("field_ned_ut");
      if (!f) a.fail_here("missing required key 'field_ned_ut'");
      mag.anomalies.push_back({a.required_number("start_s"), a.required_number("duration_s"),
                               nav::Vec3((*f)[0], (*f)[1], (*f)[2])});
    });
    m->finish();
  }
  if (auto l = t.table("latency_ms")) {
    const auto ms = [&](std::string_view key, double& out_s) {
      const double v = l->number(key, 0.0);
      if (!(v >= 0.0 && v <= 1000.0)) l->fail(*l->get(key), key, "expected 0..1000 ms");
      out_s = v * 1e-3;
    };
    SensorLatencies& d = s.latency;
    ms("imu", d.imu_s);
    ms("esc", d.esc_s);
    ms("wheels", d.wheels_s);
    ms("steering", d.steering_s);
    ms("gear", d.gear_s);
    ms("baro", d.baro_s);
    ms("magnetometer", d.magnetometer_s);
    ms("gnss", d.gnss_s);
    l->finish();
  }
  if (auto g = gnss_table ? t.table("gnss") : std::nullopt) {
    nav::GnssSensorConfig& gnss = c.gnss;
    gnss.horizontal_sigma_m = g->number("horizontal_sigma_m", gnss.horizontal_sigma_m);
    gnss.vertical_sigma_m = g->number("vertical_sigma_m", gnss.vertical_sigma_m);
    gnss.velocity_sigma_mps = g->number("velocity_sigma_mps", gnss.velocity_sigma_mps);
    gnss.correlation_time_s = g->number("correlation_time_s", gnss.correlation_time_s);
    const double sats = g->number("satellites", gnss.satellites);
    if (!(sats >= 0.0 && sats <= 63.0)) g->fail(*g->get("satellites"), "satellites", "expected 0..63");
    gnss.satellites = static_cast<std::uint8_t>(sats);
    g->tables("outage", [&](TomlTable& o, std::size_t) {
      gnss.outages.push_back({o.required_number("start_s"), o.required_number("duration_s")});
    });
    g->finish();
  }
}

Scenario load_scenario_file(const std::string& path, std::optional<nav::ImuGrade> cli_grade) {
  toml::table root_table;
  try {
    root_table = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw CliError(
        fmt::format("{}:{}:{}: {}", path, e.source().begin.line, e.source().begin.column, e.description()));
  }
  TomlTable root(root_table, "", path);
  Scenario s;
  s.name = root.string("name").value_or(std::filesystem::path(path).stem().string());
  std::optional<TomlTable> sensors = root.table("sensors");
  const std::optional<nav::ImuGrade> file_grade =
      sensors ? sensors->choice<nav::ImuGrade>("grade", {{"consumer", nav::ImuGrade::kConsumer},
                                                         {"industrial", nav::ImuGrade::kIndustrial},
                                                         {"tactical", nav::ImuGrade::kTactical},
                                                         {"navigation", nav::ImuGrade::kNavigation},
                                                         {"esc", nav::ImuGrade::kAutomotiveEsc}})
              : std::nullopt;
  s.grade = cli_grade.value_or(file_grade.value_or(nav::ImuGrade::kIndustrial));
  s.sensors = nav::default_simulator_config(s.grade);

  nav::TrajectorySpec spec;
  std::optional<TomlTable> start = root.table("start");
  if (!start) root.fail_here("missing required table [start]");
  spec.start.pos.lat_rad = start->required_number("lat_deg") * kDegToRad;
  spec.start.pos.lon_rad = start->required_number("lon_deg") * kDegToRad;
  spec.start.pos.h_m = start->number("h_m", 0.0);
  spec.start.heading_rad = start->number("heading_deg", 0.0) * kDegToRad;
  spec.start.speed_mps = start->number("speed_mps", 0.0);
  spec.start.grade = start->number("grade_percent", 0.0) / 100.0;
  start->finish();
  spec.vehicle.geometry = {2.7, 1.6, 1.6};
  spec.vehicle.roll_per_lateral_accel_rad_per_mps2 = 4.0 * kDegToRad / 9.80665;
  if (std::optional<TomlTable> v = root.table("vehicle")) {
    nav::VehicleGeometry& g = spec.vehicle.geometry;
    g.wheelbase_m = v->number("wheelbase_m", g.wheelbase_m);
    g.track_front_m = v->number("track_front_m", g.track_front_m);
    g.track_rear_m = v->number("track_rear_m", g.track_rear_m);
    spec.vehicle.roll_per_lateral_accel_rad_per_mps2 =
        v->number("roll_deg_per_g", spec.vehicle.roll_per_lateral_accel_rad_per_mps2 * 9.80665 * kRadToDeg) *
        kDegToRad / 9.80665;
    s.sensors.wheels.nominal_radius_m = v->number("wheel_radius_m", s.sensors.wheels.nominal_radius_m);
    s.sensors.steering.steering_ratio = v->number("steering_ratio", s.sensors.steering.steering_ratio);
    v->finish();
  }
  std::vector<std::uint32_t> segment_lines;  // the source line of each spec segment, for build errors
  root.tables("segment", [&](TomlTable& t, std::size_t) {
    read_segment(t, spec.segments);
    segment_lines.resize(spec.segments.size(), t.line());
  });
  if (sensors) {
    read_sensors(*sensors, s);
    sensors->finish();
  }
  root.finish();
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  if (!built.ok()) {
    const std::size_t i = built.error->segment;
    throw CliError(i < segment_lines.size()
                       ? fmt::format("{}:{}: segment: {}", path, segment_lines[i], built.error->message)
                       : fmt::format("{}: {}", path, built.error->message));
  }
  s.segments = std::move(built.trajectory);
  return s;
}

Scenario load_profile(const std::string& path, std::optional<nav::ImuGrade> cli_grade) {
  const TrajectoryLoad load = load_trajectory_csv(path);
  if (!load.ok()) throw CliError(load.error->to_string(path));
  std::vector<nav::GrovesRow> rows;
  rows.reserve(load.points.size());
  for (const TrajectoryPoint& p : load.points) {
    rows.push_back({p.t_s, p.lat_rad * kRadToDeg, p.lon_rad * kRadToDeg, p.h_m, p.vn_mps, p.ve_mps, p.vd_mps,
                    p.roll_rad * kRadToDeg, p.pitch_rad * kRadToDeg, p.yaw_rad * kRadToDeg});
  }
  nav::ProfileBuildResult built = nav::ProfileTrajectory::build(rows, nav::VehicleModel{});
  if (!built.ok())
    throw CliError(fmt::format("{}: row {}: {}", path, built.error->row + 1, built.error->message));
  Scenario s;
  s.name = std::filesystem::path(path).filename().string();
  s.profile = std::move(built.trajectory);
  s.grade = cli_grade.value_or(nav::ImuGrade::kIndustrial);
  s.sensors = nav::default_simulator_config(s.grade);
  return s;
}

Scenario load_builtin(const std::string& name, std::optional<nav::ImuGrade> cli_grade) {
  std::optional<nav::TrajectorySpec> spec = nav::builtin_scenario(name);
  if (!spec) {
    std::string names;
    for (std::string_view n : nav::builtin_scenario_names())
      names += fmt::format("{}{}", names.empty() ? "" : ", ", n);
    throw CliError(fmt::format(
        "unknown scenario '{}' (built-in: {}; or --scenario FILE.toml, --profile FILE.csv)", name, names));
  }
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(*spec);
  if (!built.ok()) throw CliError(fmt::format("scenario {}: {}", name, built.error->message));
  Scenario s;
  s.name = name;
  s.segments = std::move(built.trajectory);
  s.grade = cli_grade.value_or(nav::ImuGrade::kIndustrial);
  s.sensors = nav::default_simulator_config(s.grade);
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// The run: frame_generator.hpp encodes the drive, sim_files.hpp writes it

struct SimArgs {
  std::string scenario = "urban";
  std::string scenario_file;
  std::string profile;
  std::string grade;
  std::uint64_t seed = 1;
  double imu_rate_hz = 0.0;
  double truth_rate_hz = 100.0;
  double duration_s = 0.0;
  bool gnss = false;
  std::string dbc = "dbc/vehicle_sensors.dbc";
  std::string out_log;
  std::string interface = "can0";
  std::string start_time = "1700000000";
  std::string truth;
  std::string signals;
  bool list = false;
};

std::int64_t period_ns_from_rate(double rate_hz, std::string_view option) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw CliError(fmt::format("{}: must be positive", option));
  const double ns = 1e9 / rate_hz;
  if (std::abs(ns - std::round(ns)) > 1e-6 * ns) {
    throw CliError(fmt::format("{} {}: the period must be a whole number of nanoseconds", option, rate_hz));
  }
  return std::llround(ns);
}

void list_scenarios() {
  for (std::string_view name : nav::builtin_scenario_names()) {
    const nav::TrajectoryBuildResult r = nav::SegmentTrajectory::build(*nav::builtin_scenario(name));
    fmt::print("{:<8} {:6.1f} s {:8.0f} m\n", name, r.trajectory->end_time_s(),
               r.trajectory->path_length_m());
  }
}

// The generator's configuration from the scenario and the options; the rates' errors name the options.
nav::FrameGeneratorConfig generator_config(const Scenario& scenario, const SimArgs& a,
                                           std::int64_t start_ns) {
  nav::FrameGeneratorConfig c;
  c.sensors = scenario.sensors;
  if (a.duration_s > 0.0) c.sensors.max_duration_s = a.duration_s;
  c.imu_grade = scenario.grade;
  c.seed = a.seed;
  c.start_ns = start_ns;
  c.imu_period_ns = a.imu_rate_hz > 0.0 ? period_ns_from_rate(a.imu_rate_hz, "--imu-rate") : 0;
  c.truth_period_ns = a.truth.empty() ? 0 : period_ns_from_rate(a.truth_rate_hz, "--truth-rate");
  c.gnss = a.gnss || scenario.gnss;
  const SensorLatencies& l = scenario.latency;
  const auto latency = [&](SimStream s) -> double& { return c.sensor_latency_s[nav::stream_index(s)]; };
  latency(SimStream::kImu) = l.imu_s;
  latency(SimStream::kEsc) = l.esc_s;
  latency(SimStream::kWheels) = l.wheels_s;
  latency(SimStream::kSteering) = l.steering_s;
  latency(SimStream::kGear) = l.gear_s;
  latency(SimStream::kBaro) = l.baro_s;
  latency(SimStream::kMagnetometer) = l.magnetometer_s;
  latency(SimStream::kGnss) = l.gnss_s;
  return c;
}

void print_summary(const SimArgs& a, const Scenario& scenario, const nav::FrameGeneratorSummary& s,
                   const SimFiles& files, double wall_s) {
  std::string saturated;  // "MESSAGE count, ..." of the values clamped to their signal's range
  for (const nav::MessageSaturation& m : s.saturated)
    saturated += fmt::format("{}{} {}", saturated.empty() ? "" : ", ", m.message, m.values);
  fmt::print(stderr, "navgw sim: scenario {} ({:.1f} s, {:.0f} m), {} IMU, seed {}\n", scenario.name,
             s.simulated_s, s.distance_m, nav::imu_grade_name(scenario.grade), a.seed);
  fmt::print(
      stderr, "  {} frames{}{}{}\n", s.frames,
      a.out_log.empty() ? std::string(" (no --out-log)")
                        : fmt::format(" on {} -> {}", a.interface, a.out_log),
      a.truth.empty() ? std::string() : fmt::format("; truth {} rows -> {}", files.truth_rows(), a.truth),
      saturated.empty() ? std::string()
                        : fmt::format("; values saturated at their signal range: {}", saturated));
  fmt::print(stderr, "  {:.1f} s of drive in {:.2f} s: {:.0f} s of drive per second\n", s.simulated_s, wall_s,
             s.simulated_s / std::max(wall_s, 1e-9));
}

void run_sim(const SimArgs& a) {
  if (a.list) {
    list_scenarios();
    return;
  }
  std::optional<nav::ImuGrade> cli_grade;
  if (!a.grade.empty()) cli_grade = nav::parse_imu_grade(a.grade);  // CLI::IsMember checked it
  if (!a.scenario_file.empty() && !a.profile.empty())
    throw CliError("give --scenario or --profile, not both");
  Scenario scenario = !a.scenario_file.empty() ? load_scenario_file(a.scenario_file, cli_grade)
                      : !a.profile.empty()     ? load_profile(a.profile, cli_grade)
                                               : load_builtin(a.scenario, cli_grade);
  if (a.interface.empty() || a.interface.size() > can::kMaxInterfaceNameLen) {
    throw CliError(
        fmt::format("--interface '{}': 1 to {} characters", a.interface, can::kMaxInterfaceNameLen));
  }
  const std::optional<std::int64_t> start_ns = parse_seconds_ns(a.start_time);
  if (!start_ns) throw CliError(fmt::format("--start-time '{}': not a number of seconds", a.start_time));

  const nav::FrameGenerator generator(load_dbc_or_throw(a.dbc), a.dbc);
  const nav::FrameGeneratorConfig config = generator_config(scenario, a, *start_ns);
  SimFiles files({a.out_log, a.interface, a.truth, a.signals});
  std::optional<nav::TrajectorySampler> sampler;
  if (scenario.segments) sampler.emplace(*scenario.segments);
  nav::TruthSource& truth_source = sampler ? static_cast<nav::TruthSource&>(*sampler) : *scenario.profile;

  const auto wall_start = std::chrono::steady_clock::now();
  const nav::FrameGeneratorSummary summary = generator.run(truth_source, config, files);
  if (summary.no_truth_at_s) {
    throw CliError(
        fmt::format("{}: no profile row at t = {} s: every sensor period must be a multiple of the "
                    "profile's time step",
                    scenario.name, *summary.no_truth_at_s));
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  files.finish();
  print_summary(a, scenario, summary, files, wall_s);
}

}  // namespace

void add_sim_commands(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* sim = app.add_subcommand(
      "sim",
      "Vehicle simulator: scenario -> exact truth + sensor frames (dbc/vehicle_sensors.dbc) as candump -L");
  sim->add_option("scenario", a->scenario, "built-in scenario: urban (default), highway, parking, figure8");
  sim->add_option("--scenario", a->scenario_file,
                  "scenario file (TOML: [start], [vehicle], [[segment]], [sensors])");
  sim->add_option("--profile", a->profile,
                  "Groves motion profile CSV (t,lat_deg,...,yaw_deg; header optional)");
  sim->add_flag("--list", a->list, "list the built-in scenarios and exit");
  sim->add_option("--grade", a->grade, "IMU grade: consumer, industrial (default), tactical, navigation, esc")
      ->check(CLI::IsMember({"consumer", "industrial", "tactical", "navigation", "esc"}));
  sim->add_option("--seed", a->seed, "random seed of every sensor error (default 1; printed)");
  sim->add_option("--imu-rate", a->imu_rate_hz, "IMU output rate in Hz (default: the DBC's IMU_RATES cycle)");
  sim->add_option("--truth-rate", a->truth_rate_hz, "truth CSV rate in Hz (default 100)");
  sim->add_option("--duration", a->duration_s, "stop after this many seconds of drive")
      ->check(CLI::PositiveNumber);
  sim->add_flag("--gnss", a->gnss, "add the GNSS receiver (GNSS_POSITION, GNSS_ALTITUDE, GNSS_VELOCITY)");
  sim->add_option("--dbc", a->dbc, "the bus contract (default dbc/vehicle_sensors.dbc)");
  sim->add_option("--out-log", a->out_log, "candump -L log of the sensor frames");
  sim->add_option("--interface", a->interface, "interface name in the log (default can0)");
  sim->add_option("--start-time", a->start_time,
                  "log time of the scenario start, seconds since 1970 (default 1700000000)");
  sim->add_option("--truth", a->truth,
                  "truth CSV: t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg");
  sim->add_option("--signals", a->signals,
                  "CSV t,message,signal,value of every value encoded (before quantization)");
  sim->callback([a] { run_sim(*a); });
}

}  // namespace navgw::gw
