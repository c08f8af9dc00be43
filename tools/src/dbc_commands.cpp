#include "navgw/tools/dbc_commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <system_error>

#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/frame_text.hpp"
#include "navgw/tools/input_error.hpp"
#include "navgw/tools/text_escape.hpp"

namespace navgw::gw {
namespace {

using Out = std::back_insert_iterator<std::string>;

// ---------------------------------------------------------------------------------------------------------
// JSON pieces

// Shortest representation that reads back to the same double; null for NaN and infinities.
void append_json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  fmt::format_to(Out(out), "{}", v);
}

// Seconds with 6 fraction digits (9 if the log had more), exactly from the integer nanoseconds.
void append_seconds(std::string& out, std::int64_t t_ns) {
  const bool negative = t_ns < 0;
  const std::uint64_t magnitude =
      negative ? 0U - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
  const std::uint64_t seconds = magnitude / 1'000'000'000U;
  const std::uint64_t ns = magnitude % 1'000'000'000U;
  if (negative) out += '-';
  if (ns % 1000U == 0U) {
    fmt::format_to(Out(out), "{}.{:06d}", seconds, ns / 1000U);
  } else {
    fmt::format_to(Out(out), "{}.{:09d}", seconds, ns);
  }
}

// A number as a human reads it in a table or message ("0.01", "-67.67", "250").
// 15 significant digits: a decoded raw * factor + offset such as 29 * 0.0001 reads 0.0029, not the
// shortest round-trip form 0.0029000000000000002 (JSON keeps that exact form for machines).
std::string number(double v) {
  return fmt::format("{:.15g}", v);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Loading

std::shared_ptr<const can::Database> load_dbc_or_throw(const std::string& path) {
  can::DbcLoad r = can::load_dbc_for_use(path);
  if (!r.ok()) throw InputError(r.error);
  return std::move(r.database);
}

std::pair<std::string, std::string> parse_bus_binding(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size()) {
    throw InputError(fmt::format("--bus '{}': expected BUS=FILE.dbc, e.g. can0=powertrain.dbc", text));
  }
  return {std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

// ---------------------------------------------------------------------------------------------------------
// decode

FrameDecoder::FrameDecoder(std::vector<DbcSource> sources, DecodeOptions options) : options_(options) {
  if (sources.empty()) throw InputError("no DBC given");
  std::size_t max_signals = 0;
  for (DbcSource& s : sources) {
    Source src;
    src.path = std::move(s.path);
    src.bus = std::move(s.bus);
    src.codec = std::make_unique<can::Codec>(std::move(s.database), can::CodecOptions{options.j1939});
    for (const can::MessageCodec& m : src.codec->messages()) {
      can::E2eFromDbc e2e = can::e2e_profile_from_dbc(m.message(), options.checksum);
      if (!e2e.error.empty()) e2e_problems_.push_back(fmt::format("{}: {}", src.path, e2e.error));
      src.profiles.push_back(std::move(e2e.profile));
    }
    max_signals = std::max(max_signals, src.codec->max_signal_count());
    sources_.push_back(std::move(src));
  }
  values_.resize(max_signals);
}

FrameDecoder::BusState& FrameDecoder::bus_state(std::string_view name) {
  for (BusState& b : buses_) {
    if (b.name == name) return b;
  }
  BusState b;
  b.name = std::string(name);
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    if (sources_[i].bus == name) b.sources.push_back(i);
  }
  if (b.sources.empty()) {
    for (std::size_t i = 0; i < sources_.size(); ++i) {
      if (sources_[i].bus.empty()) b.sources.push_back(i);
    }
  }
  buses_.push_back(std::move(b));
  return buses_.back();
}

bool FrameDecoder::decode(const can::CandumpRecord& record, std::string& out) {
  ++summary_.frames;
  const can::Frame& frame = record.frame;
  if (!frame.is_data()) {
    ++summary_.not_data;
    return false;
  }
  BusState& bus = bus_state(record.iface);
  const can::MessageCodec* message = nullptr;
  std::size_t source = 0;
  for (std::size_t s : bus.sources) {
    message = sources_[s].codec->find(frame);
    if (message != nullptr) {
      source = s;
      break;
    }
  }
  if (message == nullptr) {
    ++summary_.unknown;
    ++summary_.unknown_ids[{frame.extended, frame.id}];
    return false;
  }
  const can::Codec& codec = *sources_[source].codec;
  const auto message_index = static_cast<std::size_t>(message - codec.messages().data());
  const can::DecodeResult result = message->decode(frame, values_);
  const std::vector<can::Signal>& signals = message->message().signals();

  std::vector<std::string> errors;
  if (result.length != can::LengthCheck::kExact) {
    errors.push_back(
        fmt::format("length: {} bytes, the DBC says {}", frame.len, message->message().length()));
  }
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (message->out_of_range(i, values_[i])) {
      errors.push_back(fmt::format("range: {} = {} is outside [{}, {}]", signals[i].name,
                                   number(values_[i].value), number(signals[i].minimum),
                                   number(signals[i].maximum)));
    }
  }
  if (const std::optional<can::E2eProfile>& profile = sources_[source].profiles[message_index]) {
    can::E2eChecker& checker = bus.checkers.try_emplace({source, message_index}, *profile).first->second;
    const can::E2eResult e2e = checker.check(frame);
    switch (e2e.status) {
      case can::E2eStatus::kOk:
        break;
      case can::E2eStatus::kBadChecksum:
        errors.push_back(fmt::format("checksum: {} (0x{:02X}, expected 0x{:02X})", can::describe(e2e.status),
                                     frame.data[profile->checksum.byte],
                                     checker.codec().compute_checksum(frame)));
        break;
      case can::E2eStatus::kCounterRepeated:
      case can::E2eStatus::kCounterJump:
        errors.push_back(
            fmt::format("counter: {} ({})", can::describe(e2e.status), checker.codec().counter(frame)));
        break;
      case can::E2eStatus::kTooShort:
        errors.push_back(fmt::format("e2e: {}", can::describe(e2e.status)));
        break;
    }
  }
  ++summary_.decoded;
  if (!errors.empty()) ++summary_.frames_with_errors;

  if (options_.format == DecodeFormat::kJson) {
    out += "{\"t\":";
    if (record.time == can::CandumpTime::kNone) {
      out += "null";
    } else {
      append_seconds(out, record.t_ns);
    }
    out += ",\"bus\":";
    append_json_string(out, record.iface);
    fmt::format_to(Out(out), ",\"id\":{},\"extended\":{},\"name\":", frame.id, frame.extended);
    append_json_string(out, message->message().name());
    out += ",\"signals\":{";
    bool first = true;
    for (std::size_t i = 0; i < signals.size(); ++i) {
      if (!values_[i].valid()) continue;
      if (!first) out += ',';
      first = false;
      append_json_string(out, signals[i].name);
      out += ':';
      append_json_number(out, values_[i].value);
    }
    out += '}';
    first = true;
    for (std::size_t i = 0; i < signals.size(); ++i) {
      const std::string* label = values_[i].valid() ? message->label(i, values_[i].raw) : nullptr;
      if (label == nullptr) continue;
      out += first ? ",\"labels\":{" : ",";
      first = false;
      append_json_string(out, signals[i].name);
      out += ':';
      append_json_string(out, *label);
    }
    if (!first) out += '}';
    if (result.missing != 0) {
      first = true;
      out += ",\"missing\":[";
      for (std::size_t i = 0; i < signals.size(); ++i) {
        if (values_[i].status != can::SignalStatus::kMissing) continue;
        if (!first) out += ',';
        first = false;
        append_json_string(out, signals[i].name);
      }
      out += ']';
    }
    if (!errors.empty()) {
      out += ",\"errors\":[";
      for (std::size_t i = 0; i < errors.size(); ++i) {
        if (i != 0) out += ',';
        append_json_string(out, errors[i]);
      }
      out += ']';
    }
    out += "}\n";
    return true;
  }

  // Text: the candump -L line, then the message like `cantools decode --single-line`.
  if (record.time != can::CandumpTime::kNone) {
    out += '(';
    append_seconds(out, record.t_ns);
    out += ") ";
  }
  fmt::format_to(Out(out), "{} {} :: {}(", record.iface, can::format_frame_text(frame),
                 message->message().name());
  bool first = true;
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (!values_[i].valid()) continue;
    if (!first) out += ", ";
    first = false;
    if (const std::string* label = message->label(i, values_[i].raw)) {
      fmt::format_to(Out(out), "{}: '{}'", signals[i].name, *label);
    } else if (signals[i].unit.empty()) {
      fmt::format_to(Out(out), "{}: {}", signals[i].name, number(values_[i].value));
    } else {
      fmt::format_to(Out(out), "{}: {} {}", signals[i].name, number(values_[i].value), signals[i].unit);
    }
  }
  out += ')';
  if (!errors.empty()) {
    out += " !! ";
    for (std::size_t i = 0; i < errors.size(); ++i) {
      if (i != 0) out += "; ";
      out += errors[i];
    }
  }
  out += '\n';
  return true;
}

DecodeSummary decode_log(std::istream& in, std::string_view log_name, FrameDecoder& decoder, std::FILE* out,
                         std::FILE* err, bool flush_each_line) {
  can::CandumpReader reader(in);
  can::CandumpRecord record;
  std::string line;
  for (can::ReadResult r = reader.next(record); r != can::ReadResult::kEnd; r = reader.next(record)) {
    if (r == can::ReadResult::kBadLine) {
      decoder.count_bad_line();
      const can::CandumpLineError& e = reader.last_error();
      if (e.error == can::CandumpError::kBadFrame) {
        fmt::print(err, "{}:{}:{}: {}: {}\n", log_name, e.line, e.column, can::describe(e.error),
                   can::describe(e.frame_error));
      } else {
        fmt::print(err, "{}:{}:{}: {}\n", log_name, e.line, e.column, can::describe(e.error));
      }
      continue;
    }
    line.clear();
    if (!decoder.decode(record, line)) continue;
    std::fwrite(line.data(), 1, line.size(), out);
    if (flush_each_line) std::fflush(out);
  }
  std::fflush(out);
  return decoder.summary();
}

std::string format_summary(const DecodeSummary& s) {
  std::string text = fmt::format("{} frames: {} decoded ({} with errors), {} with an unknown id", s.frames,
                                 s.decoded, s.frames_with_errors, s.unknown);
  if (!s.unknown_ids.empty()) {
    std::vector<std::pair<std::uint64_t, std::pair<bool, std::uint32_t>>> by_count;
    for (const auto& [id, count] : s.unknown_ids)
      by_count.emplace_back(count, id);
    std::stable_sort(by_count.begin(), by_count.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    text += fmt::format(" ({} ids", by_count.size());
    for (std::size_t i = 0; i < std::min<std::size_t>(by_count.size(), 5); ++i) {
      const auto& [count, id] = by_count[i];
      text +=
          fmt::format("{} {} x{}", i == 0 ? ":" : ",",
                      id.first ? fmt::format("{:08X}", id.second) : fmt::format("{:03X}", id.second), count);
    }
    text += by_count.size() > 5 ? ", ...)" : ")";
  }
  text += fmt::format(", {} remote/error frames, {} bad lines", s.not_data, s.bad_lines);
  return text;
}

// ---------------------------------------------------------------------------------------------------------
// encode

namespace {

std::optional<double> parse_double(std::string_view text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

const can::MessageCodec* find_message_arg(const can::Codec& codec, std::string_view text) {
  if (const can::MessageCodec* m = codec.find(text)) return m;
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string_view digits = hex ? text.substr(2) : text;
  std::uint32_t id = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id, hex ? 16 : 10);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) return nullptr;
  // An 8-digit hex id is a 29-bit id, as in can-utils' frame syntax; so is any id above 0x7FF.
  const bool extended = id > can::kStandardIdMask || (hex && digits.size() == 8);
  return codec.find(id, extended);
}

std::string signal_names(const can::Message& m) {
  std::string names;
  for (const can::Signal& s : m.signals())
    names += (names.empty() ? "" : ", ") + s.name;
  return names;
}

std::string range_text(const can::Signal& s) {
  std::string text = fmt::format("{}-bit {} field", s.length,
                                 s.is_float()  ? "float"
                                 : s.is_signed ? "signed"
                                               : "unsigned");
  if (!(s.minimum == 0.0 && s.maximum == 0.0)) {
    text = fmt::format("[{}, {}]{}{} and its {}", number(s.minimum), number(s.maximum),
                       s.unit.empty() ? "" : " ", s.unit, text);
  }
  return text;
}

}  // namespace

namespace {

void protect_encoded_frame(const can::Message& m, const EncodeE2e& e2e, can::Frame& frame,
                           std::vector<std::string>& warnings) {
  const can::E2eFromDbc protection = can::e2e_profile_from_dbc(m, e2e.fallback);
  if (!e2e.protect) {
    if (protection.profile) {
      warnings.push_back(fmt::format(
          "{} is E2E protected: its checksum and alive counter are encoded as given, so receivers that "
          "check them reject the frame (--e2e fills them)",
          m.name()));
    }
    return;
  }
  if (!protection.error.empty()) throw InputError(fmt::format("--e2e: {}: {}", m.name(), protection.error));
  if (!protection.profile) {
    throw InputError(fmt::format(
        "--e2e: {} is not E2E protected (it needs a CRC or CHECKSUM signal, an ALIVE or COUNTER signal and "
        "an algorithm: the NavgwE2EChecksum attribute or --checksum)",
        m.name()));
  }
  const can::E2eCodec fields(*protection.profile);
  if (fields.has_counter() && e2e.counter >= fields.counter_modulus()) {
    throw InputError(fmt::format("--counter {}: {}'s alive counter counts 0..{}", e2e.counter, m.name(),
                                 fields.counter_modulus() - 1));
  }
  can::E2eProtector protector(*protection.profile, fields.has_counter() ? e2e.counter : 0);
  if (!protector.protect(frame)) {
    throw InputError(fmt::format("--e2e: {} frames are too short for the checksum and counter", m.name()));
  }
}

}  // namespace

std::string encode_frame(const can::Codec& codec, std::string_view message_arg,
                         const std::vector<std::string>& assignments, can::RangePolicy policy,
                         std::vector<std::string>& warnings, const EncodeE2e& e2e) {
  const can::MessageCodec* message = find_message_arg(codec, message_arg);
  if (message == nullptr) {
    throw InputError(fmt::format("unknown message '{}' (`navgw dbc dump` lists the messages)", message_arg));
  }
  const can::Message& m = message->message();
  std::vector<std::optional<double>> values(message->signal_count());
  std::vector<std::string> given(message->signal_count());
  for (const std::string& a : assignments) {
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == a.size()) {
      throw InputError(fmt::format("'{}': expected SIGNAL=VALUE", a));
    }
    const std::string_view name = std::string_view(a).substr(0, eq);
    const std::string_view text = std::string_view(a).substr(eq + 1);
    const std::optional<std::size_t> index = m.signal_index(name);
    if (!index)
      throw InputError(
          fmt::format("{} has no signal '{}'; its signals: {}", m.name(), name, signal_names(m)));
    if (values[*index]) throw InputError(fmt::format("signal {} given twice", name));
    const can::Signal& s = m.signals()[*index];
    if (std::optional<double> v = parse_double(text)) {
      values[*index] = *v;
    } else if (std::optional<std::int64_t> raw = message->raw_for_label(*index, text)) {
      values[*index] = static_cast<double>(*raw) * s.factor + s.offset;
    } else {
      std::string labels;
      for (const can::ValueDescription& vd : s.value_descriptions)
        labels += (labels.empty() ? "" : ", ") + vd.label;
      throw InputError(fmt::format("signal {}: '{}' is not a number{}", name, text,
                                   labels.empty() ? "" : " nor one of its labels (" + labels + ")"));
    }
    given[*index] = std::string(text);
  }

  can::Frame frame;
  std::vector<can::EncodeIssue> issues(message->signal_count() + 1);
  const can::EncodeResult result = message->encode(values, frame, policy, issues);
  std::vector<can::SignalValue> decoded(message->signal_count());
  if (result.ok) message->decode(frame, decoded);
  std::string errors;
  for (std::size_t i = 0; i < std::min(result.issue_count, issues.size()); ++i) {
    const can::EncodeIssue& issue = issues[i];
    const can::Signal& s =
        m.signals()[issue.signal];  // values has one slot per signal: never kWrongValueCount
    switch (issue.kind) {
      case can::EncodeIssueKind::kSaturated:
        warnings.push_back(fmt::format("signal {}: {} saturated to {} ({})", s.name, given[issue.signal],
                                       number(decoded[issue.signal].value), range_text(s)));
        continue;
      case can::EncodeIssueKind::kOutOfRange:
        errors += fmt::format("\n  signal {}: {} is outside {} (--saturate clamps it)", s.name,
                              given[issue.signal], range_text(s));
        break;
      case can::EncodeIssueKind::kInactive:
        errors += fmt::format("\n  signal {}: not selected by the value of its multiplexer {}", s.name,
                              s.multiplexed_by ? s.multiplexed_by->switch_name : "");
        break;
      case can::EncodeIssueKind::kSwitchConflict:
        errors += fmt::format("\n  multiplexer {}: the signals given need different values of it", s.name);
        break;
      case can::EncodeIssueKind::kNotFinite:
      case can::EncodeIssueKind::kWrongValueCount:
        errors += fmt::format("\n  signal {}: {}", s.name, can::describe(issue.kind));
        break;
    }
  }
  if (!result.ok) throw InputError(fmt::format("cannot encode {}:{}", m.name(), errors));
  protect_encoded_frame(m, e2e, frame, warnings);
  return can::format_frame_text(frame);
}

// ---------------------------------------------------------------------------------------------------------
// dump

namespace {

// Left-aligned columns, two spaces apart, each as wide as its widest cell.
void append_table(std::string& out, const std::vector<std::vector<std::string>>& rows,
                  std::string_view indent) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()), 0);
    for (std::size_t c = 0; c < row.size(); ++c)
      widths[c] = std::max(widths[c], row[c].size());
  }
  for (const auto& row : rows) {
    std::string line(indent);
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += c + 1 == row.size() ? row[c] : fmt::format("{:<{}}  ", row[c], widths[c]);
    }
    while (!line.empty() && line.back() == ' ')
      line.pop_back();
    out += line + '\n';
  }
}

std::string mux_text(const can::Signal& s) {
  std::string text = s.is_multiplexer ? "M" : "";
  if (s.multiplexed_by) {
    std::string ranges;
    for (const can::MuxValueRange& r : s.multiplexed_by->ranges) {
      ranges += (ranges.empty() ? "" : ",") +
                (r.first == r.last ? fmt::format("{}", r.first) : fmt::format("{}-{}", r.first, r.last));
    }
    text += (text.empty() ? "" : " ") + fmt::format("{}={}", s.multiplexed_by->switch_name, ranges);
  }
  return text.empty() ? "-" : text;
}

}  // namespace

std::string dump_database(const can::Database& db) {
  std::string out;
  for (const can::Message& m : db.messages()) {
    const std::optional<std::int64_t> cycle = m.cycle_time_ms();
    out += fmt::format("0x{}  {}  {} bytes{}{}{}{}\n",
                       m.is_extended() ? fmt::format("{:08X}", m.id()) : fmt::format("{:03X}", m.id()),
                       m.name(), m.length(), m.is_extended() ? "  29-bit" : "", m.is_fd() ? "  FD" : "",
                       m.transmitter().empty() ? "" : "  tx " + m.transmitter(),
                       cycle && *cycle > 0 ? fmt::format("  cycle {} ms", *cycle) : "");
    if (m.signals().empty()) continue;
    std::vector<std::vector<std::string>> rows{
        {"signal", "bits", "type", "factor", "offset", "min", "max", "unit", "mux", "labels"}};
    for (const can::Signal& s : m.signals()) {
      const std::string_view type = s.value_type == can::SignalValueType::kFloat32   ? "float32"
                                    : s.value_type == can::SignalValueType::kFloat64 ? "float64"
                                    : s.is_signed                                    ? "signed"
                                                                                     : "unsigned";
      rows.push_back(
          {s.name,
           fmt::format("{}|{}@{}{}", s.start_bit, s.length,
                       s.byte_order == can::ByteOrder::kLittleEndian ? '1' : '0', s.is_signed ? '-' : '+'),
           std::string(type), number(s.factor), number(s.offset), number(s.minimum), number(s.maximum),
           s.unit.empty() ? "-" : s.unit, mux_text(s),
           s.value_descriptions.empty() ? "-" : std::to_string(s.value_descriptions.size())});
    }
    append_table(out, rows, "  ");
  }
  out += fmt::format("{} messages, {} signals\n", db.messages().size(), [&] {
    std::size_t n = 0;
    for (const can::Message& m : db.messages())
      n += m.signals().size();
    return n;
  }());
  return out;
}

// ---------------------------------------------------------------------------------------------------------
// lint

LintReport lint_dbc(const std::string& path) {
  const can::DbcParseResult r = can::load_dbc(path);
  std::vector<const can::DbcDiagnostic*> all;
  for (const can::DbcDiagnostic& d : r.errors)
    all.push_back(&d);
  for (const can::DbcDiagnostic& d : r.warnings)
    all.push_back(&d);
  std::stable_sort(all.begin(), all.end(), [](const can::DbcDiagnostic* a, const can::DbcDiagnostic* b) {
    return std::pair(a->line, a->column) < std::pair(b->line, b->column);
  });
  LintReport report;
  report.errors = r.errors.size();
  report.warnings = r.warnings.size();
  for (const can::DbcDiagnostic* d : all)
    report.text += d->to_string() + '\n';
  report.text += fmt::format("{}: {} error(s), {} warning(s)\n", path, report.errors, report.warnings);
  return report;
}

}  // namespace navgw::gw
