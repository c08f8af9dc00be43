// Decode throughput of the signal codec, id lookup included:
//   - the RAV4 log's can0 traffic (every frame, also those whose id the DBC does not know, in log order);
//   - the same traffic restricted to the ids the DBC knows;
//   - 64-byte CAN FD frames of a message with 32 signals of 16 bits, both byte orders.
// Frames are preloaded into memory; one iteration decodes all of them. Counters: frames/s and signals/s.
#include <benchmark/benchmark.h>

#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/codec.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

const std::string kRavDir = std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/";

std::shared_ptr<const Database> load_or_throw(const DbcParseResult& r) {
  if (!r.ok()) throw std::runtime_error(r.errors.front().to_string());
  return r.database;
}

struct Rav4 {
  Codec codec{load_or_throw(load_dbc(kRavDir + "toyota_rav4_2017.dbc"))};
  std::vector<Frame> can0;   // every can0 frame, in log order
  std::vector<Frame> known;  // those with an id in the DBC
  Rav4() {
    std::ifstream in(kRavDir + "can.log");
    CandumpReader reader(in);
    CandumpRecord rec;
    for (ReadResult r = reader.next(rec); r != ReadResult::kEnd; r = reader.next(rec)) {
      if (r != ReadResult::kRecord || rec.iface != "can0") continue;
      can0.push_back(rec.frame);
      if (codec.find(rec.frame) != nullptr) known.push_back(rec.frame);
    }
    if (can0.empty()) throw std::runtime_error("no can0 frames in " + kRavDir + "can.log");
  }
};

const Rav4& rav4() {
  static const Rav4 data;
  return data;
}

void run(benchmark::State& state, const Codec& codec, const std::vector<Frame>& frames) {
  std::vector<SignalValue> out(codec.max_signal_count());
  std::size_t signals = 0;
  for (auto _ : state) {
    for (const Frame& f : frames) {
      const DecodedFrame d = codec.decode(f, out);
      signals += d.result.valid;
      benchmark::DoNotOptimize(out.data());
    }
    benchmark::ClobberMemory();
  }
  const auto frames_total = static_cast<double>(state.iterations()) * static_cast<double>(frames.size());
  state.counters["frames/s"] = benchmark::Counter(frames_total, benchmark::Counter::kIsRate);
  state.counters["signals/s"] = benchmark::Counter(static_cast<double>(signals), benchmark::Counter::kIsRate);
  state.counters["signals/frame"] = static_cast<double>(signals) / frames_total;
}

void BM_DecodeRav4Can0(benchmark::State& state) {
  run(state, rav4().codec, rav4().can0);
}
void BM_DecodeRav4KnownIds(benchmark::State& state) {
  run(state, rav4().codec, rav4().known);
}

struct Fd64 {
  Codec codec{make_codec()};
  std::vector<Frame> frames;
  Fd64() {
    std::mt19937_64 rng(64);  // fixed payloads: the content does not change the work done
    frames.resize(4096);
    for (Frame& f : frames) {
      f.id = 0x123;
      f.kind = FrameKind::kFd;
      f.len = 64;
      for (auto& b : f.data)
        b = static_cast<std::uint8_t>(rng());
    }
  }
  static std::shared_ptr<const Database> make_codec() {
    std::string text = "VERSION \"\"\nNS_ :\nBS_:\nBU_: ECU\nBO_ 291 FD64: 64 ECU\n";
    for (int i = 0; i < 32; ++i) {
      // Even signals Intel from byte 2i, odd ones Motorola with the MSB at bit 7 of byte 2i.
      const int start = i % 2 == 0 ? 16 * i : 16 * i + 7;
      text += " SG_ S" + std::to_string(i) + " : " + std::to_string(start) + "|16@" +
              (i % 2 == 0 ? "1" : "0") + (i % 4 < 2 ? "+" : "-") + " (0.01,-40) [0|0] \"\" ECU\n";
    }
    return load_or_throw(parse_dbc(text));
  }
};

void BM_DecodeFd64Bytes32Signals(benchmark::State& state) {
  static const Fd64 data;
  run(state, data.codec, data.frames);
}

BENCHMARK(BM_DecodeRav4Can0);
BENCHMARK(BM_DecodeRav4KnownIds);
BENCHMARK(BM_DecodeFd64Bytes32Signals);

}  // namespace
}  // namespace navgw::can

BENCHMARK_MAIN();
