#include "navgw/tools/log_tools.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <queue>
#include <stdexcept>

#include "navgw/can/bits.hpp"
#include "navgw/can/candump.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/tools/column_expression.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {
namespace {

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Splits a CSV line at commas (no quoting: the files are numeric), trimming each field.
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  for (;;) {
    const std::size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return;
    line.remove_prefix(comma + 1);
  }
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names)
    out += (out.empty() ? "" : ", ") + n;
  return out;
}

// One CSV row as encode_csv() holds it.
struct Row {
  std::vector<double> values;  // per column; NaN for columns no expression reads
  std::int64_t t_ns = 0;
  std::uint64_t line = 0;
};

// The payload bits the E2E protector writes (counter and checksum), as a mask over the frame bytes.
std::array<std::uint8_t, can::kFdMaxLen> e2e_bits(const can::E2eProfile& profile) {
  std::array<std::uint8_t, can::kFdMaxLen> mask{};
  if (profile.checksum.algorithm != can::ChecksumAlgorithm::kNone) mask[profile.checksum.byte] = 0xFF;
  if (profile.counter) {
    std::array<std::uint8_t, can::kFdMaxLen> field{};
    if (can::insert_bits(*profile.counter, field, ~std::uint64_t{0}))
      for (std::size_t i = 0; i < mask.size(); ++i)
        mask[i] = static_cast<std::uint8_t>(mask[i] | field[i]);
  }
  return mask;
}

bool overlaps(const can::Signal& signal, const std::array<std::uint8_t, can::kFdMaxLen>& mask) {
  for (std::uint32_t bit = 0; bit < 8U * can::kFdMaxLen; ++bit)
    if ((mask[bit / 8U] >> (bit % 8U) & 1U) != 0 && signal.occupies_bit(bit)) return true;
  return false;
}

}  // namespace

SignalMapping parse_signal_mapping(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || trim(text.substr(0, eq)).empty() || trim(text.substr(eq + 1)).empty()) {
    throw InputError(fmt::format("--map '{}': expected SIGNAL=EXPRESSION, e.g. RATE_X=deg(wx)", text));
  }
  return {std::string(trim(text.substr(0, eq))), std::string(trim(text.substr(eq + 1)))};
}

std::optional<std::int64_t> parse_seconds_ns(std::string_view text) noexcept {
  text = trim(text);
  const bool negative = !text.empty() && text.front() == '-';
  std::string_view digits = negative ? text.substr(1) : text;
  const std::size_t dot = digits.find('.');
  const std::string_view whole = digits.substr(0, dot);
  const std::string_view fraction =
      dot == std::string_view::npos ? std::string_view{} : digits.substr(dot + 1);
  const auto all_digits = [](std::string_view s) {
    return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits.empty() && (!whole.empty() || !fraction.empty()) && all_digits(whole) && all_digits(fraction)) {
    std::int64_t seconds = 0;
    if (!whole.empty()) {
      const auto [end, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
      if (ec != std::errc{} || seconds > std::numeric_limits<std::int64_t>::max() / 1'000'000'000 - 1)
        return std::nullopt;
    }
    std::int64_t ns = 0;
    for (std::size_t i = 0; i < 9; ++i)
      ns = ns * 10 + (i < fraction.size() ? fraction[i] - '0' : 0);
    if (fraction.size() > 9 && fraction[9] >= '5') ++ns;  // round half up at the tenth digit
    const std::int64_t total = seconds * 1'000'000'000 + ns;
    return negative ? -total : total;
  }
  // Exponent forms go through a double (exact enough for such inputs).
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value) ||
      std::abs(value) > 9.2e9)
    return std::nullopt;
  return static_cast<std::int64_t>(std::llround(value * 1e9));
}

EncodeCsvStats encode_csv(const can::Codec& codec, const EncodeCsvOptions& o, std::istream& csv,
                          std::ostream& out) {
  const can::MessageCodec* mc = codec.find(o.message);
  if (mc == nullptr) throw InputError(fmt::format("message '{}' is not in the DBC", o.message));
  const can::Message& message = mc->message();
  if (o.interface.empty() || o.interface.size() > can::kMaxInterfaceNameLen)
    throw InputError(
        fmt::format("--interface '{}': 1 to {} characters", o.interface, can::kMaxInterfaceNameLen));

  // Header.
  std::string text;
  std::uint64_t line = 0;
  std::vector<std::string_view> fields;
  while (std::getline(csv, text)) {
    ++line;
    if (!trim(text).empty()) break;
  }
  if (trim(text).empty()) throw InputError(fmt::format("{}: no header row", o.csv_name));
  split_fields(text, fields);
  const std::vector<std::string> columns(fields.begin(), fields.end());
  const auto time_it = std::find(columns.begin(), columns.end(), o.time_column);
  if (time_it == columns.end())
    throw InputError(
        fmt::format("{}: no time column '{}' (columns: {})", o.csv_name, o.time_column, join(columns)));
  const auto time_column = static_cast<std::size_t>(time_it - columns.begin());

  // E2E.
  std::optional<can::E2eProtector> protector;
  std::array<std::uint8_t, can::kFdMaxLen> e2e_mask{};
  if (o.e2e) {
    const can::E2eFromDbc e2e = can::e2e_profile_from_dbc(message, o.checksum_fallback);
    if (!e2e.error.empty()) throw InputError(fmt::format("--e2e: {}", e2e.error));
    if (!e2e.profile)
      throw InputError(
          fmt::format("--e2e: message {} has no alive counter or checksum in the DBC", o.message));
    protector.emplace(*e2e.profile);
    e2e_mask = e2e_bits(*e2e.profile);
  }

  // Mappings.
  struct Bound {
    std::size_t signal;
    ColumnExpression expression;
  };
  std::vector<Bound> bound;
  std::vector<bool> column_used(columns.size(), false);
  column_used[time_column] = true;
  for (const SignalMapping& m : o.mappings) {
    const std::optional<std::size_t> index = message.signal_index(m.signal);
    if (!index) {
      std::vector<std::string> names;
      for (const can::Signal& s : message.signals())
        names.push_back(s.name);
      throw InputError(fmt::format("--map {}: message {} has no signal '{}' (signals: {})", m.signal,
                                   o.message, m.signal, join(names)));
    }
    if (std::any_of(bound.begin(), bound.end(), [&](const Bound& b) { return b.signal == *index; }))
      throw InputError(fmt::format("--map {}: signal mapped twice", m.signal));
    if (o.e2e && overlaps(message.signals()[*index], e2e_mask))
      throw InputError(
          fmt::format("--map {}: with --e2e this signal is the alive counter or checksum", m.signal));
    try {
      bound.push_back({*index, ColumnExpression(m.expression, columns)});
    } catch (const std::invalid_argument& e) {
      throw InputError(
          fmt::format("--map {}={}: {} (columns: {})", m.signal, m.expression, e.what(), join(columns)));
    }
    for (std::size_t c : bound.back().expression.columns_used())
      column_used[c] = true;
  }

  // Rows, evaluated one behind the reading so that ddt() sees both neighbours.
  std::array<Row, 3> ring;
  for (Row& r : ring)
    r.values.assign(columns.size(), std::numeric_limits<double>::quiet_NaN());
  std::size_t have = 0;  // rows read so far, capped at 3
  std::int64_t t0_ns = 0;
  EncodeCsvStats stats;
  std::vector<std::optional<double>> values(mc->signal_count());
  std::array<can::EncodeIssue, 8> issues{};
  can::CandumpWriter writer(out);
  const auto seconds = [&](const Row& r) { return static_cast<double>(r.t_ns - t0_ns) * 1e-9; };

  const auto encode_row = [&](const Row* previous, const Row& current, const Row* next) {
    CsvRowWindow w;
    w.current = current.values;
    w.t_current_s = seconds(current);
    if (previous != nullptr) {
      w.previous = previous->values;
      w.t_previous_s = seconds(*previous);
    }
    if (next != nullptr) {
      w.next = next->values;
      w.t_next_s = seconds(*next);
    }
    std::fill(values.begin(), values.end(), std::nullopt);
    for (const Bound& b : bound)
      values[b.signal] = b.expression.evaluate(w);
    can::CandumpRecord record;
    record.t_ns = current.t_ns + o.time_offset_ns;
    record.time = can::CandumpTime::kSeconds;
    record.iface = o.interface;
    const can::EncodeResult r = mc->encode(
        values, record.frame, o.saturate ? can::RangePolicy::kSaturate : can::RangePolicy::kReject, issues);
    for (std::size_t i = 0; i < std::min(r.issue_count, issues.size()); ++i) {
      const can::EncodeIssue& issue = issues[i];
      const can::Signal& s = message.signals()[issue.signal];
      const auto b =
          std::find_if(bound.begin(), bound.end(), [&](const Bound& x) { return x.signal == issue.signal; });
      const std::string source = b == bound.end() ? "" : fmt::format(" ('{}')", b->expression.text());
      const double v = values[issue.signal].value_or(std::numeric_limits<double>::quiet_NaN());
      switch (issue.kind) {
        case can::EncodeIssueKind::kSaturated:
          ++stats.saturated;
          break;
        case can::EncodeIssueKind::kOutOfRange: {
          const std::string range = s.minimum == 0.0 && s.maximum == 0.0
                                        ? fmt::format("its {}-bit field", s.length)
                                        : fmt::format("[{}, {}]", s.minimum, s.maximum);
          throw InputError(fmt::format("{}:{}: {} = {} {} is outside {}{}; --saturate clamps it", o.csv_name,
                                       current.line, s.name, v, s.unit, range, source));
        }
        default:
          throw InputError(fmt::format("{}:{}: {} = {}: {}{}", o.csv_name, current.line, s.name, v,
                                       can::describe(issue.kind), source));
      }
    }
    if (!r.ok)
      throw InputError(fmt::format("{}:{}: the frame could not be encoded", o.csv_name, current.line));
    if (protector) protector->protect(record.frame);
    if (!writer.write(record)) throw InputError(fmt::format("{}:{}: write error", o.csv_name, current.line));
    ++stats.rows;
  };

  while (std::getline(csv, text)) {
    ++line;
    if (trim(text).empty()) continue;
    split_fields(text, fields);
    if (fields.size() != columns.size())
      throw InputError(fmt::format("{}:{}: {} fields, the header has {}", o.csv_name, line, fields.size(),
                                   columns.size()));
    // The oldest row's slot is reused.
    std::rotate(ring.begin(), ring.begin() + 1, ring.end());
    Row& row = ring.back();
    row.line = line;
    const std::optional<std::int64_t> t_ns = parse_seconds_ns(fields[time_column]);
    if (!t_ns)
      throw InputError(
          fmt::format("{}:{}: time '{}' is not a number", o.csv_name, line, fields[time_column]));
    row.t_ns = *t_ns;
    if (have == 0) t0_ns = row.t_ns;
    if (have > 0 && row.t_ns < ring[1].t_ns)
      throw InputError(
          fmt::format("{}:{}: time {} is before the previous row's", o.csv_name, line, fields[time_column]));
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (!column_used[c] || c == time_column) continue;
      const std::string_view f = fields[c];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), row.values[c]);
      if (f.empty() || ec != std::errc{} || end != f.data() + f.size())
        throw InputError(
            fmt::format("{}:{}: column {} '{}' is not a number", o.csv_name, line, columns[c], f));
    }
    const std::string_view t_text = fields[time_column];
    std::from_chars(t_text.data(), t_text.data() + t_text.size(), row.values[time_column]);  // parsed above
    have = std::min<std::size_t>(have + 1, 3);
    if (have >= 2) encode_row(have == 3 ? &ring[0] : nullptr, ring[1], &ring[2]);
  }
  if (csv.bad()) throw InputError(fmt::format("{}: read error", o.csv_name));
  if (have == 1) encode_row(nullptr, ring[2], nullptr);
  if (have >= 2) encode_row(&ring[1], ring[2], nullptr);
  return stats;
}

// ---------------------------------------------------------------------------------------------------------
// merge

InterfaceRename parse_interface_rename(std::string_view text) {
  const std::size_t eq = text.rfind('=');
  const std::string_view left = eq == std::string_view::npos ? text : text.substr(0, eq);
  const std::size_t colon = left.rfind(':');
  InterfaceRename r;
  if (colon != std::string_view::npos) r.input = std::string(left.substr(0, colon));
  r.from = std::string(colon == std::string_view::npos ? left : left.substr(colon + 1));
  r.to = eq == std::string_view::npos ? std::string() : std::string(text.substr(eq + 1));
  if (eq == std::string_view::npos || r.from.empty() || r.to.empty() ||
      (colon != std::string_view::npos && r.input.empty()))
    throw InputError(fmt::format("--rename '{}': expected [INPUT:]FROM=TO, e.g. phone.log:can0=can2", text));
  if (r.to.size() > can::kMaxInterfaceNameLen || r.to.find_first_of(" \t()#") != std::string::npos)
    throw InputError(fmt::format("--rename '{}': '{}' is not a valid interface name", text, r.to));
  return r;
}

void check_merge_arguments(std::span<const MergeInput> inputs, std::span<const InterfaceRename> renames,
                           int subsecond_digits) {
  if (subsecond_digits < 0 || subsecond_digits > 9) throw InputError("--subsecond-digits: 0 to 9");
  for (const InterfaceRename& r : renames) {
    if (!r.input.empty() &&
        std::none_of(inputs.begin(), inputs.end(), [&](const MergeInput& in) { return in.name == r.input; }))
      throw InputError(
          fmt::format("--rename {}:{}={}: no input is named '{}'", r.input, r.from, r.to, r.input));
  }
}

MergeStats merge_logs(std::span<const MergeInput> inputs, std::span<const InterfaceRename> renames,
                      std::ostream& out, int subsecond_digits) {
  check_merge_arguments(inputs, renames, subsecond_digits);

  struct Source {
    std::unique_ptr<can::CandumpReader> reader;
    can::CandumpRecord record;
    std::vector<const InterfaceRename*> renames;
  };
  std::vector<Source> sources(inputs.size());
  std::vector<bool> rename_used(renames.size(), false);
  MergeStats stats;
  stats.frames_per_input.assign(inputs.size(), 0);

  // Reads the next frame of source i into its record; false at its end.
  const auto advance = [&](std::size_t i) {
    Source& s = sources[i];
    const std::int64_t previous_ns = s.record.t_ns;
    const bool first = s.record.line == 0;
    switch (s.reader->next(s.record)) {
      case can::ReadResult::kEnd:
        return false;
      case can::ReadResult::kBadLine: {
        const can::CandumpLineError& e = s.reader->last_error();
        throw InputError(
            fmt::format("{}:{}:{}: {}", inputs[i].name, e.line, e.column, can::describe(e.error)));
      }
      case can::ReadResult::kRecord:
        break;
    }
    if (s.record.time == can::CandumpTime::kNone)
      throw InputError(fmt::format("{}:{}: the frame has no timestamp", inputs[i].name, s.record.line));
    if (!first && s.record.t_ns < previous_ns)
      throw InputError(fmt::format("{}:{}: earlier than the line before: the input is not time-ordered",
                                   inputs[i].name, s.record.line));
    return true;
  };

  // Min-heap on (time, input index): equal times leave in command-line order.
  using Key = std::pair<std::int64_t, std::size_t>;
  std::priority_queue<Key, std::vector<Key>, std::greater<>> heap;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    sources[i].reader = std::make_unique<can::CandumpReader>(*inputs[i].in);
    for (std::size_t k = 0; k < renames.size(); ++k)
      if (renames[k].input.empty() || renames[k].input == inputs[i].name)
        sources[i].renames.push_back(&renames[k]);
    if (advance(i)) heap.emplace(sources[i].record.t_ns, i);
  }

  can::CandumpWriteOptions write_options;
  write_options.subsecond_digits = subsecond_digits;
  write_options.direction = true;  // python-can's R/T markers survive; candump lines have none
  can::CandumpWriter writer(out, write_options);
  while (!heap.empty()) {
    const std::size_t i = heap.top().second;
    heap.pop();
    Source& s = sources[i];
    can::CandumpRecord record = s.record;
    for (const InterfaceRename* r : s.renames) {
      if (record.iface == r->from) {
        record.iface = r->to;
        rename_used[static_cast<std::size_t>(r - renames.data())] = true;
        break;
      }
    }
    if (!writer.write(record))
      throw InputError(fmt::format("{}:{}: write error", inputs[i].name, record.line));
    ++stats.frames;
    ++stats.frames_per_input[i];
    if (advance(i)) heap.emplace(s.record.t_ns, i);
  }
  for (const Source& s : sources) {
    const can::CandumpStats& c = s.reader->stats();
    stats.skipped_lines += c.blank_lines + c.dropcount_lines + c.detail_lines;
  }
  for (std::size_t k = 0; k < renames.size(); ++k) {
    if (!rename_used[k])
      stats.unused_renames.push_back(fmt::format("{}{}{}={}", renames[k].input,
                                                 renames[k].input.empty() ? "" : ":", renames[k].from,
                                                 renames[k].to));
  }
  return stats;
}

}  // namespace navgw::gw
