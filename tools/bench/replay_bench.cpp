// Replay throughput in input frames per second of the process's CPU time, on the real RAV4 log (2.3 k
// frames/s of bus time, most of them ids the configuration does not map) and on the simulated urban drive
// with a 1 kHz IMU (2.4 k frames/s, nearly all mapped):
//   BM_Replay    `navgw replay` end to end (run_replay: read the log file, pipeline, nav.log, trajectory
//                files, summary.json, plots), configuration loading included;
//   BM_Pipeline  Pipeline::on_frame alone on frames preloaded into memory, output frames counted.
// The simulated drive is made once per run by the frame generator (as `navgw sim urban --imu-rate 1000`
// makes it, seed 1) in the build tree.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/sim/frame_generator.hpp"
#include "navgw/sim/scenarios.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/replay.hpp"
#include "navgw/tools/sim_files.hpp"

namespace navgw::gw {
namespace {

const std::filesystem::path kSource = NAVGW_SOURCE_DIR;
const std::filesystem::path kOut = NAVGW_BENCH_OUTPUT_DIR;

struct Case {
  std::filesystem::path config;
  std::filesystem::path log;
};

Case rav4() {
  return {kSource / "gateway/config/rav4.toml",
          std::filesystem::path(NAVGW_TESTDATA) / "comma2k19_rav4/can.log"};
}

Case sim_1khz_imu() {
  static const std::filesystem::path log = [] {
    std::filesystem::create_directories(kOut);
    const std::filesystem::path path = kOut / "urban_imu1000.log";
    const nav::FrameGenerator generator(load_dbc_or_throw((kSource / "dbc/vehicle_sensors.dbc").string()),
                                        "vehicle_sensors.dbc");
    const nav::TrajectoryBuildResult urban = nav::SegmentTrajectory::build(*nav::builtin_scenario("urban"));
    nav::TrajectorySampler truth(*urban.trajectory);
    nav::FrameGeneratorConfig config;  // `navgw sim urban --imu-rate 1000`: industrial IMU, seed 1
    config.sensors = nav::default_simulator_config(nav::ImuGrade::kIndustrial);
    config.start_ns = 1'700'000'000'000'000'000;
    config.imu_period_ns = 1'000'000;
    SimFilePaths paths;
    paths.log = path.string();
    SimFiles files(paths);
    (void)generator.run(truth, config, files);
    files.finish();
    return path;
  }();
  return {kSource / "gateway/config/vehicle_sensors.toml", log};
}

// The log's records in memory and, per record, its pipeline bus (nullopt: an interface no bus maps), as
// run_replay resolves interface names.
struct LoadedLog {
  std::vector<can::TimedFrame> frames;
  std::vector<std::optional<std::size_t>> bus;
};

LoadedLog load_log(const std::filesystem::path& log, const Config& config) {
  std::ifstream in(log, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + log.string());
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const Pipeline pipeline(config);
  can::CandumpReader reader{std::string_view{text}};
  LoadedLog out;
  can::CandumpRecord r;
  while (reader.next(r) != can::ReadResult::kEnd) {
    out.frames.push_back({r.t_ns, r.frame});
    out.bus.push_back(pipeline.bus_for_log_interface(reader.bus_name(r.bus)));
  }
  return out;
}

void report(benchmark::State& state, std::uint64_t frames) {
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_Replay(benchmark::State& state, Case (*make)()) {
  const Case c = make();
  const Config config = load_config(c.config);
  ReplayOptions options;
  options.log = c.log;
  options.out_dir = kOut / ("replay_" + c.config.stem().string());
  std::uint64_t frames = 0;
  for (auto _ : state) {
    const ReplayResult r = run_replay(config, options);
    frames += r.log_records;
  }
  report(state, frames);
}
// run_replay works on more than one thread (the reader and pipeline, the file writer, with a truth its
// loader): the CPU time, and the rates per CPU second, are the whole process's.
BENCHMARK_CAPTURE(BM_Replay, rav4, rav4)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Replay, sim_1khz_imu, sim_1khz_imu)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

void BM_Pipeline(benchmark::State& state, Case (*make)()) {
  const Case c = make();
  const Config config = load_config(c.config);
  const LoadedLog log = load_log(c.log, config);
  std::uint64_t frames = 0;
  std::uint64_t outputs = 0;
  const Pipeline::OutputSink sink = [&outputs](std::int64_t, const can::Frame&) { ++outputs; };
  for (auto _ : state) {
    state.PauseTiming();  // a fresh pipeline (DBC loading) per pass over the log
    Pipeline pipeline(config);
    state.ResumeTiming();
    for (std::size_t i = 0; i < log.frames.size(); ++i) {
      if (log.bus[i]) pipeline.on_frame(*log.bus[i], log.frames[i], sink);
    }
    frames += log.frames.size();
  }
  benchmark::DoNotOptimize(outputs);
  report(state, frames);
}
BENCHMARK_CAPTURE(BM_Pipeline, rav4, rav4)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Pipeline, sim_1khz_imu, sim_1khz_imu)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace navgw::gw

BENCHMARK_MAIN();
