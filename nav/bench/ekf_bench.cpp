// EKF cost per filter cycle. A cycle is one prediction at the IMU rate (100 Hz) plus the updates due in
// it. The vehicle drives straight north at 10 m/s with consistent measurements, so that the filter stays
// in its normal operating regime for any number of iterations.
//   BM_EkfPredict           prediction only
//   BM_EkfPredictOdometer   prediction + odometer speed + non-holonomic constraints (worst regular cycle)
//   BM_EkfTypicalCycle      the mean cycle at typical rates: odometer/NHC 50 Hz, baro 25 Hz, GNSS position
//                           and velocity 10 Hz
// Run with --benchmark_repetitions=10 and read the median aggregate.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "navgw/nav/ekf.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kDt = 0.01;
constexpr double kSpeed = 10.0;

Ekf make_filter() {
  Ekf ekf{EkfConfig{}};
  EkfInitialState init;
  init.nav.pos = {48.1 * kDegToRad, 11.6 * kDegToRad, 500.0};
  init.nav.v_eb_n_mps = Vec3(kSpeed, 0.0, 0.0);
  ekf.initialize(init);
  return ekf;
}

ImuIncrement increment(double t_s) {
  // Level, heading north: the accelerometers feel the reaction to gravity.
  return {t_s, kDt, Vec3(7.3e-5 * 0.67, 0.0, -7.3e-5 * 0.74) * kDt, Vec3(0.0, 0.0, -9.808) * kDt};
}

void BM_EkfPredict(benchmark::State& state) {
  Ekf ekf = make_filter();
  double t = 0.0;
  for (auto _ : state) {
    t += kDt;
    benchmark::DoNotOptimize(ekf.predict(increment(t)));
  }
}
BENCHMARK(BM_EkfPredict);

void BM_EkfPredictOdometer(benchmark::State& state) {
  Ekf ekf = make_filter();
  double t = 0.0;
  for (auto _ : state) {
    t += kDt;
    benchmark::DoNotOptimize(ekf.predict(increment(t)));
    benchmark::DoNotOptimize(ekf.update_odometer(kSpeed, true));
  }
}
BENCHMARK(BM_EkfPredictOdometer);

void BM_EkfTypicalCycle(benchmark::State& state) {
  Ekf ekf = make_filter();
  double t = 0.0;
  std::uint64_t cycle = 0;
  for (auto _ : state) {
    t += kDt;
    ++cycle;
    benchmark::DoNotOptimize(ekf.predict(increment(t)));
    if (cycle % 2 == 0) benchmark::DoNotOptimize(ekf.update_odometer(kSpeed, true));
    if (cycle % 4 == 0) benchmark::DoNotOptimize(ekf.update_baro(ekf.state().nav.pos.h_m));
    if (cycle % 10 == 0) {
      benchmark::DoNotOptimize(ekf.update_gnss_position(ekf.state().nav.pos, Vec3(1.0, 1.0, 2.0)));
      benchmark::DoNotOptimize(ekf.update_gnss_velocity(ekf.state().nav.v_eb_n_mps, Vec3::Constant(0.05)));
    }
  }
}
BENCHMARK(BM_EkfTypicalCycle);

}  // namespace
}  // namespace navgw::nav

BENCHMARK_MAIN();
