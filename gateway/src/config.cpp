#include "navgw/gateway/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>

namespace navgw::gw {
namespace {

// Bounds beyond which a value can only be a mistake (README "Configuration reference").
constexpr double kDay_s = 86400.0;
constexpr double kMaxTimeoutCycles = 1000.0;  // a sensor that stopped would go unnoticed for minutes
constexpr double kMaxInvalidAfter = 1000.0;
constexpr double kMaxWheelScale = 2.0;     // twice the nominal rolling radius: a unit error, not a tyre
constexpr double kMaxWheelRadius_m = 2.0;  // the largest haul-truck tyres have a radius under 2 m
constexpr double kSingularDeterminant = 1e-9;
// The fastest any output can be sent: a classical frame of 1 data byte is at least 47 + 8 = 55 bits
// (ISO 11898-1, without stuff bits), 1 Mbit/s is the classical maximum, so 1e6 / 55 frames per second.
// The output DBC's frame sizes and bitrate give the real bound (OutputScheduler checks the bus load).
constexpr double kMaxOutputRate_Hz = 18181.0;

// A DBC signal: "MESSAGE.SIGNAL", optionally with a leading '-'.
SignalRef parse_signal(const TomlTable& t, std::string_view key, const std::string& text) {
  SignalRef ref;
  ref.key = t.key_path(key);
  ref.where = t.location_of(key);
  std::string name = text;
  if (!name.empty() && name.front() == '-') {
    ref.sign = -1.0;
    name.erase(0, 1);
  }
  const std::size_t dot = name.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == name.size() ||
      name.find('.', dot + 1) != std::string::npos) {
    t.fail_at(key,
              fmt::format("expected \"MESSAGE.SIGNAL\" (optionally with a leading '-'), found \"{}\"", text));
  }
  ref.message = name.substr(0, dot);
  ref.signal = name.substr(dot + 1);
  return ref;
}

SignalRef signal(TomlTable& t, std::string_view key) {
  return parse_signal(t, key, t.req_string(key));
}

std::optional<SignalRef> opt_signal(TomlTable& t, std::string_view key) {
  const std::optional<std::string> text = t.maybe_string(key);
  return text ? std::optional<SignalRef>(parse_signal(t, key, *text)) : std::nullopt;
}

const TomlTable::Choices<RateUnit> kRateUnits{{"deg/s", RateUnit::kDegps}, {"rad/s", RateUnit::kRadps}};
const TomlTable::Choices<AccelUnit> kAccelUnits{{"m/s^2", AccelUnit::kMps2}, {"g", AccelUnit::kG}};

std::string bus_of(TomlTable& t, const Config& c) {
  std::string name = t.req_string("bus");
  if (c.find_bus(name) == nullptr) t.fail_at("bus", fmt::format("no [[bus]] named \"{}\"", name));
  return name;
}

// inputs.<sensor>.delay_s: the sensor's latency, within [0, 1] s.
double delay_of(TomlTable& t) {
  const double d = t.opt_number("delay_s", 0.0);
  if (d < 0.0 || d > 1.0) t.fail_at("delay_s", "must be within [0, 1] s");
  return d;
}

void read_buses(TomlTable& top, Config& c) {
  top.required_tables("bus", [&](TomlTable& t) {
    BusConfig b;
    b.name = t.req_string("name");
    if (c.find_bus(b.name) != nullptr) t.fail_at("name", fmt::format("duplicate bus name \"{}\"", b.name));
    b.interface = t.req_string("interface");
    b.log_interface = t.opt_string("log_interface", b.interface);
    for (const std::string& d : t.string_list("dbc"))
      b.dbc.push_back(t.resolve(d));
    if (b.dbc.empty()) t.fail_here("missing required key 'dbc' (one path or a list of paths)");
    b.fd = t.opt_bool("fd", false);
    b.e2e_fallback = t.maybe_choice_of("e2e_fallback", can::kE2eAlgorithms, [](can::E2eAlgorithmName a) {
                        return can::to_string(a);
                      }).value_or(can::E2eAlgorithmName::kNone);
    b.j1939 = t.maybe_choice_of("j1939", can::kJ1939Lookups, [](can::J1939Lookup l) {
                 return can::to_string(l);
               }).value_or(can::J1939Lookup::kAuto);
    if (t.has("receive_buffer_bytes")) {
      const double bytes = t.req_positive("receive_buffer_bytes");
      if (bytes != std::floor(bytes) || bytes > std::numeric_limits<int>::max())
        t.fail_at("receive_buffer_bytes", fmt::format("expected a whole number of bytes up to {}, found {}",
                                                      std::numeric_limits<int>::max(), bytes));
      b.receive_buffer_bytes = static_cast<int>(bytes);
    }
    c.buses.push_back(std::move(b));
  });
}

void read_inputs(TomlTable& top, Config& c) {
  std::optional<TomlTable> inputs = top.sub("inputs");
  if (!inputs) top.fail_here("missing required table [inputs]");
  if (auto t = inputs->sub("wheels")) {
    WheelsConfig w;
    w.bus = bus_of(*t, c);
    w.delay_s = delay_of(*t);
    w.kind = t->opt_choice("kind", WheelInput::kSpeed,
                           {{"speed", WheelInput::kSpeed}, {"ticks", WheelInput::kTicks}});
    static constexpr std::array<const char*, 4> kNames{"front_left", "front_right", "rear_left",
                                                       "rear_right"};
    for (std::size_t i = 0; i < 4; ++i) {
      w.wheel[i] = opt_signal(*t, kNames[i]);
      for (std::size_t j = 0; j < i && w.wheel[i]; ++j) {
        if (w.wheel[j] && w.wheel[j]->message == w.wheel[i]->message &&
            w.wheel[j]->signal == w.wheel[i]->signal)
          t->fail_at(kNames[i], fmt::format("{}.{} is already {}", w.wheel[i]->message, w.wheel[i]->signal,
                                            w.wheel[j]->key));
      }
    }
    if (w.kind == WheelInput::kSpeed) {
      w.unit = t->req_choice<SpeedUnit>("unit", {{"km/h", SpeedUnit::kKmh},
                                                 {"m/s", SpeedUnit::kMps},
                                                 {"mph", SpeedUnit::kMph},
                                                 {"rpm", SpeedUnit::kRpm},
                                                 {"rad/s", SpeedUnit::kRadps}});
      w.signed_speeds = t->opt_bool("signed", false);
    } else {
      w.ticks_per_revolution = t->req_positive("ticks_per_revolution");
      const double bits = t->req_number("counter_bits");
      if (bits < 1 || bits > 32 || bits != std::floor(bits))
        t->fail_at("counter_bits", "must be an integer 1..32");
      w.counter_bits = static_cast<unsigned>(bits);
      static constexpr std::array<const char*, 4> kDirs{"direction_front_left", "direction_front_right",
                                                        "direction_rear_left", "direction_rear_right"};
      for (std::size_t i = 0; i < 4; ++i)
        w.direction[i] = opt_signal(*t, kDirs[i]);
    }
    if (!w.wheel[2] && !w.wheel[0]) t->fail_here("needs at least the two wheels of one axle");
    t->finish();
    c.wheels = std::move(w);
  }
  if (auto t = inputs->sub("imu")) {
    ImuConfig m;
    m.bus = bus_of(*t, c);
    m.delay_s = delay_of(*t);
    m.gyro_unit = t->req_choice<RateUnit>("gyro_unit", kRateUnits);
    m.accel_unit = t->req_choice<AccelUnit>("accel_unit", kAccelUnits);
    m.gyro = {signal(*t, "gyro_x"), signal(*t, "gyro_y"), signal(*t, "gyro_z")};
    m.accel = {signal(*t, "accel_x"), signal(*t, "accel_y"), signal(*t, "accel_z")};
    if (t->has("gyro_range")) m.gyro_range = t->req_positive("gyro_range");
    if (t->has("accel_range")) m.accel_range = t->req_positive("accel_range");
    t->finish();
    c.imu = std::move(m);
  }
  if (auto t = inputs->sub("esc")) {
    EscConfig e;
    e.bus = bus_of(*t, c);
    e.delay_s = delay_of(*t);
    e.yaw_rate = signal(*t, "yaw_rate");
    e.yaw_rate_unit = t->req_choice<RateUnit>("yaw_rate_unit", kRateUnits);
    e.accel_x = opt_signal(*t, "accel_x");
    e.accel_y = opt_signal(*t, "accel_y");
    if (e.accel_x || e.accel_y) e.accel_unit = t->req_choice<AccelUnit>("accel_unit", kAccelUnits);
    t->finish();
    c.esc = std::move(e);
  }
  if (auto t = inputs->sub("baro")) {
    BaroConfigFile b;
    b.bus = bus_of(*t, c);
    b.delay_s = delay_of(*t);
    b.pressure = signal(*t, "pressure");
    b.unit = t->req_choice<PressureUnit>(
        "unit", {{"Pa", PressureUnit::kPa}, {"hPa", PressureUnit::kHpa}, {"kPa", PressureUnit::kKpa}});
    b.mode = t->opt_choice("mode", BaroModeConfig::kReference,
                           {{"reference", BaroModeConfig::kReference},
                            {"height_change", BaroModeConfig::kHeightChange},
                            {"standard", BaroModeConfig::kStandard},
                            {"qnh", BaroModeConfig::kQnh}});
    if (b.mode == BaroModeConfig::kQnh) b.qnh_hpa = t->req_positive("qnh_hpa");
    t->finish();
    c.baro = std::move(b);
  }
  if (auto t = inputs->sub("magnetometer")) {
    MagConfig m;
    m.bus = bus_of(*t, c);
    m.delay_s = delay_of(*t);
    m.axis = {signal(*t, "x"), signal(*t, "y"), signal(*t, "z")};
    m.declination_deg = t->opt_number("declination_deg", 0.0);
    if (std::abs(m.declination_deg) > 180.0) t->fail_at("declination_deg", "must be within [-180, 180]");
    m.hard_iron = t->maybe_numbers<3>("hard_iron").value_or(std::array<double, 3>{0, 0, 0});
    const std::array<double, 9> si =
        t->maybe_numbers<9>("soft_iron").value_or(std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1});
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t k = 0; k < 3; ++k)
        m.soft_iron[r][k] = si[r * 3 + k];
    // A singular matrix maps the field onto a plane or a line: the heading is lost. Singular relative to
    // the matrix's scale (|det| against max|a_ij|^3), so that a matrix in any unit is judged alike.
    const auto& a = m.soft_iron;
    const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    double scale = 0.0;
    for (const double v : si)
      scale = std::max(scale, std::abs(v));
    if (!(std::abs(det) > kSingularDeterminant * scale * scale * scale))
      t->fail_at("soft_iron", fmt::format("is singular (determinant {:g}): it would lose the heading", det));
    t->finish();
    c.mag = std::move(m);
  }
  if (auto t = inputs->sub("gear")) {
    GearConfig g;
    g.bus = bus_of(*t, c);
    g.delay_s = delay_of(*t);
    g.signal = signal(*t, "signal");
    g.reverse = t->string_list("reverse");
    if (g.reverse.empty())
      t->fail_here("missing required key 'reverse' (the values or labels meaning reverse)");
    g.park = t->string_list("park");
    g.neutral = t->string_list("neutral");
    t->finish();
    c.gear = std::move(g);
  }
  if (auto t = inputs->sub("steering")) {
    SteeringConfig s;
    s.bus = bus_of(*t, c);
    s.delay_s = delay_of(*t);
    s.signal = signal(*t, "signal");
    s.ratio = t->req_positive("ratio");
    t->finish();
    c.steering = std::move(s);
  }
  if (auto t = inputs->sub("gnss")) {
    GnssConfig g;
    g.bus = bus_of(*t, c);
    g.latitude = signal(*t, "latitude");
    g.longitude = signal(*t, "longitude");
    g.altitude = opt_signal(*t, "altitude");
    g.vel_n = opt_signal(*t, "vel_n");
    g.vel_e = opt_signal(*t, "vel_e");
    g.vel_d = opt_signal(*t, "vel_d");
    g.fix = opt_signal(*t, "fix");
    if (g.fix) g.min_fix = t->req_number("min_fix");
    g.position_sigma_m = t->opt_positive("position_sigma_m", g.position_sigma_m);
    g.height_sigma_m = t->opt_positive("height_sigma_m", g.height_sigma_m);
    g.velocity_sigma_mps = t->opt_positive("velocity_sigma_mps", g.velocity_sigma_mps);
    g.delay_s = delay_of(*t);
    if (t->has("stop_after_s")) g.stop_after_s = t->req_positive("stop_after_s");
    t->finish();
    c.gnss = std::move(g);
  }
  inputs->finish();
}

}  // namespace

double si_scale(RateUnit u) noexcept {
  return u == RateUnit::kDegps ? std::numbers::pi / 180.0 : 1.0;
}
double si_scale(AccelUnit u) noexcept {
  return u == AccelUnit::kG ? 9.80665 : 1.0;
}

const BusConfig* Config::find_bus(const std::string& name) const noexcept {
  const auto it =
      std::find_if(buses.begin(), buses.end(), [&](const BusConfig& b) { return b.name == name; });
  return it == buses.end() ? nullptr : &*it;
}

Config parse_config(std::string_view text, const std::filesystem::path& file) {
  TomlTable top = TomlTable::parse(text, file, TomlDialect::kConfig);
  Config c;
  c.file = file;
  read_buses(top, c);

  std::optional<NavigationMode> mode;  // nullopt: "auto", resolved below
  std::optional<nav::ImuGrade> imu_grade;
  if (auto t = top.sub("navigation")) {
    mode = t->opt_choice<std::optional<NavigationMode>>("mode", std::nullopt,
                                                        {{"auto", std::nullopt},
                                                         {"dead_reckoning", NavigationMode::kDeadReckoning},
                                                         {"ins", NavigationMode::kFilter}});
    imu_grade = t->maybe_choice_of("imu_grade", nav::kImuGrades, nav::imu_grade_name);
    c.navigation.heading = t->opt_choice("heading", HeadingSourceConfig::kGyro,
                                         {{"gyro", HeadingSourceConfig::kGyro},
                                          {"odometry", HeadingSourceConfig::kOdometry},
                                          {"magnetometer", HeadingSourceConfig::kMagnetometer},
                                          {"gyro_magnetometer", HeadingSourceConfig::kGyroMagnetometer}});
    c.navigation.standstill_bias = t->opt_bool("standstill_bias", true);
    c.navigation.odometry_bias = t->opt_bool("odometry_bias", false);
    c.navigation.max_position_sigma_m = t->opt_positive("max_position_sigma_m", 50.0);
    t->finish();
  }
  {
    std::optional<TomlTable> t = top.sub("init");
    if (!t) top.fail_here("missing required table [init] (initial position and heading)");
    c.init.source = t->req_choice<InitSource>(
        "source",
        {{"config", InitSource::kConfig}, {"gnss", InitSource::kGnss}, {"stored", InitSource::kStored}});
    // Position and heading are needed for "config", and as the fallback when no stored state exists.
    const bool need_pose = c.init.source != InitSource::kGnss;
    if (need_pose || t->has("latitude_deg")) {
      c.init.latitude_deg = t->req_number("latitude_deg");
      // At a pole the east axis and the heading are undefined (and the filters divide by cos(latitude)).
      if (!(std::abs(c.init.latitude_deg) < 90)) t->fail_at("latitude_deg", "must be within (-90, 90)");
      c.init.longitude_deg = t->req_number("longitude_deg");
      if (std::abs(c.init.longitude_deg) > 180) t->fail_at("longitude_deg", "must be within [-180, 180]");
      c.init.height_m = t->req_number("height_m");
    }
    if (need_pose || t->has("heading_deg")) {
      c.init.heading_deg = t->req_number("heading_deg");
      if (std::abs(c.init.heading_deg) > 360.0) t->fail_at("heading_deg", "must be within [-360, 360]");
    } else {
      c.init.heading_configured = false;
    }
    if (t->has("heading_sigma_deg")) {
      c.init.heading_sigma_deg = t->req_positive("heading_sigma_deg");
      if (c.init.heading_sigma_deg > 180.0) t->fail_at("heading_sigma_deg", "must be within (0, 180]");
    }
    if (t->has("state_file")) c.init.state_file = t->path_value("state_file");
    c.init.state_write_interval_s = t->opt_positive("state_write_interval_s", 60.0);
    if (c.init.state_write_interval_s > 86400.0)
      t->fail_at("state_write_interval_s", "must be within (0, 86400] s");
    if (c.init.source == InitSource::kStored && !c.init.state_file)
      t->fail_here("source = \"stored\" needs a state_file");
    t->finish();
  }
  {
    std::optional<TomlTable> t = top.sub("vehicle");
    if (!t) top.fail_here("missing required table [vehicle]");
    c.vehicle.wheelbase_m = t->req_positive("wheelbase_m");
    c.vehicle.track_front_m = t->req_positive("track_front_m");
    c.vehicle.track_rear_m = t->req_positive("track_rear_m");
    c.vehicle.wheel_radius_m = t->opt_positive("wheel_radius_m", 0.0);
    if (c.vehicle.wheel_radius_m > kMaxWheelRadius_m)
      t->fail_at("wheel_radius_m", fmt::format("must be at most {} m", kMaxWheelRadius_m));
    c.vehicle.wheel_scale = t->maybe_numbers<4>("wheel_scale").value_or(std::array<double, 4>{1, 1, 1, 1});
    for (std::size_t i = 0; i < 4; ++i) {
      const double k = c.vehicle.wheel_scale[i];
      if (!(k > 0.0) || k > kMaxWheelScale)
        t->fail_at("wheel_scale",
                   fmt::format("wheel_scale[{}] must be within (0, {}], found {}", i, kMaxWheelScale, k));
    }
    c.vehicle.speed_wheels = t->opt_choice("speed_wheels", nav::SpeedWheels::kRearAxle,
                                           {{"rear", nav::SpeedWheels::kRearAxle},
                                            {"front", nav::SpeedWheels::kFrontAxle},
                                            {"all", nav::SpeedWheels::kAllFour}});
    c.vehicle.turn_compensation = t->opt_choice("turn_compensation", nav::TurnCompensation::kLeverArm,
                                                {{"lever_arm", nav::TurnCompensation::kLeverArm},
                                                 {"axle_average", nav::TurnCompensation::kAxleAverage}});
    c.vehicle.imu_mounting_deg =
        t->maybe_numbers<3>("imu_mounting_deg").value_or(std::array<double, 3>{0, 0, 0});
    for (const double angle : c.vehicle.imu_mounting_deg)
      if (std::abs(angle) > 360.0) t->fail_at("imu_mounting_deg", "each angle must be within [-360, 360]");
    t->finish();
  }
  read_inputs(top, c);
  {
    std::optional<TomlTable> t = top.sub("output");
    if (!t) top.fail_here("missing required table [output]");
    c.output.bus = bus_of(*t, c);
    c.output.dbc = t->path_value("dbc");
    c.output.fd_single_frame = t->opt_bool("fd_single_frame", false);
    if (auto msgs = t->sub("messages")) {
      for (const std::string& name : msgs->keys()) {
        if (!msgs->has_table(name)) msgs->fail_at(name, "expected a table of message settings");
        TomlTable m = *msgs->sub(name);
        OutputMessageConfig oc;
        if (const std::optional<double> v = m.maybe_number("id")) {
          if (*v < 0 || *v > 0x1FFFFFFF || *v != std::floor(*v))
            m.fail_at("id", "must be an integer CAN id (0..0x1FFFFFFF)");
          oc.id = static_cast<std::uint32_t>(*v);
        }
        if (m.has("extended")) oc.extended = m.opt_bool("extended", false);
        if (m.has("rate_hz")) {
          oc.rate_hz = m.req_positive("rate_hz");
          if (*oc.rate_hz > kMaxOutputRate_Hz)
            m.fail_at("rate_hz",
                      fmt::format("must be at most {} Hz (a 1-byte frame back to back on a 1 Mbit/s bus)",
                                  kMaxOutputRate_Hz));
        }
        oc.enabled = m.opt_bool("enabled", true);
        if (oc.id && !oc.extended.value_or(false) && *oc.id > 0x7FF)
          m.fail_at("id", "above 0x7FF: set extended = true for a 29-bit id");
        m.finish();
        c.output.messages[name] = oc;
      }
      msgs->finish();
    }
    t->finish();
  }
  if (auto t = top.sub("health")) {
    c.health.timeout_cycles = t->opt_positive("timeout_cycles", 2.0);
    if (c.health.timeout_cycles > kMaxTimeoutCycles)
      t->fail_at("timeout_cycles", fmt::format("must be at most {} cycles", kMaxTimeoutCycles));
    const double n = t->opt_positive("invalid_after", 5.0);
    if (n != std::floor(n) || n > kMaxInvalidAfter)
      t->fail_at("invalid_after",
                 fmt::format("must be a whole number of frames 1..{}, found {}", kMaxInvalidAfter, n));
    c.health.invalid_after = static_cast<std::uint32_t>(n);
    c.health.log_interval_s = t->opt_positive("log_interval_s", 10.0);
    if (c.health.log_interval_s > kDay_s) t->fail_at("log_interval_s", "must be at most a day (86400 s)");
    c.health.watchdog_interval_s = t->opt_number("watchdog_interval_s", 0.0);
    if (c.health.watchdog_interval_s < 0.0)
      t->fail_at("watchdog_interval_s", "must be 0 (half of systemd's WatchdogSec) or positive");
    if (c.health.watchdog_interval_s > kDay_s)
      t->fail_at("watchdog_interval_s", "must be at most a day (86400 s)");
    t->finish();
  }
  top.finish();

  // "auto": the Kalman filter when its sensors are there (a six-axis IMU or an ESC yaw rate).
  c.navigation.mode =
      mode.value_or(c.imu || c.esc ? NavigationMode::kFilter : NavigationMode::kDeadReckoning);
  // The filter's noise model: an industrial MEMS for a six-axis IMU, an ESC cluster otherwise.
  c.navigation.imu_grade =
      imu_grade.value_or(c.imu ? nav::ImuGrade::kIndustrial : nav::ImuGrade::kAutomotiveEsc);
  // What the navigators cannot do without.
  if (!c.wheels) top.fail_here("[inputs.wheels] is required (both navigation modes use the odometer)");
  if (c.navigation.mode == NavigationMode::kFilter && !c.imu && !c.esc)
    top.fail_here(
        "navigation.mode = \"ins\" needs a six-axis [inputs.imu] (the strapdown filter) or an "
        "[inputs.esc] yaw rate (the planar filter)");
  if (!c.imu && !c.esc && c.navigation.heading == HeadingSourceConfig::kGyro)
    top.fail_here("heading = \"gyro\" needs [inputs.imu] or [inputs.esc]");
  if (!c.mag && (c.navigation.heading == HeadingSourceConfig::kMagnetometer ||
                 c.navigation.heading == HeadingSourceConfig::kGyroMagnetometer))
    top.fail_here("a magnetometer heading needs [inputs.magnetometer]");
  if (c.init.source == InitSource::kGnss && !c.gnss)
    top.fail_here("[init] source = \"gnss\" needs [inputs.gnss]");
  if (c.wheels && c.wheels->kind == WheelInput::kTicks && !(c.vehicle.wheel_radius_m > 0))
    top.fail_here("tick inputs need vehicle.wheel_radius_m");
  if (c.wheels && (c.wheels->unit == SpeedUnit::kRpm || c.wheels->unit == SpeedUnit::kRadps) &&
      c.wheels->kind == WheelInput::kSpeed && !(c.vehicle.wheel_radius_m > 0))
    top.fail_here("rpm and rad/s wheel speeds need vehicle.wheel_radius_m");
  if (c.steering && c.steering->ratio <= 0) top.fail_here("inputs.steering.ratio must be positive");
  return c;
}

Config load_config(const std::filesystem::path& file) {
  return parse_config(read_toml_file(file), file);
}

}  // namespace navgw::gw
