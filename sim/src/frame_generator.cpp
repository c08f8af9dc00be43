#include "navgw/sim/frame_generator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <queue>
#include <utility>
#include <variant>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kMps_kmh = 3.6;
constexpr double kKelvin_degC = 273.15;

[[noreturn]] void fail(std::initializer_list<std::string_view> parts) {
  std::string message;
  for (std::string_view p : parts)
    message += p;
  throw FrameGeneratorError(message);
}

// One message of the bus contract: its codec, the signals the simulator sets, E2E protection, and the
// latency of its frames.
class BusMessage {
 public:
  BusMessage(const can::Codec& codec, std::string_view name, SimStream sensor,
             std::initializer_list<std::string_view> signals, std::string_view dbc_name)
      : name_(name), sensor_(sensor) {
    codec_ = codec.find(name);
    if (codec_ == nullptr) fail({dbc_name, ": no message ", name});
    for (std::string_view s : signals) {
      const std::optional<std::size_t> i = codec_->message().signal_index(s);
      if (!i) fail({dbc_name, ": message ", name, " has no signal ", s});
      signal_index_.push_back(*i);
    }
    can::E2eFromDbc e2e = can::e2e_profile_from_dbc(codec_->message());
    if (!e2e.error.empty()) fail({dbc_name, ": ", name, ": ", e2e.error});
    if (e2e.profile) protector_.emplace(*e2e.profile);
    values_.resize(codec_->signal_count());
    const std::optional<std::int64_t> cycle_ms = codec_->message().cycle_time_ms();
    if (!cycle_ms || *cycle_ms <= 0) fail({dbc_name, ": ", name, " has no GenMsgCycleTime"});
    cycle_ns_ = *cycle_ms * 1'000'000;
  }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] SimStream sensor() const noexcept { return sensor_; }
  [[nodiscard]] std::int64_t cycle_ns() const noexcept { return cycle_ns_; }
  [[nodiscard]] std::uint32_t id() const noexcept { return codec_->message().id(); }
  [[nodiscard]] std::uint32_t length() const noexcept { return codec_->message().length(); }
  [[nodiscard]] std::int64_t latency_ns() const noexcept { return latency_ns_; }
  void set_latency_ns(std::int64_t ns) noexcept { latency_ns_ = ns; }
  [[nodiscard]] std::uint64_t saturated() const noexcept { return saturated_; }

  // Signal k (of the constructor's list) to a physical value.
  void set(std::size_t k, double value) noexcept { values_[signal_index_[k]] = value; }
  // Signal k to the raw value of its VAL_ label (which the DBC must have).
  void set_label(std::size_t k, std::string_view label) {
    const std::optional<std::int64_t> raw = codec_->raw_for_label(signal_index_[k], label);
    if (!raw) fail({name_, ": signal ", signal_name(k), " has no value '", label, "'"});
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
      fail({name_, ".", codec_->message().signals()[first.signal].name, ": cannot encode (",
            can::describe(first.kind), ")"});
    }
    saturated_ += r.issue_count;
    if (protector_) protector_->protect(frame);
    return frame;
  }
  // The values set, to the sink.
  void report_values(FrameSink& sink, double t_s) const {
    for (std::size_t k = 0; k < signal_index_.size(); ++k)
      sink.value(t_s, name_, signal_name(k), *values_[signal_index_[k]]);
  }

 private:
  std::string name_;
  SimStream sensor_;
  const can::MessageCodec* codec_ = nullptr;
  std::vector<std::size_t> signal_index_;
  std::vector<std::optional<double>> values_;
  std::optional<can::E2eProtector> protector_;
  std::int64_t cycle_ns_ = 0;
  std::int64_t latency_ns_ = 0;
  std::uint64_t saturated_ = 0;
};

const char* direction_label(WheelDirection d) {
  switch (d) {
    case WheelDirection::kForward:
      return "forward";
    case WheelDirection::kBackward:
      return "backward";
    case WheelDirection::kStandstill:
      break;
  }
  return "standstill";
}

const char* gear_label(Gear g) {
  switch (g) {
    case Gear::kPark:
      return "P";
    case Gear::kReverse:
      return "R";
    case Gear::kNeutral:
      return "N";
    case Gear::kDrive:
      return "D";
    case Gear::kUnknown:
      break;
  }
  return "invalid";
}

// The messages of the bus contract, bound in this order (which the errors and the saturation summary
// follow).
struct BusMessages {
  BusMessages(const can::Codec& codec, std::string_view dbc)
      : wheel_speeds(codec, "WHEEL_SPEEDS", SimStream::kWheels,
                     {"WHEEL_SPEED_FL", "WHEEL_SPEED_FR", "WHEEL_SPEED_RL", "WHEEL_SPEED_RR"}, dbc),
        wheel_pulses(codec, "WHEEL_PULSES", SimStream::kWheels,
                     {"WHEEL_DIR_FL", "WHEEL_DIR_FR", "WHEEL_DIR_RL", "WHEEL_DIR_RR", "WHEEL_PULSES_FL",
                      "WHEEL_PULSES_FR", "WHEEL_PULSES_RL", "WHEEL_PULSES_RR"},
                     dbc),
        imu_rates(codec, "IMU_RATES", SimStream::kImu, {"IMU_STATUS", "RATE_X", "RATE_Y", "RATE_Z"}, dbc),
        imu_accel(codec, "IMU_ACCEL", SimStream::kImu, {"IMU_STATUS", "ACCEL_X", "ACCEL_Y", "ACCEL_Z"}, dbc),
        esc(codec, "ESC_KINEMATICS", SimStream::kEsc, {"YAW_RATE", "LONG_ACCEL", "LAT_ACCEL"}, dbc),
        baro(codec, "BARO", SimStream::kBaro, {"BARO_TEMPERATURE", "BARO_PRESSURE"}, dbc),
        mag(codec, "MAGNETOMETER", SimStream::kMagnetometer, {"MAG_STATUS", "MAG_X", "MAG_Y", "MAG_Z"}, dbc),
        gear(codec, "GEAR", SimStream::kGear, {"GEAR_POSITION"}, dbc),
        steering(codec, "STEERING", SimStream::kSteering, {"STEERING_WHEEL_ANGLE", "STEERING_WHEEL_RATE"},
                 dbc),
        gnss_position(codec, "GNSS_POSITION", SimStream::kGnss, {"GNSS_LATITUDE", "GNSS_LONGITUDE"}, dbc),
        gnss_altitude(
            codec, "GNSS_ALTITUDE", SimStream::kGnss,
            {"GNSS_FIX_TYPE", "GNSS_ALTITUDE", "GNSS_SATELLITES", "GNSS_H_ACCURACY", "GNSS_V_ACCURACY"}, dbc),
        gnss_velocity(codec, "GNSS_VELOCITY", SimStream::kGnss,
                      {"GNSS_SPEED_ACCURACY", "GNSS_VEL_N", "GNSS_VEL_E", "GNSS_VEL_D"}, dbc) {}

  [[nodiscard]] std::array<BusMessage*, 12> all() noexcept {
    return {&wheel_speeds, &wheel_pulses, &imu_rates, &imu_accel,     &esc,           &baro,
            &mag,          &gear,         &steering,  &gnss_position, &gnss_altitude, &gnss_velocity};
  }

  // Sets the values of each message due at epoch `e` and hands it to emit(message).
  template <class Emit>
  void encode_epoch(const SimEpoch& e, Emit&& emit) {
    if (e.has(SimStream::kImu)) {
      const double status_value = e.imu.saturated ? 2.0 : 0.0;
      imu_rates.set(0, status_value);
      imu_accel.set(0, status_value);
      for (std::size_t k = 0; k < 3; ++k) {
        imu_rates.set(k + 1, e.imu.omega_ib_b_radps(static_cast<Eigen::Index>(k)) * kRadToDeg);
        imu_accel.set(k + 1, e.imu.f_ib_b_mps2(static_cast<Eigen::Index>(k)));
      }
      emit(imu_rates);
      emit(imu_accel);
    }
    if (e.has(SimStream::kEsc)) {
      // ISO 8855 (y left, z up) from the body frame (y right, z down).
      esc.set(0, -e.esc.omega_ib_b_radps.z() * kRadToDeg);
      esc.set(1, e.esc.f_ib_b_mps2.x());
      esc.set(2, -e.esc.f_ib_b_mps2.y());
      emit(esc);
    }
    if (e.has(SimStream::kWheels)) {
      for (std::size_t i = 0; i < kWheelCount; ++i) {
        wheel_speeds.set(i, std::abs(e.wheels.speed_mps[i]) * kMps_kmh);
        wheel_pulses.set_label(i, direction_label(e.wheels.direction[i]));
        wheel_pulses.set(4 + i, static_cast<double>(e.wheels.pulse_count[i]));
      }
      emit(wheel_speeds);
      emit(wheel_pulses);
    }
    if (e.has(SimStream::kSteering)) {
      steering.set(0, -e.steering.angle_rad * kRadToDeg);
      steering.set(1, -e.steering.rate_radps * kRadToDeg);
      emit(steering);
    }
    if (e.has(SimStream::kGear)) {
      gear.set_label(0, gear_label(e.truth.gear));
      emit(gear);
    }
    if (e.has(SimStream::kBaro)) {
      baro.set(0, e.baro.temperature_k - kKelvin_degC);
      baro.set(1, e.baro.pressure_pa);
      emit(baro);
    }
    if (e.has(SimStream::kMagnetometer)) {
      mag.set(0, 0.0);
      for (std::size_t k = 0; k < 3; ++k)
        mag.set(k + 1, e.magnetometer.field_b(static_cast<Eigen::Index>(k)));
      emit(mag);
    }
    if (e.has(SimStream::kGnss)) encode_gnss(e.gnss, emit);
  }

  template <class Emit>
  void encode_gnss(const GnssMeasurement& g, Emit&& emit) {
    // Without a fix the position and velocity read 0 and the accuracies their maximum ("not available").
    gnss_position.set(0, g.fix ? g.pos.lat_rad * kRadToDeg : 0.0);
    gnss_position.set(1, g.fix ? g.pos.lon_rad * kRadToDeg : 0.0);
    gnss_altitude.set_label(0, g.fix ? "fix_3d" : "no_fix");
    gnss_altitude.set(1, g.fix ? g.pos.h_m : 0.0);
    gnss_altitude.set(2, g.satellites);
    gnss_altitude.set(3, g.fix ? g.horizontal_accuracy_m : gnss_altitude.maximum(3));
    gnss_altitude.set(4, g.fix ? g.vertical_accuracy_m : gnss_altitude.maximum(4));
    gnss_velocity.set(0, g.fix ? g.speed_accuracy_mps : gnss_velocity.maximum(0));
    for (std::size_t k = 0; k < 3; ++k)
      gnss_velocity.set(k + 1, g.fix ? g.v_eb_n_mps(static_cast<Eigen::Index>(k)) : 0.0);
    emit(gnss_position);
    emit(gnss_altitude);
    emit(gnss_velocity);
  }

  BusMessage wheel_speeds;
  BusMessage wheel_pulses;
  BusMessage imu_rates;
  BusMessage imu_accel;
  BusMessage esc;
  BusMessage baro;
  BusMessage mag;
  BusMessage gear;
  BusMessage steering;
  BusMessage gnss_position;
  BusMessage gnss_altitude;
  BusMessage gnss_velocity;
};

// Time-ordered output of frames whose stamps lie up to a few milliseconds after the epoch that made them.
class FrameQueue {
 public:
  void push(std::int64_t t_ns, const can::Frame& frame) {
    queue_.push({t_ns, sequence_++, frame});
    ++count_;
  }
  // Hands every frame stamped before t_ns to the sink.
  void flush_before(std::int64_t t_ns, FrameSink& sink) {
    while (!queue_.empty() && queue_.top().t_ns < t_ns) {
      sink.frame(queue_.top().t_ns, queue_.top().frame);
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
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  std::uint64_t sequence_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace

struct FrameGenerator::Impl {
  Impl(std::shared_ptr<const can::Database> dbc, std::string_view dbc_name)
      : codec(std::move(dbc)), messages(codec, dbc_name) {}

  can::Codec codec;
  BusMessages messages;  // with their bus latencies; each run works on a copy
  unsigned wheel_counter_bits = 0;
};

FrameGenerator::FrameGenerator(std::shared_ptr<const can::Database> dbc, std::string_view dbc_name)
    : impl_(std::make_unique<Impl>(std::move(dbc), dbc_name)) {
  BusMessages& m = impl_->messages;
  const auto same_cycle = [&](const BusMessage& x, const BusMessage& y) {
    if (x.cycle_ns() != y.cycle_ns())
      fail({dbc_name, ": ", x.name(), " and ", y.name(),
            " carry one sensor and need the same GenMsgCycleTime"});
  };
  same_cycle(m.wheel_speeds, m.wheel_pulses);
  same_cycle(m.imu_rates, m.imu_accel);
  same_cycle(m.gnss_position, m.gnss_altitude);
  same_cycle(m.gnss_position, m.gnss_velocity);

  // Latencies: transmission ends in arbitration order (ascending id), classic frames of 47 + 8 n bits.
  const can::Attribute* baud = impl_->codec.database().find_attribute("Baudrate");
  const double bitrate = baud != nullptr && std::holds_alternative<std::int64_t>(baud->value)
                             ? static_cast<double>(std::get<std::int64_t>(baud->value))
                             : 500000.0;
  std::array<BusMessage*, 12> by_id = m.all();
  std::sort(by_id.begin(), by_id.end(),
            [](const BusMessage* x, const BusMessage* y) { return x->id() < y->id(); });
  double bits = 0.0;
  for (BusMessage* message : by_id) {
    bits += 47.0 + 8.0 * message->length();
    message->set_latency_ns(std::llround(bits / bitrate * 1e9));
  }
  impl_->wheel_counter_bits =
      impl_->codec.find("WHEEL_PULSES")->message().find_signal("WHEEL_PULSES_FL")->length;
}

FrameGenerator::~FrameGenerator() = default;
FrameGenerator::FrameGenerator(FrameGenerator&&) noexcept = default;
FrameGenerator& FrameGenerator::operator=(FrameGenerator&&) noexcept = default;

FrameGeneratorSummary FrameGenerator::run(TruthSource& truth, const FrameGeneratorConfig& config,
                                          FrameSink& sink) const {
  BusMessages m = impl_->messages;  // fresh alive counters and saturation counts
  // Each sensor's own latency on top: the frame leaves that much after the instant its values describe.
  for (BusMessage* message : m.all()) {
    message->set_latency_ns(message->latency_ns() +
                            std::llround(config.sensor_latency_s[stream_index(message->sensor())] * 1e9));
  }

  SimulatorConfig sensors = config.sensors;
  const bool esc_only = config.imu_grade == ImuGrade::kAutomotiveEsc;
  const std::int64_t imu_period_ns = config.imu_period_ns > 0 ? config.imu_period_ns
                                     : esc_only               ? m.esc.cycle_ns()
                                                              : m.imu_rates.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kTruth)] = config.truth_period_ns;
  sensors.period_ns[stream_index(SimStream::kImu)] = esc_only ? 0 : imu_period_ns;
  sensors.period_ns[stream_index(SimStream::kEsc)] = esc_only ? imu_period_ns : m.esc.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kWheels)] = m.wheel_speeds.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kSteering)] = m.steering.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kGear)] = m.gear.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kBaro)] = m.baro.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kMagnetometer)] = m.mag.cycle_ns();
  sensors.period_ns[stream_index(SimStream::kGnss)] = config.gnss ? m.gnss_position.cycle_ns() : 0;
  sensors.wheels.counter_bits = impl_->wheel_counter_bits;
  VehicleSimulator sim(truth, sensors, config.seed);

  const double start_s = static_cast<double>(config.start_ns) * 1e-9;
  FrameQueue queue;
  FrameGeneratorSummary summary;
  SimEpoch e;
  SimStatus status;
  double last_speed = 0.0;
  double last_t = 0.0;
  bool first = true;
  while ((status = sim.next(e)) == SimStatus::kOk) {
    queue.flush_before(config.start_ns + e.t_ns, sink);
    if (!first)
      summary.distance_m += 0.5 * (std::abs(last_speed) + std::abs(e.truth.speed_mps)) * (e.t_s - last_t);
    first = false;
    last_speed = e.truth.speed_mps;
    last_t = e.t_s;
    const double t_s = start_s + e.t_s;
    if (e.has(SimStream::kTruth)) sink.truth(t_s, e.truth);
    m.encode_epoch(e, [&](BusMessage& message) {
      queue.push(config.start_ns + e.t_ns + message.latency_ns(), message.encode());
      message.report_values(sink, t_s);
    });
  }
  if (status == SimStatus::kNoTruth) {
    summary.no_truth_at_s = e.t_s;
    return summary;
  }
  queue.flush_before(std::numeric_limits<std::int64_t>::max(), sink);

  summary.simulated_s = sim.end_time_s() - truth.start_time_s();
  summary.frames = queue.count();
  for (const BusMessage* message : m.all())
    if (message->saturated() > 0) summary.saturated.push_back({message->name(), message->saturated()});
  return summary;
}

}  // namespace navgw::nav
