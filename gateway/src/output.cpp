#include "navgw/gateway/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string_view>
#include <utility>
#include <variant>

#include "navgw/can/e2e_dbc.hpp"

namespace navgw::gw {
namespace {

// A bitrate attribute of the output DBC (network level, INT or FLOAT), else `fallback`.
double bitrate_of(const can::Database& db, std::string_view attribute, double fallback) {
  const can::Attribute* a = db.find_attribute(attribute);
  if (a == nullptr) return fallback;
  const double v = std::holds_alternative<std::int64_t>(a->value)
                       ? static_cast<double>(std::get<std::int64_t>(a->value))
                       : (std::holds_alternative<double>(a->value) ? std::get<double>(a->value) : 0.0);
  return v > 0 ? v : fallback;
}

// A lower bound on the time one frame of `bytes` occupies the bus, seconds: its bits without stuff bits
// (ISO 11898-1:2015). Classical: 47 + 8 n bits (a 29-bit id adds 20) at the nominal rate. CAN FD: the
// 29 arbitration and end-of-frame bits (+20) at the nominal rate, 8 n + 27 bits (DLC, data, stuff count,
// CRC-17; CRC-21 above 16 bytes: + 4) at the data rate.
double frame_time_s(std::uint32_t bytes, bool extended, bool fd, double nominal_bps, double data_bps) {
  const double id_bits = extended ? 20.0 : 0.0;
  const double data_bits = 8.0 * bytes;
  if (!fd) return (47.0 + id_bits + data_bits) / nominal_bps;
  return (29.0 + id_bits) / nominal_bps + (data_bits + (bytes > 16 ? 31.0 : 27.0)) / data_bps;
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
  // Bitrates: the DBC's "Baudrate" and "BaudrateCANFD", else the fastest a bus can be (1 Mbit/s classical,
  // 8 Mbit/s CAN FD data phase), so that only a load no bus can carry is refused.
  const double nominal_bps = bitrate_of(*database_, "Baudrate", 1e6);
  const double data_bps = bitrate_of(*database_, "BaudrateCANFD", 8e6);
  double bus_load = 0.0;  // seconds of bus time per second
  std::pair<double, std::string> largest{0.0, ""};
  for (const can::MessageCodec& mc : codec_->messages()) {
    const can::Message& m = mc.message();
    const auto over = config.messages.find(m.name());
    const OutputMessageConfig oc = over == config.messages.end() ? OutputMessageConfig{} : over->second;
    const bool fd_message = mc.is_fd();
    const bool default_enabled =
        config.fd_single_frame
            ? (fd_message || m.name() == "NAV_DIAGNOSTICS" || m.name() == "NAV_INTEGRITY" ||
               m.name() == "NAV_FILTER_REJECTS" || m.name() == "NAV_EVENTS")
            : !fd_message;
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
    const double load = rate_hz * frame_time_s(m.length(), s.extended, fd_message, nominal_bps, data_bps);
    bus_load += load;
    largest = std::max(largest, std::pair<double, std::string>{load, m.name()});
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
      const OutputQuantity* q = find_output_quantity(sig);
      if (q == nullptr)
        throw ConfigError(fmt::format("{}: {}.{} is not a quantity navgw publishes", dbc, m.name(), sig));
      std::optional<double> not_available;
      if (const std::optional<std::int64_t> raw = s.codec->raw_for_label(i, "not_available")) {
        const can::Signal& signal = m.signals()[i];
        not_available = static_cast<double>(*raw) * signal.factor + signal.offset;
      }
      s.fields.push_back({i, q->get, not_available});
    }
    s.values.assign(m.signals().size(), std::nullopt);
    messages_.push_back(std::move(s));
  }
  if (messages_.empty()) throw ConfigError(fmt::format("{}: no output message is enabled", dbc));
  if (bus_load > 1.0) {
    throw ConfigError(
        fmt::format("output.messages.{}.rate_hz: the output messages need {:.0f} % of a {:.0f} bit/s bus "
                    "({} alone {:.0f} %); lower the rates or disable messages",
                    largest.second, bus_load * 100.0, nominal_bps, largest.second, largest.first * 100.0));
  }
}

void OutputScheduler::emit(Scheduled& m, std::int64_t slot_ns, const Solution& s, const OutputDiagnostics& d,
                           const Sink& sink) {
  const double slot_s = static_cast<double>(slot_ns) * 1e-9;
  std::fill(m.values.begin(), m.values.end(), std::nullopt);
  for (const Field& f : m.fields) {
    const double v = f.get(s, d, slot_s);
    m.values[f.signal] = !std::isfinite(v) && f.not_available ? *f.not_available : v;
  }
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
    update_next_slot();
    return;
  }
  for (;;) {
    // The earliest due slot across messages; ties in DBC order, so the frame order is deterministic.
    Scheduled* due = nullptr;
    for (Scheduled& m : messages_)
      if (m.next_ns <= now_ns && (due == nullptr || m.next_ns < due->next_ns)) due = &m;
    if (due == nullptr) {
      update_next_slot();
      return;
    }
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

void OutputScheduler::update_next_slot() noexcept {
  next_slot_ns_ = std::numeric_limits<std::int64_t>::max();
  for (const Scheduled& m : messages_)
    next_slot_ns_ = std::min(next_slot_ns_, m.next_ns);
}

std::vector<OutputMessageCount> OutputScheduler::message_counts() const {
  std::vector<OutputMessageCount> out;
  out.reserve(messages_.size());
  for (const Scheduled& m : messages_)
    out.push_back({m.codec->message().name(), m.id, m.extended, m.frames});
  return out;
}

std::vector<can::IdFilter> OutputScheduler::owned_ids() const {
  std::vector<can::IdFilter> ids;
  ids.reserve(messages_.size());
  for (const Scheduled& m : messages_)
    ids.push_back({m.id, m.extended});
  return ids;
}

}  // namespace navgw::gw
