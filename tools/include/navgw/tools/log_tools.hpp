// The work behind `navgw log encode-csv` and `navgw log merge` (cli_log.cpp wires it to CLI11), as
// functions that tests call directly. Problems with the inputs throw InputError with the file and line.
//
// encode-csv: each row of a CSV file (a header row of column names, then numbers; comma-separated, LF or
// CRLF) becomes one frame of a DBC message, written as a candump -L line:
//   (t + time_offset) interface id#data
// Signal values come from --map SIGNAL=EXPRESSION (column_expression.hpp: columns, arithmetic,
// functions, ddt()); signals not mapped take their GenSigStartValue (raw) or 0. The time column is read
// exactly as decimal seconds (no rounding through binary floating point; more than 9 fraction digits are
// rounded to the nanosecond), rows must not go back in time, and the log keeps candump's 6 fraction
// digits. With e2e the message's alive counter (0, 1, ... wrapping) and checksum are filled in by the rule
// of can_protocol's e2e_dbc.hpp (signals CRC/CHECKSUM and ALIVE/COUNTER, algorithm from the DBC attribute
// NavgwE2EChecksum or `checksum_fallback`); those two signals cannot be mapped then. A value outside a
// signal's [min|max] (or its bit field) is an error naming the CSV line, unless `saturate` clamps it.
// Only the columns an expression reads are parsed, so other columns may hold text. Memory is constant:
// three rows are held (ddt() needs the neighbours).
//
// merge: a time-ordered k-way merge of candump logs (any format CandumpReader reads, with timestamps)
// into one candump -L stream, holding one line per input. Frames with equal times keep the order of the
// inputs on the command line, then of their lines. Every frame line of every input is written once (blank
// lines, DROPCOUNT notices and `candump -e` detail lines hold no frame and are skipped); an
// input that is not time-ordered, a line that is not a frame, or a frame without a timestamp is an error
// naming the file and line. Interfaces can be renamed per input.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {

// "SIGNAL=EXPRESSION" as given to --map.
struct SignalMapping {
  std::string signal;
  std::string expression;
};
// Throws InputError unless the text has a non-empty signal name, '=', and a non-empty expression.
[[nodiscard]] SignalMapping parse_signal_mapping(std::string_view text);

// Decimal seconds ("-12", "46408.654976041", "1700000000.123456789", or with an exponent "1.5e3") as
// integer nanoseconds, exact for plain decimals; nullopt if the text is not a number or out of range.
[[nodiscard]] std::optional<std::int64_t> parse_seconds_ns(std::string_view text) noexcept;

struct EncodeCsvOptions {
  std::string message;  // DBC message name
  std::string time_column = "t";
  std::vector<SignalMapping> mappings;
  std::string interface = "can0";
  std::int64_t time_offset_ns = 0;  // added to every row's time
  bool e2e = false;
  can::E2eAlgorithmName checksum_fallback =
      can::E2eAlgorithmName::kNone;  // messages without NavgwE2EChecksum
  bool saturate = false;
  std::string csv_name = "<csv>";  // names the input in messages
};

struct EncodeCsvStats {
  std::uint64_t rows = 0;       // data rows read (= frames written)
  std::uint64_t saturated = 0;  // values clamped (saturate only)
};

EncodeCsvStats encode_csv(const can::Codec& codec, const EncodeCsvOptions& options, std::istream& csv,
                          std::ostream& out);

// "[INPUT:]FROM=TO" as given to --rename: interface FROM becomes TO in the input named INPUT exactly as on
// the command line (every input when omitted).
struct InterfaceRename {
  std::string input;
  std::string from;
  std::string to;
};
// Throws InputError for a missing '=', an empty interface name or a name longer than candump allows.
[[nodiscard]] InterfaceRename parse_interface_rename(std::string_view text);

struct MergeInput {
  std::string name;  // as given on the command line: labels messages, matched by InterfaceRename::input
  std::istream* in = nullptr;
};

struct MergeStats {
  std::uint64_t frames = 0;
  std::vector<std::uint64_t> frames_per_input;
  std::uint64_t skipped_lines = 0;  // blank lines, candump DROPCOUNT notices, error-frame detail lines
  std::vector<std::string> unused_renames;  // renames whose interface never appeared, as given
};

// The checks merge_logs() makes before it reads or writes anything, for a caller to make before it opens
// the output: `subsecond_digits` within 0..9, every rename's INPUT one of the inputs. Throws InputError.
void check_merge_arguments(std::span<const MergeInput> inputs, std::span<const InterfaceRename> renames,
                           int subsecond_digits);

// `subsecond_digits`: 6 (candump's) or up to 9 to keep finer timestamps.
MergeStats merge_logs(std::span<const MergeInput> inputs, std::span<const InterfaceRename> renames,
                      std::ostream& out, int subsecond_digits = 6);

}  // namespace navgw::gw
