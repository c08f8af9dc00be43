// The work behind `navgw dbc decode|encode|dump|lint` (cli_dbc.cpp wires it to CLI11), as functions that
// tests call directly. Load-time problems throw InputError; per-frame problems are part of the output.
//
// decode output, one line per frame whose id a DBC of its bus knows:
//   JSON Lines (default):
//     {"t":46408.589503,"bus":"can0","id":170,"extended":false,"name":"WHEEL_SPEEDS",
//      "signals":{"WHEEL_SPEED_FR":28.86,...},"labels":{"GEAR":"D"},"missing":["X"],"errors":["..."]}
//     t: seconds as in the log (null if the log line has none); id: the frame's 11/29-bit id as a number;
//     signals: physical values of the signals present (multiplexed signals only when selected), in DBC
//     order, NaN and infinities as null; labels (only if any): the VAL_ label of a signal's raw value;
//     missing (only if any): signals the frame is too short for; errors (only if any), each a string
//     starting with its class: "length: ...", "range: ...", "checksum: ...", "counter: ...". Strings are
//     text_escape.hpp's json_string: invalid UTF-8 (a Latin-1 label) becomes U+FFFD, so lines stay JSON.
//   text (like `cantools decode --single-line`):
//     (46408.589503) can0 0AA#25B5... :: WHEEL_SPEEDS(WHEEL_SPEED_FR: 28.86 km/h, GEAR: 'D', ...) !! errors
// DBCs and buses: a frame on bus B is decoded with the DBCs bound to B (`--bus B=file.dbc`) if there are
// any, else with the unbound DBCs; the first of them that knows the id wins.
// E2E checks (counters and checksums, per bus and message, with the validity hysteresis of e2e.hpp) follow
// can_protocol's e2e_dbc.hpp rule: a message's CHECKSUM/CRC and COUNTER/ALIVE signals, with the algorithm
// from its NavgwE2EChecksum attribute, else DecodeOptions::checksum (`--checksum toyota` for opendbc's
// Toyota DBCs). Without either, frames are not checked.
#pragma once

#include <cstdint>
#include <cstdio>
#include <istream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/codec.hpp"
#include "navgw/can/dbc.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {

// Parses `path`; throws InputError listing every error ("file:line:column: error: ...") if it does not load.
[[nodiscard]] std::shared_ptr<const can::Database> load_dbc_or_throw(const std::string& path);

enum class DecodeFormat : std::uint8_t { kJson, kText };

struct DecodeOptions {
  DecodeFormat format = DecodeFormat::kJson;
  can::E2eAlgorithmName checksum = can::E2eAlgorithmName::kNone;  // for messages without NavgwE2EChecksum
  can::J1939Lookup j1939 = can::J1939Lookup::kAuto;
};

// A loaded DBC, bound to one bus (`bus` non-empty) or to every bus that has no DBC of its own.
struct DbcSource {
  std::string path;
  std::string bus;
  std::shared_ptr<const can::Database> database;
};

// Parses a `--bus` argument "BUS=FILE" into (bus, file); throws InputError if either part is empty.
[[nodiscard]] std::pair<std::string, std::string> parse_bus_binding(std::string_view text);

struct DecodeSummary {
  std::uint64_t frames = 0;              // frame records seen
  std::uint64_t decoded = 0;             // lines written
  std::uint64_t unknown = 0;             // frames skipped: no DBC of their bus knows the id
  std::uint64_t not_data = 0;            // remote and error frames (skipped)
  std::uint64_t bad_lines = 0;           // log lines that are not frames
  std::uint64_t frames_with_errors = 0;  // decoded frames with at least one entry in "errors"
  std::map<std::pair<bool, std::uint32_t>, std::uint64_t> unknown_ids;  // (extended, id) -> frames
};

class FrameDecoder {
 public:
  // Builds a codec and the E2E profiles for every source. Throws InputError if there is no source.
  FrameDecoder(std::vector<DbcSource> sources, DecodeOptions options);
  FrameDecoder(const FrameDecoder&) = delete;
  FrameDecoder& operator=(const FrameDecoder&) = delete;

  // Appends the output line for `record` (ending in '\n') to `out`; false, with nothing appended, for a
  // frame that is skipped (unknown id, not a data frame). Updates the summary.
  bool decode(const can::CandumpRecord& record, std::string& out);
  void count_bad_line() noexcept { ++summary_.bad_lines; }

  [[nodiscard]] const DecodeSummary& summary() const noexcept { return summary_; }
  // Messages whose DBC describes E2E protection navgw cannot check ("file: message: reason"); they are
  // decoded without checks.
  [[nodiscard]] const std::vector<std::string>& e2e_problems() const noexcept { return e2e_problems_; }

 private:
  struct Source {
    std::string path;
    std::string bus;
    std::unique_ptr<can::Codec> codec;
    std::vector<std::optional<can::E2eProfile>> profiles;  // per codec message
  };
  struct BusState {
    std::string name;
    std::vector<std::size_t> sources;                                         // in lookup order
    std::map<std::pair<std::size_t, std::size_t>, can::E2eChecker> checkers;  // (source, message)
  };
  BusState& bus_state(std::string_view name);

  DecodeOptions options_;
  std::vector<Source> sources_;
  std::vector<BusState> buses_;
  std::vector<can::SignalValue> values_;
  std::vector<std::string> e2e_problems_;
  DecodeSummary summary_;
};

// Reads a candump log from `in` to the end, writing decoded lines to `out` (flushed after every line if
// `flush_each_line`, for pipes) and bad lines to `err` as "LOG:line:column: reason". `log_name` labels
// those messages.
DecodeSummary decode_log(std::istream& in, std::string_view log_name, FrameDecoder& decoder, std::FILE* out,
                         std::FILE* err, bool flush_each_line);

// A one-line summary for stderr: frames, decoded, unknown (with the most frequent unknown ids), errors.
[[nodiscard]] std::string format_summary(const DecodeSummary& summary);

// E2E protection of an encoded frame (`navgw dbc encode --e2e --counter N --checksum ALG`).
struct EncodeE2e {
  bool protect = false;       // fill the alive counter and the checksum, overwriting given values
  std::uint32_t counter = 0;  // the alive counter's value; must be below its modulus
  // The algorithm of messages without a NavgwE2EChecksum attribute, as DecodeOptions::checksum.
  can::E2eAlgorithmName fallback = can::E2eAlgorithmName::kNone;
};

// `navgw dbc encode`: the can-utils text ("ID#HEX", "ID##<flags>HEX" for FD) of `message` (a name, or an
// id: hex with 0x, or decimal) with `assignments` "SIGNAL=VALUE" (VALUE a number or one of the signal's
// VAL_ labels); signals not given take their start value. With e2e.protect, the counter and then the
// checksum are filled by the message's E2E profile (e2e_dbc.hpp, the rule decoding checks with) through
// can::E2eProtector, so that a receiver accepts the frame. Throws InputError for an unknown message or
// signal, a malformed assignment, every encode issue except saturations, and with e2e.protect a message
// without (or with unusable) protection or a counter beyond its range. Saturations, and a protected message
// encoded without e2e.protect (its receivers will reject it), are appended to `warnings`.
[[nodiscard]] std::string encode_frame(const can::Codec& codec, std::string_view message,
                                       const std::vector<std::string>& assignments, can::RangePolicy policy,
                                       std::vector<std::string>& warnings, const EncodeE2e& e2e = {});

// `navgw dbc dump`: every message and its signals as aligned text tables.
[[nodiscard]] std::string dump_database(const can::Database& database);

struct LintReport {
  std::string text;  // one diagnostic per line, "file:line:column: error|warning: message", then a summary
  std::size_t errors = 0;
  std::size_t warnings = 0;
};

// `navgw dbc lint`: every error and warning of the file.
[[nodiscard]] LintReport lint_dbc(const std::string& path);

}  // namespace navgw::gw
