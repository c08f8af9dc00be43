// DBC text -> Database (dbc.hpp), with errors and lint warnings as values.
//
// Accepted input: the DBC format as Vector's CANdb++ and the common open-source generators write it, in
// any statement order; CRLF or LF line ends, an optional UTF-8 byte order mark, tabs; string bytes are
// kept exactly as written (Latin-1 or UTF-8 alike), strings may span lines and escape '"' as \" (and '\'
// as \\). `//` starts a comment that runs to the end of the line. Vendor sections that carry nothing
// navgw uses (SGTYPE_, SGTYPE_VAL_, BA_DEF_SGTYPE_, BA_SGTYPE_, SIG_TYPE_REF_, SIGTYPE_VALTYPE_, CAT_DEF_,
// CAT_, FILTER, NS_DESC_, EV_DATA_, BU_SG_REL_, BU_EV_REL_, BU_BO_REL_ as statements) are skipped up to
// their ';' with a warning; any other unknown keyword is an error.
//
// Error policy. Errors: malformed syntax ("expected X, found Y"), values outside what the format allows
// (signal length 0 or above 64, message length above 64, start bit beyond a 64-byte frame, an 11-bit id
// above 0x7FF, SIG_VALTYPE_ with the wrong length), attribute values that do not match their definition's
// type, and multiplexing that cannot be resolved. On any error no Database is returned.
// Warnings (the model is complete and usable): references to messages, signals, nodes, env vars or
// attribute definitions that do not exist (the referring statement is dropped: real DBCs, the opendbc
// ones included, carry comments for signals that were removed), duplicates (the first definition wins for
// lookups), overlapping signals that can be present at the same time, signals beyond the message length,
// [min|max] outside the raw range, a ';' missing before the next statement's keyword, skipped sections.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/can/dbc.hpp"

namespace navgw::can {

enum class DbcSeverity : std::uint8_t { kError, kWarning };

enum class DbcDiagnosticCode : std::uint8_t {
  // Errors
  kSyntax,               // the text does not follow the grammar: "expected X, found Y"
  kInvalidValue,         // a number outside what the format allows
  kAttributeType,        // an attribute value that does not match its definition
  kInvalidMultiplexing,  // a multiplexed signal without a resolvable switch, a cycle of switches, ...
  kIo,                   // load_dbc(): the file could not be read (line 0)
  kTooManyErrors,        // parsing stopped after kMaxDbcErrors errors
  // Warnings
  kSkippedSection,       // a known vendor section that the model does not keep
  kMissingSemicolon,     // a statement without ';' directly followed by the next statement
  kUnknownReference,     // a statement naming a message/signal/node/env var/attribute that does not exist
  kDuplicate,            // a second definition of the same message id, signal, node, comment, ...
  kSignalOverlap,        // two signals share bits and can be present in the same frame
  kSignalBeyondMessage,  // a signal needs more bytes than the message length
  kRangeOutsideRaw,      // [min|max] not representable by the raw bits, or min > max
  kAttributeRange,       // an attribute value outside its definition's bounds or ENUM labels
  kFrameFormat,          // length not a CAN FD length, or VFrameFormat contradicting the id / length
};

inline constexpr std::size_t kMaxDbcErrors = 50;

struct DbcDiagnostic {
  DbcSeverity severity = DbcSeverity::kError;
  DbcDiagnosticCode code = DbcDiagnosticCode::kSyntax;
  std::string file;
  std::uint32_t line = 0;    // 1-based; 0 for whole-file problems
  std::uint32_t column = 0;  // 1-based byte column (a tab counts as one), after a BOM on line 1
  // Printable ASCII only: any other byte of the file that a message quotes (control characters, binary
  // content, Latin-1 or UTF-8) is written \xNN, and a message is at most 400 characters (then "..."), so
  // that printing it never echoes the file's content raw to a terminal.
  std::string message;
  // "file:line:column: error: message" (or "warning:")
  [[nodiscard]] std::string to_string() const;
};

struct DbcParseResult {
  std::shared_ptr<const Database> database;  // non-null if and only if `errors` is empty
  std::vector<DbcDiagnostic> errors;         // sorted by location
  std::vector<DbcDiagnostic> warnings;       // sorted by location
  [[nodiscard]] bool ok() const noexcept { return database != nullptr; }
};

// Parses a whole DBC file. `file_name` only labels the diagnostics. Never throws on bad input.
[[nodiscard]] DbcParseResult parse_dbc(std::string_view text, std::string_view file_name = "<dbc>");

// Reads `path` and parses it; an unreadable file gives one kIo error.
[[nodiscard]] DbcParseResult load_dbc(const std::filesystem::path& path);

// A DBC file loaded for use: its database, or the text that tells the user why not.
struct DbcLoad {
  std::shared_ptr<const Database> database;  // non-null if and only if the file loaded without errors
  std::vector<DbcDiagnostic> warnings;       // sorted by location
  // When database is null: the heading, then each error on a line of its own, indented by two spaces:
  // "<heading>\n  file:line:column: error: message\n  ...".
  std::string error;
  [[nodiscard]] bool ok() const noexcept { return database != nullptr; }
};

// load_dbc() for a caller that reports a failure to a user (and throws its own error type with `error`).
// `heading` names what failed in the caller's terms ("bus can0: cannot load x.dbc:"); empty, it reads
// "<path>: <n> error(s)".
[[nodiscard]] DbcLoad load_dbc_for_use(const std::filesystem::path& path, std::string_view heading = {});

}  // namespace navgw::can
