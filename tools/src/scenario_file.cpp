// Scenarios for `navgw sim` (scenario_file.hpp): TOML scenario files through the gateway's TOML reader,
// Groves profiles, built-in scenarios.
#include "navgw/tools/scenario_file.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "navgw/gateway/toml_reader.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/scenarios.hpp"
#include "navgw/tools/input_error.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;
using nav::kRadToDeg;

constexpr double kMps_kmh = 3.6;

// Grade, error profile and true-grade factor: each the option's, else the file's, else industrial,
// matched, 1.
void resolve_errors(Scenario& s, const ScenarioOverrides& options, const ScenarioOverrides& file = {}) {
  s.grade = options.grade.value_or(file.grade.value_or(nav::ImuGrade::kIndustrial));
  s.errors = options.errors.value_or(file.errors.value_or(nav::ErrorProfile::kMatched));
  s.true_grade_factor = options.true_grade_factor.value_or(file.true_grade_factor.value_or(1.0));
}

// The sensors of `s.grade` with `s.errors` and `s.true_grade_factor` applied (error_profiles.hpp).
// Throws InputError naming --errors for the mismatched profile of a grade without one.
void set_sensors(Scenario& s) {
  s.sensors = nav::default_simulator_config(s.grade);
  if (!nav::apply_error_profile(s.sensors, s.grade, s.errors)) {
    throw InputError(
        fmt::format("--errors {}: the profile is defined for the consumer and industrial grades, not {}",
                    nav::error_profile_name(s.errors), nav::imu_grade_name(s.grade)));
  }
  nav::scale_imu_errors(s.sensors, s.true_grade_factor);
}

nav::Vec3 vec3(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

// Appends the segment(s) of one [[segment]] table: a hill expands into five (nav::append_hill).
void read_segment(TomlTable& t, std::vector<nav::Segment>& out) {
  enum class Type { kStraight, kSpeed, kTurn, kStop, kGrade, kHill };
  const Type type = t.req_choice<Type>("type", {{"straight", Type::kStraight},
                                                {"speed", Type::kSpeed},
                                                {"turn", Type::kTurn},
                                                {"stop", Type::kStop},
                                                {"grade", Type::kGrade},
                                                {"hill", Type::kHill}});
  switch (type) {
    case Type::kStraight:
      out.emplace_back(
          nav::StraightSegment{t.opt_number("distance_m", 0.0), t.opt_number("duration_s", 0.0)});
      return;
    case Type::kSpeed: {
      const std::optional<double> kmh = t.maybe_number("speed_kmh");
      const std::optional<double> mps = t.maybe_number("speed_mps");
      if (kmh.has_value() == mps.has_value()) t.fail_here("give exactly one of speed_kmh and speed_mps");
      out.emplace_back(nav::SpeedSegment{mps ? *mps : *kmh / kMps_kmh, t.req_number("accel_mps2")});
      return;
    }
    case Type::kTurn: {
      const nav::TurnDirection d = t.req_choice<nav::TurnDirection>(
          "direction", {{"left", nav::TurnDirection::kLeft}, {"right", nav::TurnDirection::kRight}});
      out.emplace_back(nav::TurnSegment{d, t.req_number("radius_m"), t.req_number("angle_deg") * kDegToRad,
                                        t.opt_number("transition_s", 0.0)});
      return;
    }
    case Type::kStop:
      out.emplace_back(nav::StopSegment{t.req_number("duration_s"), t.opt_bool("park", false)});
      return;
    case Type::kGrade:
      out.emplace_back(nav::GradeSegment{t.req_number("grade_percent") / 100.0, t.req_number("distance_m")});
      return;
    case Type::kHill: {
      const double grade = t.req_number("grade_percent") / 100.0;
      const double length = t.req_number("length_m");
      const double transition = t.req_number("transition_m");
      if (!(transition > 0.0 && length > 4.0 * transition))
        t.fail_here("a hill needs length_m > 4 transition_m > 0");
      nav::append_hill(out, grade, length, transition);
      return;
    }
  }
}

void read_wheels(TomlTable& t, nav::WheelSensorConfig& w) {
  if (auto e = t.maybe_numbers<4>("radius_error_percent")) {
    for (std::size_t i = 0; i < 4; ++i)
      w.radius_error_rel[i] = (*e)[i] / 100.0;
  }
  w.radius_error_common_sigma_rel =
      t.opt_number("radius_common_sigma_percent", w.radius_error_common_sigma_rel * 100.0) / 100.0;
  w.radius_error_individual_sigma_rel =
      t.opt_number("radius_individual_sigma_percent", w.radius_error_individual_sigma_rel * 100.0) / 100.0;
  w.radius_speed_coeff_s2pm2 = t.opt_number("radius_speed_coeff_s2pm2", w.radius_speed_coeff_s2pm2);
  w.radius_load_coeff_s2pm = t.opt_number("radius_load_coeff_s2pm", w.radius_load_coeff_s2pm);
  const double teeth = t.opt_number("pulses_per_revolution", w.pulses_per_revolution);
  if (!(teeth >= 1.0 && teeth <= 1000.0 && teeth == std::floor(teeth))) {
    t.fail_at("pulses_per_revolution", "expected an integer 1..1000");
  }
  w.pulses_per_revolution = static_cast<std::uint32_t>(teeth);
  w.speed_noise_sigma_mps = t.opt_number("speed_noise_mps", w.speed_noise_sigma_mps);
  w.min_speed_mps = t.opt_number("min_speed_mps", w.min_speed_mps);
  t.tables("slip", [&](TomlTable& s) {
    const nav::WheelPosition wheel =
        s.req_choice<nav::WheelPosition>("wheel", {{"FL", nav::WheelPosition::kFrontLeft},
                                                   {"FR", nav::WheelPosition::kFrontRight},
                                                   {"RL", nav::WheelPosition::kRearLeft},
                                                   {"RR", nav::WheelPosition::kRearRight}});
    w.slip_events.push_back(
        {wheel, s.req_number("start_s"), s.req_number("duration_s"), s.req_number("slip_ratio")});
  });
}

void read_sensors(TomlTable& t, Scenario& s) {
  // `gnss = true` switches the receiver on with default errors; a [sensors.gnss] table (the same TOML key)
  // switches it on with its own.
  const bool gnss_table = t.has_table("gnss");
  s.gnss = gnss_table || t.opt_bool("gnss", s.gnss);
  nav::SimulatorConfig& c = s.sensors;
  if (auto imu = t.sub("imu")) {
    nav::ImuUnmodelledErrors& u = c.imu_unmodelled;
    if (auto m = imu->maybe_numbers<3>("mounting_deg"))
      u.mounting = {(*m)[0] * kDegToRad, (*m)[1] * kDegToRad, (*m)[2] * kDegToRad};
    if (auto l = imu->maybe_numbers<3>("lever_arm_m")) u.lever_arm_v_m = vec3(*l);
    u.quantization_carry = imu->opt_bool("quantization_carry", u.quantization_carry);
    imu->finish();
  }
  if (auto w = t.sub("wheels")) {
    read_wheels(*w, c.wheels);
    w->finish();
  }
  if (auto b = t.sub("baro")) {
    c.baro.sea_level_pressure_pa = b->opt_number("qnh_hpa", c.baro.sea_level_pressure_pa / 100.0) * 100.0;
    c.baro.weather_drift_pa_per_s =
        b->opt_number("drift_hpa_per_h", c.baro.weather_drift_pa_per_s * 36.0) / 36.0;
    c.baro.weather_random_walk_pa_per_sqrt_s =
        b->opt_number("random_walk_pa_per_sqrt_s", c.baro.weather_random_walk_pa_per_sqrt_s);
    c.baro.noise_sigma_pa = b->opt_number("noise_pa", c.baro.noise_sigma_pa);
    c.baro.bias_pa = b->opt_number("bias_pa", c.baro.bias_pa);
    c.baro.geoid_height_m = b->opt_number("geoid_height_m", c.baro.geoid_height_m);
    b->finish();
  }
  if (auto m = t.sub("magnetometer")) {
    nav::MagnetometerSensorConfig& mag = c.magnetometer;
    mag.earth.field_strength = m->opt_number("intensity_ut", mag.earth.field_strength);
    mag.earth.inclination_rad =
        m->opt_number("inclination_deg", mag.earth.inclination_rad * kRadToDeg) * kDegToRad;
    mag.earth.declination_rad =
        m->opt_number("declination_deg", mag.earth.declination_rad * kRadToDeg) * kDegToRad;
    if (auto h = m->maybe_numbers<3>("hard_iron_ut")) mag.hard_iron = nav::Vec3((*h)[0], (*h)[1], (*h)[2]);
    if (const auto rows = m->maybe_number_rows<3, 3>("soft_iron")) {
      for (std::size_t r = 0; r < 3; ++r)
        for (std::size_t k = 0; k < 3; ++k)
          mag.soft_iron(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = (*rows)[r][k];
    }
    mag.noise_sigma = m->opt_number("noise_ut", mag.noise_sigma);
    m->tables("anomaly", [&](TomlTable& a) {
      const std::optional<std::array<double, 3>> f = a.maybe_numbers<3>("field_ned_ut");
      if (!f) a.fail_here("missing required key 'field_ned_ut'");
      mag.anomalies.push_back(
          {a.req_number("start_s"), a.req_number("duration_s"), nav::Vec3((*f)[0], (*f)[1], (*f)[2])});
    });
    m->finish();
  }
  if (auto l = t.sub("latency_ms")) {
    const auto ms = [&](std::string_view key, double& out_s) {
      const double v = l->opt_number(key, 0.0);
      if (!(v >= 0.0 && v <= 1000.0)) l->fail_at(key, "expected 0..1000 ms");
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
  if (auto g = gnss_table ? t.sub("gnss") : std::nullopt) {
    nav::GnssSensorConfig& gnss = c.gnss;
    gnss.horizontal_sigma_m = g->opt_number("horizontal_sigma_m", gnss.horizontal_sigma_m);
    gnss.vertical_sigma_m = g->opt_number("vertical_sigma_m", gnss.vertical_sigma_m);
    gnss.velocity_sigma_mps = g->opt_number("velocity_sigma_mps", gnss.velocity_sigma_mps);
    gnss.correlation_time_s = g->opt_number("correlation_time_s", gnss.correlation_time_s);
    const double sats = g->opt_number("satellites", gnss.satellites);
    if (!(sats >= 0.0 && sats <= 63.0)) g->fail_at("satellites", "expected 0..63");
    gnss.satellites = static_cast<std::uint8_t>(sats);
    g->tables("outage", [&](TomlTable& o) {
      gnss.outages.push_back({o.req_number("start_s"), o.req_number("duration_s")});
    });
    g->finish();
  }
}

}  // namespace

Scenario load_scenario_file(const std::string& path, const ScenarioOverrides& overrides) {
  TomlTable root = TomlTable::parse_file(path, TomlDialect::kScenario);
  Scenario s;
  s.name = root.maybe_string("name").value_or(std::filesystem::path(path).stem().string());
  std::optional<TomlTable> sensors = root.sub("sensors");
  ScenarioOverrides from_file;
  if (sensors) {
    from_file.grade = sensors->maybe_choice_of("grade", nav::kImuGrades, nav::imu_grade_name);
    from_file.errors = sensors->maybe_choice_of("errors", nav::kErrorProfiles, nav::error_profile_name);
    from_file.true_grade_factor = sensors->maybe_number("true_grade_factor");
    if (from_file.true_grade_factor && !(*from_file.true_grade_factor > 0.0))
      sensors->fail_at("true_grade_factor", "must be positive");
  }
  resolve_errors(s, overrides, from_file);
  if (!overrides.errors && s.errors == nav::ErrorProfile::kMismatched &&
      !nav::has_mismatched_profile(s.grade)) {
    sensors->fail_at("errors",
                     fmt::format("\"mismatched\" is defined for the consumer and industrial grades, "
                                 "not {}",
                                 nav::imu_grade_name(s.grade)));
  }
  set_sensors(s);

  nav::TrajectorySpec spec;
  std::optional<TomlTable> start = root.sub("start");
  if (!start) root.fail_here("missing required table [start]");
  spec.start.pos.lat_rad = start->req_number("lat_deg") * kDegToRad;
  spec.start.pos.lon_rad = start->req_number("lon_deg") * kDegToRad;
  spec.start.pos.h_m = start->opt_number("h_m", 0.0);
  spec.start.heading_rad = start->opt_number("heading_deg", 0.0) * kDegToRad;
  spec.start.speed_mps = start->opt_number("speed_mps", 0.0);
  spec.start.grade = start->opt_number("grade_percent", 0.0) / 100.0;
  start->finish();
  spec.vehicle.geometry = {2.7, 1.6, 1.6};
  spec.vehicle.roll_per_lateral_accel_rad_per_mps2 = 4.0 * kDegToRad / 9.80665;
  if (std::optional<TomlTable> v = root.sub("vehicle")) {
    nav::VehicleGeometry& g = spec.vehicle.geometry;
    g.wheelbase_m = v->opt_number("wheelbase_m", g.wheelbase_m);
    g.track_front_m = v->opt_number("track_front_m", g.track_front_m);
    g.track_rear_m = v->opt_number("track_rear_m", g.track_rear_m);
    spec.vehicle.roll_per_lateral_accel_rad_per_mps2 =
        v->opt_number("roll_deg_per_g",
                      spec.vehicle.roll_per_lateral_accel_rad_per_mps2 * 9.80665 * kRadToDeg) *
        kDegToRad / 9.80665;
    s.sensors.wheels.nominal_radius_m = v->opt_number("wheel_radius_m", s.sensors.wheels.nominal_radius_m);
    s.sensors.steering.steering_ratio = v->opt_number("steering_ratio", s.sensors.steering.steering_ratio);
    v->finish();
  }
  std::vector<std::string> segment_at;  // the "file:line" of each spec segment's table, for build errors
  root.tables("segment", [&](TomlTable& t) {
    read_segment(t, spec.segments);
    segment_at.resize(spec.segments.size(), t.location());
  });
  if (sensors) {
    read_sensors(*sensors, s);
    sensors->finish();
  }
  root.finish();
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  if (!built.ok()) {
    const std::size_t i = built.error->segment;
    throw InputError(i < segment_at.size()
                         ? fmt::format("{}: segment: {}", segment_at[i], built.error->message)
                         : fmt::format("{}: {}", path, built.error->message));
  }
  s.segments = std::move(built.trajectory);
  return s;
}

Scenario load_profile(const std::string& path, const ScenarioOverrides& overrides) {
  const TrajectoryLoad load = load_trajectory_csv(path);
  if (!load.ok()) throw InputError(load.error->to_string(path));
  std::vector<nav::GrovesRow> rows;
  rows.reserve(load.points.size());
  for (const TrajectoryPoint& p : load.points) {
    rows.push_back({p.t_s, p.lat_rad * kRadToDeg, p.lon_rad * kRadToDeg, p.h_m, p.vn_mps, p.ve_mps, p.vd_mps,
                    p.roll_rad * kRadToDeg, p.pitch_rad * kRadToDeg, p.yaw_rad * kRadToDeg});
  }
  nav::ProfileBuildResult built = nav::ProfileTrajectory::build(rows, nav::VehicleModel{});
  if (!built.ok())
    throw InputError(fmt::format("{}: row {}: {}", path, built.error->row + 1, built.error->message));
  Scenario s;
  s.name = std::filesystem::path(path).filename().string();
  s.profile = std::move(built.trajectory);
  resolve_errors(s, overrides);
  set_sensors(s);
  return s;
}

Scenario load_builtin(const std::string& name, const ScenarioOverrides& overrides) {
  std::optional<nav::TrajectorySpec> spec = nav::builtin_scenario(name);
  if (!spec) {
    std::string names;
    for (std::string_view n : nav::builtin_scenario_names())
      names += fmt::format("{}{}", names.empty() ? "" : ", ", n);
    throw InputError(fmt::format(
        "unknown scenario '{}' (built-in: {}; or --scenario FILE.toml, --profile FILE.csv)", name, names));
  }
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(*spec);
  if (!built.ok()) throw InputError(fmt::format("scenario {}: {}", name, built.error->message));
  Scenario s;
  s.name = name;
  s.segments = std::move(built.trajectory);
  resolve_errors(s, overrides);
  set_sensors(s);
  return s;
}

}  // namespace navgw::gw
