// `navgw sim`: the vehicle simulator. A scenario (built-in, a TOML file, or a Groves motion profile) becomes
// exact truth and sensor outputs (nav's trajectory.hpp, sensor_sim.hpp), which are encoded into the frames
// of the bus contract dbc/vehicle_sensors.dbc (can_protocol's codec, E2E counters and CRCs by the rule of
// e2e_dbc.hpp) and written as a candump -L log, with the truth in the Groves layout beside it.
//
//   navgw sim [SCENARIO] [--scenario FILE.toml | --profile FILE.csv] [--grade G] [--seed N]
//             [--imu-rate HZ] [--truth-rate HZ] [--duration S] [--gnss] [--dbc FILE] [--out-log LOG]
//             [--interface NAME] [--start-time EPOCH_S] [--truth CSV] [--signals CSV] [--list]
//
// Time: everything shares the log's time base, so `navgw replay --truth` compares without an offset: the
// truth and --signals rows are at start-time + t (t: seconds from the scenario start); log frames are
// stamped start-time + t + latency, where each message's constant latency is the time its transmission
// would end if every message were queued at once at its cycle instant, in CAN-id (arbitration) order at
// the DBC's Baudrate. Each message is sampled at multiples of its GenMsgCycleTime (the IMU at --imu-rate
// when given), so cycle times in the log are exact.
//
// Signal conventions on the bus (the DBC's comments): wheel speeds are magnitudes in km/h with the
// direction in WHEEL_PULSES; ESC_KINEMATICS follows ISO 8855 (x forward, y left, z up: YAW_RATE and
// LAT_ACCEL positive to the left, the negatives of body z rate and body y specific force);
// STEERING_WHEEL_ANGLE is positive to the left; IMU frames are body frame x forward, y right, z down.
//
// Scenarios (built-in, TOML scenario files, Groves profiles): navgw/tools/scenario_file.hpp.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <queue>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/codec.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/scenarios.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/log_tools.hpp"
#include "navgw/tools/scenario_file.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

using nav::kRadToDeg;
using nav::SimStream;

constexpr double kMps_kmh = 3.6;
constexpr double kKelvin_degC = 273.15;

// ---------------------------------------------------------------------------------------------------------
// Frames

// One message of the bus contract: its codec, the signals the simulator sets, E2E protection.
class BusMessage {
 public:
  BusMessage(const can::Codec& codec, std::string_view name, std::initializer_list<std::string_view> signals,
             const std::string& dbc_path)
      : name_(name) {
    codec_ = codec.find(name);
    if (codec_ == nullptr) throw CliError(fmt::format("{}: no message {}", dbc_path, name));
    for (std::string_view s : signals) {
      const std::optional<std::size_t> i = codec_->message().signal_index(s);
      if (!i) throw CliError(fmt::format("{}: message {} has no signal {}", dbc_path, name, s));
      signal_index_.push_back(*i);
    }
    can::E2eFromDbc e2e = can::e2e_profile_from_dbc(codec_->message());
    if (!e2e.error.empty()) throw CliError(fmt::format("{}: {}: {}", dbc_path, name, e2e.error));
    if (e2e.profile) protector_.emplace(*e2e.profile);
    values_.resize(codec_->signal_count());
    const std::optional<std::int64_t> cycle_ms = codec_->message().cycle_time_ms();
    if (!cycle_ms || *cycle_ms <= 0)
      throw CliError(fmt::format("{}: {} has no GenMsgCycleTime", dbc_path, name));
    cycle_ns_ = *cycle_ms * 1'000'000;
  }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] std::int64_t cycle_ns() const noexcept { return cycle_ns_; }
  [[nodiscard]] std::uint32_t id() const noexcept { return codec_->message().id(); }
  [[nodiscard]] std::uint32_t length() const noexcept { return codec_->message().length(); }
  [[nodiscard]] std::int64_t latency_ns() const noexcept { return latency_ns_; }
  void set_latency_ns(std::int64_t ns) noexcept { latency_ns_ = ns; }
  [[nodiscard]] std::uint64_t saturated() const noexcept { return saturated_; }
  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_; }

  // Signal k (of the constructor's list) to a physical value.
  void set(std::size_t k, double value) noexcept { values_[signal_index_[k]] = value; }
  // Signal k to the raw value of its VAL_ label (which the DBC must have).
  void set_label(std::size_t k, std::string_view label) {
    const std::optional<std::int64_t> raw = codec_->raw_for_label(signal_index_[k], label);
    if (!raw) throw CliError(fmt::format("{}: signal {} has no value '{}'", name_, signal_name(k), label));
    const can::Signal& s = codec_->message().signals()[signal_index_[k]];
    values_[signal_index_[k]] = static_cast<double>(*raw) * s.factor + s.offset;
  }
  // The signal's maximum (for "not available" values that saturate the field on purpose).
  [[nodiscard]] double maximum(std::size_t k) const noexcept {
    return codec_->message().signals()[signal_index_[k]].maximum;
  }
  [[nodiscard]] const std::string& signal_name(std::size_t k) const noexcept {
    return codec_->message().signals()[signal_index_[k]].name;
  }

  // Encodes the values set (saturating out-of-range ones, counted), then fills in counter and CRC.
  can::Frame encode() {
    can::Frame frame;
    std::array<can::EncodeIssue, 8> issues{};
    const can::EncodeResult r = codec_->encode(values_, frame, can::RangePolicy::kSaturate, issues);
    if (!r.ok) {
      const can::EncodeIssue& first = issues[0];
      throw CliError(fmt::format("{}.{}: cannot encode ({})", name_,
                                 codec_->message().signals()[first.signal].name, can::describe(first.kind)));
    }
    saturated_ += r.issue_count;
    if (protector_) protector_->protect(frame);
    ++frames_;
    return frame;
  }
  // "t,MESSAGE,SIGNAL,value" rows of the values set, for --signals.
  void write_signals(std::ostream& out, double t_s) const {
    for (std::size_t k = 0; k < signal_index_.size(); ++k) {
      out << fmt::format("{},{},{},{}\n", t_s, name_, signal_name(k), *values_[signal_index_[k]]);
    }
  }

 private:
  std::string name_;
  const can::MessageCodec* codec_ = nullptr;
  std::vector<std::size_t> signal_index_;
  std::vector<std::optional<double>> values_;
  std::optional<can::E2eProtector> protector_;
  std::int64_t cycle_ns_ = 0;
  std::int64_t latency_ns_ = 0;
  std::uint64_t saturated_ = 0;
  std::uint64_t frames_ = 0;
};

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

// Time-ordered output of frames whose stamps lie up to a few milliseconds after the epoch that made them.
class FrameQueue {
 public:
  FrameQueue(can::CandumpWriter* writer, std::string_view iface) : writer_(writer), iface_(iface) {}
  void push(std::int64_t t_ns, const can::Frame& frame) {
    queue_.push({t_ns, sequence_++, frame});
    ++count_;
  }
  // Writes every frame stamped before t_ns.
  void flush_before(std::int64_t t_ns) {
    while (!queue_.empty() && queue_.top().t_ns < t_ns) {
      if (writer_ != nullptr) {
        can::CandumpRecord record;
        record.t_ns = queue_.top().t_ns;
        record.time = can::CandumpTime::kSeconds;
        record.iface = iface_;
        record.frame = queue_.top().frame;
        if (!writer_->write(record)) throw CliError("cannot write the log");
      }
      queue_.pop();
    }
  }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }

 private:
  struct Entry {
    std::int64_t t_ns;
    std::uint64_t sequence;
    can::Frame frame;
    bool operator>(const Entry& o) const noexcept {
      return t_ns != o.t_ns ? t_ns > o.t_ns : sequence > o.sequence;
    }
  };
  can::CandumpWriter* writer_;
  std::string_view iface_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  std::uint64_t sequence_ = 0;
  std::uint64_t count_ = 0;
};

// Opens an output file, or throws.
std::unique_ptr<std::ofstream> open_output(const std::string& path) {
  if (path.empty()) return nullptr;
  auto out = std::make_unique<std::ofstream>(path);
  if (!*out) throw CliError(fmt::format("{}: cannot open for writing", path));
  return out;
}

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

  const can::Codec codec(load_dbc_or_throw(a.dbc));
  BusMessage wheel_speeds(codec, "WHEEL_SPEEDS",
                          {"WHEEL_SPEED_FL", "WHEEL_SPEED_FR", "WHEEL_SPEED_RL", "WHEEL_SPEED_RR"}, a.dbc);
  BusMessage wheel_pulses(codec, "WHEEL_PULSES",
                          {"WHEEL_DIR_FL", "WHEEL_DIR_FR", "WHEEL_DIR_RL", "WHEEL_DIR_RR", "WHEEL_PULSES_FL",
                           "WHEEL_PULSES_FR", "WHEEL_PULSES_RL", "WHEEL_PULSES_RR"},
                          a.dbc);
  BusMessage imu_rates(codec, "IMU_RATES", {"IMU_STATUS", "RATE_X", "RATE_Y", "RATE_Z"}, a.dbc);
  BusMessage imu_accel(codec, "IMU_ACCEL", {"IMU_STATUS", "ACCEL_X", "ACCEL_Y", "ACCEL_Z"}, a.dbc);
  BusMessage esc(codec, "ESC_KINEMATICS", {"YAW_RATE", "LONG_ACCEL", "LAT_ACCEL"}, a.dbc);
  BusMessage baro(codec, "BARO", {"BARO_TEMPERATURE", "BARO_PRESSURE"}, a.dbc);
  BusMessage mag(codec, "MAGNETOMETER", {"MAG_STATUS", "MAG_X", "MAG_Y", "MAG_Z"}, a.dbc);
  BusMessage gear(codec, "GEAR", {"GEAR_POSITION"}, a.dbc);
  BusMessage steering(codec, "STEERING", {"STEERING_WHEEL_ANGLE", "STEERING_WHEEL_RATE"}, a.dbc);
  BusMessage gnss_position(codec, "GNSS_POSITION", {"GNSS_LATITUDE", "GNSS_LONGITUDE"}, a.dbc);
  BusMessage gnss_altitude(
      codec, "GNSS_ALTITUDE",
      {"GNSS_FIX_TYPE", "GNSS_ALTITUDE", "GNSS_SATELLITES", "GNSS_H_ACCURACY", "GNSS_V_ACCURACY"}, a.dbc);
  BusMessage gnss_velocity(codec, "GNSS_VELOCITY",
                           {"GNSS_SPEED_ACCURACY", "GNSS_VEL_N", "GNSS_VEL_E", "GNSS_VEL_D"}, a.dbc);
  std::array<BusMessage*, 12> all{&wheel_speeds, &wheel_pulses,  &imu_rates,     &imu_accel,
                                  &esc,          &baro,          &mag,           &gear,
                                  &steering,     &gnss_position, &gnss_altitude, &gnss_velocity};
  const auto same_cycle = [&](const BusMessage& x, const BusMessage& y) {
    if (x.cycle_ns() != y.cycle_ns()) {
      throw CliError(fmt::format("{}: {} and {} carry one sensor and need the same GenMsgCycleTime", a.dbc,
                                 x.name(), y.name()));
    }
  };
  same_cycle(wheel_speeds, wheel_pulses);
  same_cycle(imu_rates, imu_accel);
  same_cycle(gnss_position, gnss_altitude);
  same_cycle(gnss_position, gnss_velocity);

  // Latencies: transmission ends in arbitration order (ascending id), classic frames of 47 + 8 n bits.
  const can::Attribute* baud = codec.database().find_attribute("Baudrate");
  const double bitrate = baud != nullptr && std::holds_alternative<std::int64_t>(baud->value)
                             ? static_cast<double>(std::get<std::int64_t>(baud->value))
                             : 500000.0;
  std::array<BusMessage*, 12> by_id = all;
  std::sort(by_id.begin(), by_id.end(),
            [](const BusMessage* x, const BusMessage* y) { return x->id() < y->id(); });
  double bits = 0.0;
  for (BusMessage* m : by_id) {
    bits += 47.0 + 8.0 * m->length();
    m->set_latency_ns(std::llround(bits / bitrate * 1e9));
  }
  // Each sensor's own latency on top: the frame leaves that much after the instant its values describe.
  const SensorLatencies& lat = scenario.latency;
  const std::array<std::pair<BusMessage*, double>, 12> sensor_latency{{{&wheel_speeds, lat.wheels_s},
                                                                       {&wheel_pulses, lat.wheels_s},
                                                                       {&imu_rates, lat.imu_s},
                                                                       {&imu_accel, lat.imu_s},
                                                                       {&esc, lat.esc_s},
                                                                       {&baro, lat.baro_s},
                                                                       {&mag, lat.magnetometer_s},
                                                                       {&gear, lat.gear_s},
                                                                       {&steering, lat.steering_s},
                                                                       {&gnss_position, lat.gnss_s},
                                                                       {&gnss_altitude, lat.gnss_s},
                                                                       {&gnss_velocity, lat.gnss_s}}};
  for (const auto& [m, latency_s] : sensor_latency)
    m->set_latency_ns(m->latency_ns() + std::llround(latency_s * 1e9));

  nav::SimulatorConfig config = scenario.sensors;
  using nav::stream_index;
  const bool esc_only = scenario.grade == nav::ImuGrade::kAutomotiveEsc;
  const std::int64_t imu_period_ns = a.imu_rate_hz > 0.0 ? period_ns_from_rate(a.imu_rate_hz, "--imu-rate")
                                                         : (esc_only ? esc.cycle_ns() : imu_rates.cycle_ns());
  config.period_ns[stream_index(SimStream::kTruth)] =
      a.truth.empty() ? 0 : period_ns_from_rate(a.truth_rate_hz, "--truth-rate");
  config.period_ns[stream_index(SimStream::kImu)] = esc_only ? 0 : imu_period_ns;
  config.period_ns[stream_index(SimStream::kEsc)] = esc_only ? imu_period_ns : esc.cycle_ns();
  config.period_ns[stream_index(SimStream::kWheels)] = wheel_speeds.cycle_ns();
  config.period_ns[stream_index(SimStream::kSteering)] = steering.cycle_ns();
  config.period_ns[stream_index(SimStream::kGear)] = gear.cycle_ns();
  config.period_ns[stream_index(SimStream::kBaro)] = baro.cycle_ns();
  config.period_ns[stream_index(SimStream::kMagnetometer)] = mag.cycle_ns();
  config.period_ns[stream_index(SimStream::kGnss)] = a.gnss || scenario.gnss ? gnss_position.cycle_ns() : 0;
  config.wheels.counter_bits = codec.find("WHEEL_PULSES")->message().find_signal("WHEEL_PULSES_FL")->length;
  if (a.duration_s > 0.0) config.max_duration_s = a.duration_s;

  std::optional<nav::TrajectorySampler> sampler;
  if (scenario.segments) sampler.emplace(*scenario.segments);
  nav::TruthSource& truth_source = sampler ? static_cast<nav::TruthSource&>(*sampler) : *scenario.profile;
  nav::VehicleSimulator sim(truth_source, config, a.seed);

  std::unique_ptr<std::ofstream> log = open_output(a.out_log);
  std::unique_ptr<std::ofstream> truth_csv = open_output(a.truth);
  std::unique_ptr<std::ofstream> signals_csv = open_output(a.signals);
  std::optional<can::CandumpWriter> log_writer;
  if (log) log_writer.emplace(*log);
  std::optional<TrajectoryCsvWriter> truth_writer;
  if (truth_csv) truth_writer.emplace(*truth_csv);
  if (signals_csv) *signals_csv << "t,message,signal,value\n";
  const double start_s = static_cast<double>(*start_ns) * 1e-9;
  FrameQueue queue(log_writer ? &*log_writer : nullptr, a.interface);

  const auto emit = [&](BusMessage& m, std::int64_t t_ns, double t_s) {
    queue.push(*start_ns + t_ns + m.latency_ns(), m.encode());
    if (signals_csv) m.write_signals(*signals_csv, start_s + t_s);
  };
  const auto direction_label = [](nav::WheelDirection d) {
    switch (d) {
      case nav::WheelDirection::kForward:
        return "forward";
      case nav::WheelDirection::kBackward:
        return "backward";
      case nav::WheelDirection::kStandstill:
        break;
    }
    return "standstill";
  };
  const auto gear_label = [](nav::Gear g) {
    switch (g) {
      case nav::Gear::kPark:
        return "P";
      case nav::Gear::kReverse:
        return "R";
      case nav::Gear::kNeutral:
        return "N";
      case nav::Gear::kDrive:
        return "D";
      case nav::Gear::kUnknown:
        break;
    }
    return "invalid";
  };

  const auto wall_start = std::chrono::steady_clock::now();
  nav::SimEpoch e;
  nav::SimStatus status;
  double distance_m = 0.0;
  double last_speed = 0.0;
  double last_t = 0.0;
  bool first = true;
  while ((status = sim.next(e)) == nav::SimStatus::kOk) {
    queue.flush_before(*start_ns + e.t_ns);
    if (!first) distance_m += 0.5 * (std::abs(last_speed) + std::abs(e.truth.speed_mps)) * (e.t_s - last_t);
    first = false;
    last_speed = e.truth.speed_mps;
    last_t = e.t_s;
    const double t = e.t_s;
    if (e.has(SimStream::kTruth) && truth_writer) {
      const nav::Euler eu = nav::euler_from_dcm(e.truth.nav.C_b_n);
      const nav::Vec3& v = e.truth.nav.v_eb_n_mps;
      truth_writer->write({start_s + t, e.truth.nav.pos.lat_rad, e.truth.nav.pos.lon_rad, e.truth.nav.pos.h_m,
                           v.x(), v.y(), v.z(), eu.roll_rad, eu.pitch_rad, eu.yaw_rad});
    }
    if (e.has(SimStream::kImu)) {
      const double status_value = e.imu.saturated ? 2.0 : 0.0;
      imu_rates.set(0, status_value);
      imu_accel.set(0, status_value);
      for (std::size_t k = 0; k < 3; ++k) {
        imu_rates.set(k + 1, e.imu.omega_ib_b_radps(static_cast<Eigen::Index>(k)) * kRadToDeg);
        imu_accel.set(k + 1, e.imu.f_ib_b_mps2(static_cast<Eigen::Index>(k)));
      }
      emit(imu_rates, e.t_ns, t);
      emit(imu_accel, e.t_ns, t);
    }
    if (e.has(SimStream::kEsc)) {
      // ISO 8855 (y left, z up) from the body frame (y right, z down).
      esc.set(0, -e.esc.omega_ib_b_radps.z() * kRadToDeg);
      esc.set(1, e.esc.f_ib_b_mps2.x());
      esc.set(2, -e.esc.f_ib_b_mps2.y());
      emit(esc, e.t_ns, t);
    }
    if (e.has(SimStream::kWheels)) {
      for (std::size_t i = 0; i < nav::kWheelCount; ++i) {
        wheel_speeds.set(i, std::abs(e.wheels.speed_mps[i]) * kMps_kmh);
        wheel_pulses.set_label(i, direction_label(e.wheels.direction[i]));
        wheel_pulses.set(4 + i, static_cast<double>(e.wheels.pulse_count[i]));
      }
      emit(wheel_speeds, e.t_ns, t);
      emit(wheel_pulses, e.t_ns, t);
    }
    if (e.has(SimStream::kSteering)) {
      steering.set(0, -e.steering.angle_rad * kRadToDeg);
      steering.set(1, -e.steering.rate_radps * kRadToDeg);
      emit(steering, e.t_ns, t);
    }
    if (e.has(SimStream::kGear)) {
      gear.set_label(0, gear_label(e.truth.gear));
      emit(gear, e.t_ns, t);
    }
    if (e.has(SimStream::kBaro)) {
      baro.set(0, e.baro.temperature_k - kKelvin_degC);
      baro.set(1, e.baro.pressure_pa);
      emit(baro, e.t_ns, t);
    }
    if (e.has(SimStream::kMagnetometer)) {
      mag.set(0, 0.0);
      for (std::size_t k = 0; k < 3; ++k)
        mag.set(k + 1, e.magnetometer.field_b(static_cast<Eigen::Index>(k)));
      emit(mag, e.t_ns, t);
    }
    if (e.has(SimStream::kGnss)) {
      const nav::GnssMeasurement& g = e.gnss;
      gnss_position.set(0, g.fix ? g.pos.lat_rad * kRadToDeg : 0.0);
      gnss_position.set(1, g.fix ? g.pos.lon_rad * kRadToDeg : 0.0);
      gnss_altitude.set_label(0, g.fix ? "fix_3d" : "no_fix");
      gnss_altitude.set(1, g.fix ? g.pos.h_m : 0.0);
      gnss_altitude.set(2, g.satellites);
      gnss_altitude.set(3, g.fix ? g.horizontal_accuracy_m : gnss_altitude.maximum(3));
      gnss_altitude.set(4, g.fix ? g.vertical_accuracy_m : gnss_altitude.maximum(4));
      gnss_velocity.set(0, g.fix ? g.speed_accuracy_mps : gnss_velocity.maximum(0));
      for (std::size_t k = 0; k < 3; ++k) {
        gnss_velocity.set(k + 1, g.fix ? g.v_eb_n_mps(static_cast<Eigen::Index>(k)) : 0.0);
      }
      emit(gnss_position, e.t_ns, t);
      emit(gnss_altitude, e.t_ns, t);
      emit(gnss_velocity, e.t_ns, t);
    }
  }
  if (status == nav::SimStatus::kNoTruth) {
    throw CliError(
        fmt::format("{}: no profile row at t = {} s: every sensor period must be a multiple of the "
                    "profile's time step",
                    scenario.name, e.t_s));
  }
  queue.flush_before(std::numeric_limits<std::int64_t>::max());
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  for (std::ofstream* f : {log.get(), truth_csv.get(), signals_csv.get()}) {
    if (f != nullptr && !f->flush()) throw CliError("write failed");
  }

  const double simulated_s = sim.end_time_s() - truth_source.start_time_s();
  std::string saturated;  // "MESSAGE count, ..." of the values clamped to their signal's range
  for (const BusMessage* m : all) {
    if (m->saturated() > 0) {
      saturated += fmt::format("{}{} {}", saturated.empty() ? "" : ", ", m->name(), m->saturated());
    }
  }
  fmt::print(stderr, "navgw sim: scenario {} ({:.1f} s, {:.0f} m), {} IMU, seed {}\n", scenario.name,
             simulated_s, distance_m, nav::imu_grade_name(scenario.grade), a.seed);
  fmt::print(
      stderr, "  {} frames{}{}{}\n", queue.count(),
      a.out_log.empty() ? std::string(" (no --out-log)")
                        : fmt::format(" on {} -> {}", a.interface, a.out_log),
      truth_writer ? fmt::format("; truth {} rows -> {}", truth_writer->rows(), a.truth) : std::string(),
      saturated.empty() ? std::string()
                        : fmt::format("; values saturated at their signal range: {}", saturated));
  fmt::print(stderr, "  {:.1f} s of drive in {:.2f} s: {:.0f} s of drive per second\n", simulated_s, wall_s,
             simulated_s / std::max(wall_s, 1e-9));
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
