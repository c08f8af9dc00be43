// candump text logs (linux-can/can-utils), read as a stream in constant memory and written exactly.
//
// Two line formats are read, auto-detected per line:
//   log  (`candump -L`, `candump -l` files, canplayer input, python-can `.log`):
//        (1700000000.123456) can0 123#DEADBEEF
//        (1700000000.123456) can0 123#DEADBEEF R       python-can's direction marker (R = rx, T = tx)
//        the frame is can-utils frame text (frame_text.hpp): classic, `##` FD, `#R` remote, error frames
//   screen (candump's default output, `candump can0` with `-t a|A|d|z`, `-x`, `-a`, `-e`):
//          vcan0  123   [4]  DE AD BE EF                 classic: one-digit length
//          vcan0  123   [4]  remote request              remote request of 4 bytes
//          vcan0  123  [12]  01 02 ... 0C                 CAN FD: two-digit length ("[08]" for 8 bytes)
//          vcan0  12345678   [2]  01 02                   29-bit id: 8 digits
//          vcan0  20000004   [8]  00 04 ... 00   ERRORFRAME   error frame (CAN_ERR_FLAG in the id)
//     (1700000000.123456)  vcan0  123   [2]  01 02       -t a: absolute seconds
//     (2023-11-14 22:13:20.123456)  vcan0  ...           -t A: date; candump prints local time, this
//                                                         reader takes it as UTC (the text has no zone)
//     (000.012345)  vcan0  ...                           -t d / -t z: delta / since first frame (see
//                                                         CandumpReaderOptions::accumulate_deltas)
//          vcan0  TX B -  123  [12]  ...                  -x: direction and FD flags (BRS, ESI)
//          vcan0  123   [2]  41 42   'AB'                 -a: the ASCII column is checked and ignored
//          vcan0  123   {D}  ...                          -8: raw DLC 9..F of an 8-byte classic frame
//     A tab-indented line after an error frame (`-e` decoding) and candump's "DROPCOUNT: dropped N CAN
//     frames ..." lines are recognised and counted, not returned. Not read: the binary (`-i`) and
//     byte-swapped (`-S`) views, and CAN XL.
// Timestamps are parsed exactly from the decimal text into integer nanoseconds (up to 9 fraction digits),
// never through a double. Lines end in LF or CRLF. Reading and formatting a line never throw or allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string_view>
#include <vector>

#include "navgw/can/frame.hpp"
#include "navgw/can/frame_text.hpp"

namespace navgw::can {

inline constexpr std::size_t kMaxInterfaceNameLen = 32;  // Linux allows 15 (IFNAMSIZ - 1); python-can more
inline constexpr std::size_t kMaxInterfaces = 256;       // distinct interface names one reader interns

enum class CandumpFormat : std::uint8_t {
  kLog,     // `(t) iface id#data`
  kScreen,  // candump's default console output
};

enum class CandumpTime : std::uint8_t {
  kNone,     // the line has no timestamp (screen format without -t)
  kSeconds,  // `(seconds.fraction)`: absolute (-L, -t a) or relative (-t d, -t z); the text cannot tell
  kDate,     // `(YYYY-MM-DD hh:mm:ss.fraction)` (-t A), converted as UTC to seconds since 1970
};

enum class FrameDirection : std::uint8_t { kUnknown, kRx, kTx };

// One frame of a log. `iface` points into storage that outlives the call that produced it: the parsed
// line for parse_candump_line(), the reader's interned names (valid as long as the reader) for
// CandumpReader::next().
struct CandumpRecord {
  std::int64_t t_ns = 0;  // nanoseconds as written (seconds since 1970 for absolute times); 0 if kNone
  CandumpTime time = CandumpTime::kNone;
  CandumpFormat format = CandumpFormat::kLog;
  FrameDirection direction = FrameDirection::kUnknown;
  std::uint16_t bus = 0;   // reader only: index of `iface` among the interface names seen, in order
  std::uint64_t line = 0;  // reader only: 1-based line number
  std::string_view iface;  // interface (bus) name as written, e.g. "can0"
  Frame frame;
};

enum class CandumpError : std::uint8_t {
  kNone,
  kBadTimestamp,       // '(' not followed by [-]seconds[.fraction] or a date, and ')'
  kTimestampRange,     // more than 9 fraction digits, or beyond the int64 nanosecond range
  kBadDate,            // -t A date or time of day out of range
  kMissingInterface,   // no interface name where one is expected
  kInterfaceTooLong,   // longer than kMaxInterfaceNameLen
  kTooManyInterfaces,  // (reader) more than kMaxInterfaces distinct names
  kMissingFrame,       // nothing after the interface name
  kBadFrame,           // log format: invalid can-utils frame text (see CandumpParse::frame_error)
  kBadId,              // not 3 or 8 hex digits, or an 11-bit id above 0x7FF
  kBadFlags,           // screen -x: expected "RX|TX B|- E|-"
  kBadLength,          // screen: expected "[0..8]", "[NN]" with a CAN FD length, or "{0..F}"
  kBadDataByte,        // screen: a data byte is not two hex digits
  kLengthMismatch,     // screen: the number of data bytes differs from the bracketed length
  kTrailingText,       // unexpected text after the frame
  kLineTooLong,        // (reader) longer than CandumpReaderOptions::max_line_length
  kUnexpectedDetail,   // (reader) a tab-indented error-frame detail line not following an error frame
};

// A short description of an error, for messages ("interface name longer than 32 characters").
[[nodiscard]] std::string_view describe(CandumpError error) noexcept;

enum class CandumpLineKind : std::uint8_t {
  kFrame,        // `record` holds a frame
  kBlank,        // empty or only spaces
  kDropCount,    // candump's "DROPCOUNT: dropped N CAN frame(s) ..." notice; `dropped` holds N
  kErrorDetail,  // starts with a tab: candump -e's decoded error-frame classes under an error frame
};

struct CandumpParse {
  CandumpError error = CandumpError::kNone;
  std::size_t offset = 0;  // 0-based position in the line where the problem was found
  FrameTextError frame_error = FrameTextError::kNone;  // detail of kBadFrame
  CandumpLineKind kind = CandumpLineKind::kFrame;
  std::uint32_t dropped = 0;  // kDropCount only
  [[nodiscard]] bool ok() const noexcept { return error == CandumpError::kNone; }
};

// Parses one line (without its line ending) of either format. On success with kind kFrame, `out` holds the
// frame and `out.iface` points into `line`; `out.bus` and `out.line` are left 0. On error `out` is
// unspecified. Stateless, never allocates.
[[nodiscard]] CandumpParse parse_candump_line(std::string_view line, CandumpRecord& out) noexcept;

struct CandumpReaderOptions {
  // `candump -t d` prints each timestamp as the time since the previous frame: when set, the reader
  // returns their running sum (the time since the first frame, as `-t z` would print it).
  bool accumulate_deltas = false;
  std::size_t max_line_length = 4096;  // bytes without the line ending; longer lines are bad lines
};
inline constexpr std::size_t kMaxLineLengthLimit = std::size_t{1} << 24;  // largest max_line_length

// Where and why a line was rejected: "file:line:column: reason".
struct CandumpLineError {
  std::uint64_t line = 0;  // 1-based
  std::size_t column = 0;  // 1-based
  CandumpError error = CandumpError::kNone;
  FrameTextError frame_error = FrameTextError::kNone;  // detail of kBadFrame
};

struct CandumpStats {
  std::uint64_t lines = 0;    // every line read, including bad and blank ones
  std::uint64_t records = 0;  // frames returned
  std::uint64_t bad_lines = 0;
  std::uint64_t blank_lines = 0;
  std::uint64_t detail_lines = 0;     // error-frame detail lines (candump -e)
  std::uint64_t dropcount_lines = 0;  // candump DROPCOUNT notices
  std::uint64_t dropped_frames = 0;   // sum of the frames those notices report as dropped
  std::uint64_t bytes = 0;            // bytes consumed, line endings included
};

enum class ReadResult : std::uint8_t {
  kRecord,   // the record argument holds the next frame
  kBadLine,  // a line was rejected: last_error() says where and why; call next() again to go on
  kEnd,      // no more input
};

// Pull reader over a stream or an in-memory text. Memory use is fixed at construction (a line buffer of
// max(64 KiB, max_line_length + 1) bytes for streams, none for memory, plus the interned interface names),
// whatever the length of the input. Reading a stream takes what its buffer holds and blocks only when it
// is empty, so a live pipe (`candump -L can0 | navgw ...`) is returned line by line as it arrives. For
// std::cin call std::ios::sync_with_stdio(false) first: a cin synchronised with stdio buffers nothing and
// is then read one character per call.
class CandumpReader {
 public:
  // Reads from `in`'s stream buffer (which must outlive the reader), bypassing the stream's formatted
  // input and state flags. Throws std::invalid_argument if max_line_length > kMaxLineLengthLimit.
  explicit CandumpReader(std::istream& in, CandumpReaderOptions options = {});
  // Parses `text` in place; it must outlive the reader. Throws as the stream form does.
  explicit CandumpReader(std::string_view text, CandumpReaderOptions options = {});

  // Advances to the next frame, bad line or the end. Blank, DROPCOUNT and error-detail lines are counted
  // in stats() and skipped. After kEnd every further call returns kEnd.
  [[nodiscard]] ReadResult next(CandumpRecord& out) noexcept;

  [[nodiscard]] const CandumpLineError& last_error() const noexcept { return error_; }
  [[nodiscard]] const CandumpStats& stats() const noexcept { return stats_; }
  // Interface names in order of first appearance; a record's `bus` indexes this list.
  [[nodiscard]] std::size_t bus_count() const noexcept { return names_.size(); }
  [[nodiscard]] std::string_view bus_name(std::size_t bus) const noexcept;
  // True if the stream's buffer threw while reading; the reader then ended as at end of input.
  [[nodiscard]] bool stream_failed() const noexcept { return stream_failed_; }
  // Bytes of line buffer owned by the reader (constant for its lifetime).
  [[nodiscard]] std::size_t buffer_capacity() const noexcept { return buffer_.size(); }

 private:
  enum class Fetch : std::uint8_t { kLine, kTooLong, kEnd };
  struct NameRef {
    std::uint32_t offset = 0;
    std::uint32_t size = 0;
  };

  Fetch fetch_line(std::string_view& line) noexcept;
  Fetch fetch_from_stream(std::string_view& line) noexcept;
  void refill() noexcept;
  bool intern(std::string_view name, std::uint16_t& bus, std::string_view& stored) noexcept;
  ReadResult reject(std::size_t column, CandumpError error, FrameTextError frame_error) noexcept;

  CandumpReaderOptions options_;
  std::istream* in_ = nullptr;
  std::vector<char> buffer_;  // stream mode: bytes [begin_, fill_) are read but not yet consumed
  const char* text_ = nullptr;
  std::size_t begin_ = 0;
  std::size_t fill_ = 0;
  bool eof_ = false;
  bool stream_failed_ = false;
  bool after_error_frame_ = false;  // the previous line was an error frame (detail lines may follow)
  std::int64_t delta_sum_ns_ = 0;
  std::vector<char> name_chars_;  // reserved at construction, never reallocated: views stay valid
  std::vector<NameRef> names_;
  std::size_t last_bus_ = 0;
  CandumpLineError error_;
  CandumpStats stats_;
};

// Screen-format timestamp variants (candump -t).
enum class ScreenTime : std::uint8_t {
  kNone,      // no timestamp
  kAbsolute,  // -t a: `(%010lu.%06lu)`
  kDate,      // -t A: `(YYYY-MM-DD hh:mm:ss.ffffff)`, written in UTC
  kRelative,  // -t d / -t z: `(%03lu.%06lu)`; the caller passes the relative time in t_ns
};

struct CandumpWriteOptions {
  CandumpFormat format = CandumpFormat::kLog;
  ScreenTime screen_time = ScreenTime::kNone;  // screen format only; the log format is always absolute
  int subsecond_digits = 6;                    // 6 as candump prints (truncated toward -inf), up to 9
  std::size_t iface_width = 0;  // screen: right-align names to this width (candump: the longest name)
  bool direction = false;       // log: python-can " R"/" T"; screen: candump -x "  RX B E" columns
  bool indent_sff = false;      // screen: indent 11-bit ids as candump does once it saw a 29-bit id
};

inline constexpr std::size_t kMaxCandumpLineLen = 512;

// Writes one line (without a line ending) into `out` (at least kMaxCandumpLineLen bytes) and returns its
// length, or 0 if the record cannot be written: an interface name empty or longer than
// kMaxInterfaceNameLen, a length the frame kind cannot have, or subsecond_digits outside 0..9.
// Lines are printed as candump prints them: with 6 subsecond digits the log format is candump -L's line
// byte for byte, the screen format candump's console line.
std::size_t format_candump_line(const CandumpRecord& record, const CandumpWriteOptions& options,
                                char* out) noexcept;

// Writes records as lines to a stream.
class CandumpWriter {
 public:
  explicit CandumpWriter(std::ostream& out, CandumpWriteOptions options = {})
      : out_(out), options_(options) {}
  // False if the record cannot be written (see format_candump_line) or the stream is in a failed state.
  bool write(const CandumpRecord& record);

 private:
  std::ostream& out_;
  CandumpWriteOptions options_;
};

}  // namespace navgw::can
