// candump log parsing (lines/s) on the real RAV4 log held in memory, candump line writing, and the E2E
// checksums' throughput.
#include <benchmark/benchmark.h>

#include <array>
#include <fstream>
#include <istream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/e2e.hpp"

namespace navgw::can {
namespace {

const std::string& rav4_log() {
  static const std::string text = [] {
    const std::string path = std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/can.log";
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  return text;
}

std::vector<CandumpRecord> rav4_records() {
  CandumpReader reader(std::string_view{rav4_log()});
  std::vector<CandumpRecord> records;
  CandumpRecord r;
  while (reader.next(r) == ReadResult::kRecord)
    records.push_back(r);
  return records;
}

// A stream buffer over text that is already in memory, so that the stream path is measured without a copy.
class MemoryBuf : public std::streambuf {
 public:
  explicit MemoryBuf(std::string_view text) {
    char* p = const_cast<char*>(text.data());  // std::streambuf's get area is char*; it is only read
    setg(p, p, p + text.size());
  }
};

void report(benchmark::State& state, std::uint64_t lines, std::uint64_t bytes) {
  state.SetItemsProcessed(static_cast<std::int64_t>(lines));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["lines/s"] = benchmark::Counter(static_cast<double>(lines), benchmark::Counter::kIsRate);
}

// The reader parsing the text in place (a memory-mapped or preloaded log).
void BM_CandumpReadMemory(benchmark::State& state) {
  const std::string& text = rav4_log();
  std::uint64_t lines = 0;
  for (auto _ : state) {
    CandumpReader reader(std::string_view{text});
    CandumpRecord r;
    while (reader.next(r) != ReadResult::kEnd)
      benchmark::DoNotOptimize(r.frame.data[0]);
    lines += reader.stats().lines;
  }
  report(state, lines, static_cast<std::uint64_t>(state.iterations()) * text.size());
}
BENCHMARK(BM_CandumpReadMemory)->Unit(benchmark::kMillisecond);

// The reader pulling from a std::istream (its chunked buffer path, as for a file or a pipe).
void BM_CandumpReadStream(benchmark::State& state) {
  const std::string& text = rav4_log();
  std::uint64_t lines = 0;
  for (auto _ : state) {
    MemoryBuf buf(text);
    std::istream in(&buf);
    CandumpReader reader(in);
    CandumpRecord r;
    while (reader.next(r) != ReadResult::kEnd)
      benchmark::DoNotOptimize(r.frame.data[0]);
    lines += reader.stats().lines;
  }
  report(state, lines, static_cast<std::uint64_t>(state.iterations()) * text.size());
}
BENCHMARK(BM_CandumpReadStream)->Unit(benchmark::kMillisecond);

void BM_CandumpWriteLog(benchmark::State& state) {
  const std::vector<CandumpRecord> records = rav4_records();
  std::array<char, kMaxCandumpLineLen> line{};
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    for (const CandumpRecord& r : records) {
      bytes += format_candump_line(r, {}, line.data());
      benchmark::DoNotOptimize(line.data());
    }
  }
  report(state, static_cast<std::uint64_t>(state.iterations()) * records.size(), bytes);
}
BENCHMARK(BM_CandumpWriteLog)->Unit(benchmark::kMillisecond);

std::vector<std::uint8_t> payload(std::size_t n) {
  std::vector<std::uint8_t> bytes(n);
  for (std::size_t i = 0; i < n; ++i)
    bytes[i] = static_cast<std::uint8_t>(i * 37U + 11U);
  return bytes;
}

void BM_Crc8SaeJ1850(benchmark::State& state) {
  const std::vector<std::uint8_t> bytes = payload(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(crc8_sae_j1850(bytes));
  state.SetBytesProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Crc8SaeJ1850)->Arg(7)->Arg(63)->Arg(4096);

void BM_Crc8H2F(benchmark::State& state) {
  const std::vector<std::uint8_t> bytes = payload(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(crc8_h2f(bytes));
  state.SetBytesProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Crc8H2F)->Arg(7)->Arg(63)->Arg(4096);

// A receiver's full per-frame check (length, checksum, counter, hysteresis) on 8-byte frames.
void BM_E2eCheckFrame(benchmark::State& state) {
  E2eProfile p;
  p.checksum.algorithm = static_cast<ChecksumAlgorithm>(state.range(0));
  p.checksum.byte = 7;
  p.counter = BitLayout{.start_bit = 6, .length = 6, .order = BitOrder::kMotorola};
  E2eProtector protector(p);
  E2eChecker checker(p);
  std::vector<Frame> frames(64);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].id = 0x2E4;
    frames[i].len = 8;
    for (std::size_t b = 0; b < 7; ++b)
      frames[i].data[b] = static_cast<std::uint8_t>(i * 13U + b);
    protector.protect(frames[i]);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker.check(frames[i]));
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_E2eCheckFrame)
    ->ArgName("algorithm")
    ->Arg(static_cast<int>(ChecksumAlgorithm::kCrc8))
    ->Arg(static_cast<int>(ChecksumAlgorithm::kToyotaSum));

}  // namespace
}  // namespace navgw::can

BENCHMARK_MAIN();
