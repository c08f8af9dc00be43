// `navgw sim`: the vehicle simulator. A scenario (built-in, a TOML file, or a Groves motion profile) becomes
// exact truth and sensor outputs (sim's trajectory.hpp, sensor_sim.hpp), which sim's frame_generator.hpp
// encodes into the frames of the bus contract dbc/vehicle_sensors.dbc (time base, latencies and signal
// conventions there); tools' sim_files.hpp writes them as a candump -L log, with the truth in the Groves
// layout beside it. This file reads the scenario and wires the options.
//
//   navgw sim [SCENARIO] [--scenario FILE.toml | --profile FILE.csv] [--grade G] [--seed N]
//             [--errors matched|mismatched] [--true-grade-factor F] [--imu-rate HZ] [--truth-rate HZ]
//             [--duration S] [--gnss] [--dbc FILE] [--out-log LOG]
//             [--interface NAME] [--start-time EPOCH_S] [--truth CSV] [--signals CSV] [--list]
//
// The truth and --signals rows are at start-time + t (t: seconds from the scenario start), on the log's
// time base, so `navgw replay --truth` compares without an offset.
//
// Scenarios (built-in, TOML scenario files, Groves profiles): navgw/tools/scenario_file.hpp.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/nav/imu_grades.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/error_profiles.hpp"
#include "navgw/sim/frame_generator.hpp"
#include "navgw/sim/scenarios.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/log_tools.hpp"
#include "navgw/tools/scenario_file.hpp"
#include "navgw/tools/sim_files.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

using nav::SimStream;

// ---------------------------------------------------------------------------------------------------------
// The run: frame_generator.hpp encodes the drive, sim_files.hpp writes it

struct SimArgs {
  std::string scenario = "urban";
  std::string scenario_file;
  std::string profile;
  std::string grade;
  std::string errors;
  double true_grade_factor = 0.0;  // 0: not given
  std::uint64_t seed = 1;
  double imu_rate_hz = 0.0;
  double truth_rate_hz = 100.0;
  double duration_s = 0.0;
  bool gnss = false;
  std::string dbc;  // empty: the shipped dbc/vehicle_sensors.dbc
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
  fmt::print(stderr, "navgw sim: scenario {} ({:.1f} s, {:.0f} m), {} IMU, {} errors{}, seed {}\n",
             scenario.name, s.simulated_s, s.distance_m, nav::imu_grade_name(scenario.grade),
             nav::error_profile_name(scenario.errors),
             scenario.true_grade_factor == 1.0 ? std::string()
                                               : fmt::format(" x{} of the grade", scenario.true_grade_factor),
             a.seed);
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
  ScenarioOverrides overrides;  // CLI::IsMember checked the names
  if (!a.grade.empty()) overrides.grade = nav::parse_imu_grade(a.grade);
  if (!a.errors.empty()) overrides.errors = nav::parse_error_profile(a.errors);
  if (a.true_grade_factor > 0.0) overrides.true_grade_factor = a.true_grade_factor;
  if (!a.scenario_file.empty() && !a.profile.empty())
    throw CliError("give --scenario or --profile, not both");
  Scenario scenario = !a.scenario_file.empty() ? load_scenario_file(a.scenario_file, overrides)
                      : !a.profile.empty()     ? load_profile(a.profile, overrides)
                                               : load_builtin(a.scenario, overrides);
  if (a.interface.empty() || a.interface.size() > can::kMaxInterfaceNameLen) {
    throw CliError(
        fmt::format("--interface '{}': 1 to {} characters", a.interface, can::kMaxInterfaceNameLen));
  }
  const std::optional<std::int64_t> start_ns = parse_seconds_ns(a.start_time);
  if (!start_ns) throw CliError(fmt::format("--start-time '{}': not a number of seconds", a.start_time));

  const std::string dbc = a.dbc.empty() ? shipped_data_file("dbc/vehicle_sensors.dbc").string() : a.dbc;
  const nav::FrameGenerator generator(load_dbc_or_throw(dbc), dbc);
  const nav::FrameGeneratorConfig config = generator_config(scenario, a, *start_ns);
  SimFiles files({a.out_log, a.interface, a.truth, a.signals});
  std::optional<nav::TrajectorySampler> sampler;
  if (scenario.segments) sampler.emplace(*scenario.segments);
  nav::TruthSource& truth_source = sampler ? static_cast<nav::TruthSource&>(*sampler) : *scenario.profile;
  // The simulator stops at the scenario's end, so a longer --duration would silently be cut short.
  const double scenario_s = truth_source.end_time_s() - truth_source.start_time_s();
  if (a.duration_s > scenario_s) {
    throw CliError(fmt::format("--duration {}: scenario {} is only {:.1f} s long", a.duration_s,
                               scenario.name, scenario_s));
  }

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
      ->check(CLI::IsMember(option_words(nav::kImuGrades, nav::imu_grade_name)));
  sim->add_option("--errors", a->errors,
                  "sensor error profile: matched (default: the grade's model, as the filters assume) or "
                  "mismatched (errors the filters do not model; consumer and industrial)")
      ->check(CLI::IsMember(option_words(nav::kErrorProfiles, nav::error_profile_name)));
  sim->add_option("--true-grade-factor", a->true_grade_factor,
                  "the IMU's stochastic errors times this relative to its grade (e.g. 2 or 0.5; default 1)")
      ->check(CLI::PositiveNumber);
  sim->add_option("--seed", a->seed, "random seed of every sensor error (default 1; printed)");
  sim->add_option("--imu-rate", a->imu_rate_hz, "IMU output rate in Hz (default: the DBC's IMU_RATES cycle)");
  sim->add_option("--truth-rate", a->truth_rate_hz, "truth CSV rate in Hz (default 100)");
  sim->add_option("--duration", a->duration_s,
                  "stop after this many seconds of drive (default: the whole scenario; longer than the "
                  "scenario is an error)")
      ->check(CLI::PositiveNumber);
  sim->add_flag("--gnss", a->gnss, "add the GNSS receiver (GNSS_POSITION, GNSS_ALTITUDE, GNSS_VELOCITY)");
  sim->add_option("--dbc", a->dbc,
                  "the bus contract (default: the build tree's or the installation's "
                  "dbc/vehicle_sensors.dbc, found from the executable)");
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
