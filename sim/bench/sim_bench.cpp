// Simulator speed in seconds of drive per second of computation: the truth of a built-in scenario alone,
// and the full sensor suite of a passenger car on it (nav only: no frame encoding or file output, which
// `navgw sim` reports itself).
#include <benchmark/benchmark.h>

#include <string>

#include "navgw/sim/scenarios.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::nav {
namespace {

SegmentTrajectory scenario(const char* name) {
  TrajectoryBuildResult r = SegmentTrajectory::build(*builtin_scenario(name));
  return std::move(*r.trajectory);
}

void report(benchmark::State& state, double drive_s) {
  state.counters["drive_s_per_s"] =
      benchmark::Counter(drive_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Truth at 100 Hz (Runge-Kutta position and wheel distances, closed-form attitude).
void BM_TruthUrban100Hz(benchmark::State& state) {
  const SegmentTrajectory trajectory = scenario("urban");
  for (auto _ : state) {
    TrajectorySampler sampler(trajectory);
    VehicleTruth t;
    for (int k = 0; 0.01 * k <= trajectory.end_time_s(); ++k) {
      benchmark::DoNotOptimize(sampler.sample(0.01 * k, t));
    }
    benchmark::DoNotOptimize(t);
  }
  report(state, trajectory.end_time_s());
}
BENCHMARK(BM_TruthUrban100Hz)->Unit(benchmark::kMillisecond);

// Every sensor of default_simulator_config (IMU at arg Hz, ESC 100 Hz, wheels 50, steering 100, gear 10,
// baro 25, magnetometer 25, GNSS 10, truth 100 Hz) over the urban scenario.
void BM_SensorSuiteUrban(benchmark::State& state) {
  const SegmentTrajectory trajectory = scenario("urban");
  SimulatorConfig config = default_simulator_config(ImuGrade::kIndustrial);
  config.period_ns[stream_index(SimStream::kImu)] = 1'000'000'000 / state.range(0);
  config.period_ns[stream_index(SimStream::kGnss)] = 100'000'000;
  std::int64_t epochs = 0;
  for (auto _ : state) {
    TrajectorySampler sampler(trajectory);
    VehicleSimulator sim(sampler, config, 1);
    SimEpoch e;
    while (sim.next(e) == SimStatus::kOk) {
      benchmark::DoNotOptimize(e);
      ++epochs;
    }
  }
  report(state, trajectory.end_time_s());
  state.counters["epochs_per_s"] =
      benchmark::Counter(static_cast<double>(epochs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SensorSuiteUrban)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace navgw::nav

BENCHMARK_MAIN();
