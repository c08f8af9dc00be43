// libFuzzer target for the candump log reader. Beyond "no crash, no sanitizer report" it checks three
// properties on every input:
//   1. the stream reader (fed in chunks of an input-chosen size) returns exactly what the in-memory reader
//      returns: records, rejected lines with their line and column, and statistics;
//   2. every record written back as a log line, and as a screen line, parses to the same frame and time;
//   3. the statistics add up: every line is a record, a bad, blank, detail or DROPCOUNT line.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "../tests/chunked_streambuf.hpp"
#include "navgw/can/candump.hpp"

namespace {

using navgw::can::CandumpFormat;
using navgw::can::CandumpReader;
using navgw::can::CandumpReaderOptions;
using navgw::can::CandumpRecord;
using navgw::can::CandumpWriteOptions;
using navgw::can::Frame;
using navgw::can::FrameKind;
using navgw::can::ReadResult;
using navgw::can::ScreenTime;

void require(bool condition) {
  if (!condition) std::abort();
}

struct Item {
  ReadResult result;
  CandumpRecord record;  // valid for kRecord; iface points into the reader that made it
  std::string iface;
  navgw::can::CandumpLineError error;
};

std::vector<Item> read_all(CandumpReader& reader) {
  std::vector<Item> items;
  Item item;
  while ((item.result = reader.next(item.record)) != ReadResult::kEnd) {
    item.iface = item.result == ReadResult::kRecord ? std::string(item.record.iface) : std::string();
    item.error = reader.last_error();
    items.push_back(item);
  }
  return items;
}

bool same_frame(const Frame& a, const Frame& b) {
  if (a.id != b.id || a.extended != b.extended || a.kind != b.kind || a.len != b.len) return false;
  if (a.kind == FrameKind::kFd && (a.brs != b.brs || a.esi != b.esi)) return false;
  if (a.kind == FrameKind::kRemote) return true;
  for (std::size_t i = 0; i < a.len; ++i)
    if (a.data[i] != b.data[i]) return false;
  return true;
}

void check_rewrite(const CandumpRecord& r, const CandumpWriteOptions& options) {
  std::array<char, navgw::can::kMaxCandumpLineLen> line{};
  const std::size_t n = navgw::can::format_candump_line(r, options, line.data());
  require(n > 0 && n <= line.size());
  CandumpRecord back;
  const navgw::can::CandumpParse p = navgw::can::parse_candump_line({line.data(), n}, back);
  require(p.ok() && p.kind == navgw::can::CandumpLineKind::kFrame);
  require(back.t_ns == r.t_ns && back.iface == r.iface && same_frame(back.frame, r.frame));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // A short line limit reaches the too-long path with small inputs; the first byte picks the chunking.
  const CandumpReaderOptions options{.accumulate_deltas = size % 2 == 1, .max_line_length = 300};
  const std::size_t chunk = size == 0 ? 1 : data[0] % 64U + 1U;

  CandumpReader memory(text, options);
  const std::vector<Item> expected = read_all(memory);
  navgw::can::testing::ChunkedStreambuf buf(std::string(text), chunk);
  std::istream in(&buf);
  CandumpReader stream(in, options);
  const std::vector<Item> actual = read_all(stream);

  require(actual.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const Item& e = expected[i];
    const Item& a = actual[i];
    require(a.result == e.result);
    if (e.result == ReadResult::kRecord) {
      require(a.record.t_ns == e.record.t_ns && a.record.line == e.record.line &&
              a.record.bus == e.record.bus && a.iface == e.iface &&
              same_frame(a.record.frame, e.record.frame));
      check_rewrite(e.record, {.subsecond_digits = 9});
      check_rewrite(e.record, {.format = CandumpFormat::kScreen,
                               .screen_time = ScreenTime::kAbsolute,
                               .subsecond_digits = 9,
                               .direction = true});
    } else {
      require(a.error.line == e.error.line && a.error.column == e.error.column &&
              a.error.error == e.error.error);
    }
  }
  const navgw::can::CandumpStats& s = memory.stats();
  require(s.bytes == size && stream.stats().bytes == size && stream.stats().lines == s.lines);
  require(s.lines == s.records + s.bad_lines + s.blank_lines + s.detail_lines + s.dropcount_lines);
  return 0;
}
