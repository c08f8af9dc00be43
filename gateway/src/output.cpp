#include "navgw/gateway/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string_view>

#include "navgw/can/e2e_dbc.hpp"

namespace navgw::gw {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double bit(std::uint8_t flags, std::uint8_t mask) {
  return (flags & mask) != 0 ? 1.0 : 0.0;
}

// The quantity behind each output signal name (dbc/nav_output.dbc). Units are the DBC's: degrees for
// latitude/longitude, radians for attitude, deg/s for gyro biases, seconds for times.
struct Quantity {
  std::string_view name;
  double (*get)(const Solution&, const OutputDiagnostics&, double slot_s);
};

#define NAVGW_Q(NAME, EXPR)                                                       \
  Quantity {                                                                      \
    NAME, [](const Solution& s, const OutputDiagnostics& d, double t) -> double { \
      (void)s;                                                                    \
      (void)d;                                                                    \
      (void)t;                                                                    \
      return EXPR;                                                                \
    }                                                                             \
  }

const std::array kQuantities{
    NAVGW_Q("NAV_MODE", static_cast<double>(s.mode)),
    NAVGW_Q("ATTITUDE_VALID", bit(s.valid, kAttitudeValid)),
    NAVGW_Q("HEADING_VALID", bit(s.valid, kHeadingValid)),
    NAVGW_Q("VELOCITY_VALID", bit(s.valid, kVelocityValid)),
    NAVGW_Q("POSITION_VALID", bit(s.valid, kPositionValid)),
    NAVGW_Q("ALTITUDE_VALID", bit(s.valid, kAltitudeValid)),
    NAVGW_Q("CALIBRATION_VALID", bit(s.valid, kCalibrationValid)),
    NAVGW_Q("ALIGNMENT_CONVERGED", bit(s.valid, kAlignmentConverged)),
    NAVGW_Q("NUMERICAL_FAULT", bit(s.valid, kNumericalFault)),
    NAVGW_Q("WHEELS_USED", bit(s.used, kSensorWheels)),
    NAVGW_Q("IMU_USED", bit(s.used, kSensorImu)),
    NAVGW_Q("ESC_USED", bit(s.used, kSensorEsc)),
    NAVGW_Q("BARO_USED", bit(s.used, kSensorBaro)),
    NAVGW_Q("MAG_USED", bit(s.used, kSensorMag)),
    NAVGW_Q("GNSS_USED", bit(s.used, kSensorGnss)),
    NAVGW_Q("GEAR_USED", bit(s.used, kSensorGear)),
    NAVGW_Q("STEERING_USED", bit(s.used, kSensorSteering)),
    NAVGW_Q("WHEELS_TIMEOUT", bit(s.timed_out, kSensorWheels)),
    NAVGW_Q("IMU_TIMEOUT", bit(s.timed_out, kSensorImu)),
    NAVGW_Q("ESC_TIMEOUT", bit(s.timed_out, kSensorEsc)),
    NAVGW_Q("BARO_TIMEOUT", bit(s.timed_out, kSensorBaro)),
    NAVGW_Q("MAG_TIMEOUT", bit(s.timed_out, kSensorMag)),
    NAVGW_Q("GNSS_TIMEOUT", bit(s.timed_out, kSensorGnss)),
    NAVGW_Q("GEAR_TIMEOUT", bit(s.timed_out, kSensorGear)),
    NAVGW_Q("STEERING_TIMEOUT", bit(s.timed_out, kSensorSteering)),
    NAVGW_Q("ZUPT_ACTIVE", bit(s.events, kZuptActive)),
    NAVGW_Q("ZARU_ACTIVE", bit(s.events, kZaruActive)),
    NAVGW_Q("WHEEL_SLIP", bit(s.events, kWheelSlip)),
    NAVGW_Q("MAG_DISTURBED", bit(s.events, kMagDisturbed)),
    NAVGW_Q("ODOMETER_REJECTED", bit(s.events, kOdometerRejected)),
    NAVGW_Q("BARO_REJECTED", bit(s.events, kBaroRejected)),
    NAVGW_Q("MAG_REJECTED", bit(s.events, kMagRejected)),
    NAVGW_Q("GNSS_REJECTED", bit(s.events, kGnssRejected)),
    NAVGW_Q("VALID_FLAGS", s.valid),
    NAVGW_Q("USED_FLAGS", s.used),
    NAVGW_Q("TIMEOUT_FLAGS", s.timed_out),
    NAVGW_Q("EVENT_FLAGS", s.events),
    NAVGW_Q("DEAD_RECKONING_TIME", s.dead_reckoning_s),
    NAVGW_Q("SOLUTION_TIME", t),
    NAVGW_Q("LATITUDE", s.lat_rad* kRadToDeg),
    NAVGW_Q("LONGITUDE", s.lon_rad* kRadToDeg),
    NAVGW_Q("ALTITUDE", s.h_m),
    NAVGW_Q("NORTH_ACCURACY", s.sigma_north_m),
    NAVGW_Q("EAST_ACCURACY", s.sigma_east_m),
    NAVGW_Q("ALTITUDE_ACCURACY", s.sigma_down_m),
    NAVGW_Q("VELOCITY_N", s.vn_mps),
    NAVGW_Q("VELOCITY_E", s.ve_mps),
    NAVGW_Q("VELOCITY_D", s.vd_mps),
    NAVGW_Q("VELOCITY_N_ACCURACY", s.sigma_vn_mps),
    NAVGW_Q("VELOCITY_E_ACCURACY", s.sigma_ve_mps),
    NAVGW_Q("VELOCITY_D_ACCURACY", s.sigma_vd_mps),
    NAVGW_Q("VELOCITY_ACCURACY", std::sqrt(s.sigma_vn_mps* s.sigma_vn_mps + s.sigma_ve_mps * s.sigma_ve_mps +
                                           s.sigma_vd_mps * s.sigma_vd_mps)),
    NAVGW_Q("ROLL", s.roll_rad),
    NAVGW_Q("PITCH", s.pitch_rad),
    NAVGW_Q("HEADING", s.heading_rad),
    NAVGW_Q("ROLL_ACCURACY", s.sigma_roll_rad),
    NAVGW_Q("PITCH_ACCURACY", s.sigma_pitch_rad),
    NAVGW_Q("HEADING_ACCURACY", s.sigma_heading_rad),
    NAVGW_Q("RATE_X", s.rate_x_radps),
    NAVGW_Q("RATE_Y", s.rate_y_radps),
    NAVGW_Q("RATE_Z", s.rate_z_radps),
    NAVGW_Q("ACCEL_X", s.accel_x_mps2),
    NAVGW_Q("ACCEL_Y", s.accel_y_mps2),
    NAVGW_Q("ACCEL_Z", s.accel_z_mps2),
    NAVGW_Q("DISTANCE", std::abs(s.distance_m)),
    NAVGW_Q("SPEED", s.speed_mps),
    NAVGW_Q("ODO_SCALE_ERROR", s.odo_scale_error),
    NAVGW_Q("MOUNT_YAW", s.mount_yaw_rad),
    NAVGW_Q("BARO_BIAS", s.baro_bias_m),
    NAVGW_Q("GYRO_BIAS_X", s.gyro_bias_x_radps* kRadToDeg),
    NAVGW_Q("GYRO_BIAS_Y", s.gyro_bias_y_radps* kRadToDeg),
    NAVGW_Q("GYRO_BIAS_Z", s.gyro_bias_z_radps* kRadToDeg),
    NAVGW_Q("ACCEL_BIAS_X", s.accel_bias_x_mps2),
    NAVGW_Q("ACCEL_BIAS_Y", s.accel_bias_y_mps2),
    NAVGW_Q("ACCEL_BIAS_Z", s.accel_bias_z_mps2),
    NAVGW_Q("REJECTED_CHECKSUM", static_cast<double>(d.rejected_checksum % 4096)),
    NAVGW_Q("REJECTED_COUNTER", static_cast<double>(d.rejected_counter % 4096)),
    NAVGW_Q("REJECTED_LENGTH", static_cast<double>(d.rejected_length % 256)),
    NAVGW_Q("REJECTED_RANGE", static_cast<double>(d.rejected_range % 256)),
    NAVGW_Q("TX_DROPPED", static_cast<double>(d.tx_dropped % 256)),
};
#undef NAVGW_Q

const Quantity* find_quantity(std::string_view name) {
  const auto it =
      std::find_if(kQuantities.begin(), kQuantities.end(), [&](const Quantity& q) { return q.name == name; });
  return it == kQuantities.end() ? nullptr : &*it;
}

}  // namespace

OutputScheduler::OutputScheduler(const OutputConfig& config, std::shared_ptr<const can::Database> database)
    : database_(std::move(database)), codec_(std::make_unique<can::Codec>(database_)) {
  const std::string dbc = config.dbc.string();
  for (const auto& entry : config.messages) {
    if (codec_->find(entry.first) == nullptr)
      throw ConfigError(fmt::format("output.messages.{}: no such message in {}", entry.first, dbc));
  }
  std::set<std::pair<std::uint32_t, bool>> ids;
  for (const can::MessageCodec& mc : codec_->messages()) {
    const can::Message& m = mc.message();
    const auto over = config.messages.find(m.name());
    const OutputMessageConfig oc = over == config.messages.end() ? OutputMessageConfig{} : over->second;
    const bool fd_message = mc.is_fd();
    const bool default_enabled =
        config.fd_single_frame ? (fd_message || m.name() == "NAV_DIAGNOSTICS") : !fd_message;
    const bool enabled = over == config.messages.end() ? default_enabled : oc.enabled;
    if (!enabled) continue;
    Scheduled s;
    s.codec = &mc;
    s.id = oc.id.value_or(m.id());
    s.extended = oc.extended.value_or(m.is_extended());
    const double rate_hz =
        oc.rate_hz
            ? *oc.rate_hz
            : (m.cycle_time_ms().value_or(0) > 0 ? 1000.0 / static_cast<double>(*m.cycle_time_ms()) : 0.0);
    if (!(rate_hz > 0))
      throw ConfigError(
          fmt::format("{}: output message {} has no GenMsgCycleTime: set output.messages.{}.rate_hz", dbc,
                      m.name(), m.name()));
    s.period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
    if (!ids.insert({s.id, s.extended}).second)
      throw ConfigError(fmt::format("{}: output message {} uses id 0x{:X}, already used by another output",
                                    dbc, m.name(), s.id));
    const can::E2eFromDbc e2e = can::e2e_profile_from_dbc(m);
    if (!e2e.error.empty()) throw ConfigError(fmt::format("{}: {}", dbc, e2e.error));
    if (e2e.profile) s.protector.emplace(*e2e.profile);
    for (std::size_t i = 0; i < m.signals().size(); ++i) {
      const std::string& sig = m.signals()[i].name;
      // The protector fills the E2E fields after encoding.
      if (e2e.profile && (sig == "CRC" || sig == "CHECKSUM" || sig == "ALIVE" || sig == "COUNTER")) continue;
      const Quantity* q = find_quantity(sig);
      if (q == nullptr)
        throw ConfigError(fmt::format("{}: {}.{} is not a quantity navgw publishes", dbc, m.name(), sig));
      s.fields.push_back({i, q->get});
    }
    s.values.assign(m.signals().size(), std::nullopt);
    messages_.push_back(std::move(s));
  }
  if (messages_.empty()) throw ConfigError(fmt::format("{}: no output message is enabled", dbc));
}

void OutputScheduler::emit(Scheduled& m, std::int64_t slot_ns, const Solution& s, const OutputDiagnostics& d,
                           const Sink& sink) {
  const double slot_s = static_cast<double>(slot_ns) * 1e-9;
  std::fill(m.values.begin(), m.values.end(), std::nullopt);
  for (const Field& f : m.fields)
    m.values[f.signal] = f.get(s, d, slot_s);
  can::Frame frame;
  std::array<can::EncodeIssue, 4> issues{};
  const can::EncodeResult r = m.codec->encode(m.values, frame, can::RangePolicy::kSaturate, issues);
  if (!r.ok) return;  // only non-finite values fail under saturation: the frame is withheld
  if (r.issue_count > 0) ++counters_.saturated;
  frame.id = m.id;
  frame.extended = m.extended;
  if (m.protector) m.protector->protect(frame);
  ++counters_.frames;
  ++m.frames;
  sink(slot_ns, frame);
}

void OutputScheduler::advance(std::int64_t now_ns, const Solution& solution,
                              const OutputDiagnostics& diagnostics, const Sink& sink) {
  if (!started_) {
    // The first slot of each message is the first multiple of its period after now.
    for (Scheduled& m : messages_)
      m.next_ns = (now_ns / m.period_ns + 1) * m.period_ns;
    started_ = true;
    return;
  }
  for (;;) {
    // The earliest due slot across messages; ties in DBC order, so the frame order is deterministic.
    Scheduled* due = nullptr;
    for (Scheduled& m : messages_)
      if (m.next_ns <= now_ns && (due == nullptr || m.next_ns < due->next_ns)) due = &m;
    if (due == nullptr) return;
    // After a gap longer than a period only the latest slot is sent: stale slots carry nothing new.
    const std::int64_t behind = (now_ns - due->next_ns) / due->period_ns;
    if (behind > 0) {
      counters_.skipped_slots += static_cast<std::uint64_t>(behind);
      due->next_ns += behind * due->period_ns;
    }
    emit(*due, due->next_ns, solution, diagnostics, sink);
    due->next_ns += due->period_ns;
  }
}

std::int64_t OutputScheduler::next_slot_ns() const noexcept {
  std::int64_t next = std::numeric_limits<std::int64_t>::max();
  for (const Scheduled& m : messages_)
    next = std::min(next, m.next_ns);
  return next;
}

std::vector<OutputMessageCount> OutputScheduler::message_counts() const {
  std::vector<OutputMessageCount> out;
  out.reserve(messages_.size());
  for (const Scheduled& m : messages_)
    out.push_back({m.codec->message().name(), m.id, m.extended, m.frames});
  return out;
}

std::vector<IdFilter> OutputScheduler::owned_ids() const {
  std::vector<IdFilter> ids;
  ids.reserve(messages_.size());
  for (const Scheduled& m : messages_)
    ids.push_back({m.id, m.extended});
  return ids;
}

}  // namespace navgw::gw
