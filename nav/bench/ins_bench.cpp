// Strapdown mechanization throughput: steps per second of each mechanization on the ideal IMU of a
// 100 Hz car-like turn (Groves profile 1's first turn shape: 20 m/s, 0.12 rad/s).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/planar_ins.hpp"
#include "navgw/nav/rotation.hpp"

namespace {

using namespace navgw::nav;

// 20 s of a level right turn at 20 m/s with a 0.12 rad/s yaw rate, sampled at 100 Hz, as exact states.
std::vector<NavState> turn_truth() {
  const Geodetic start{51 * kDegToRad, -1 * kDegToRad, 50.0};
  const double speed = 20.0, rate = 0.12, dt = 0.01;
  std::vector<NavState> states;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * dt;
    const Vec3 p_tp(speed / rate * std::sin(rate * t), speed / rate * (1.0 - std::cos(rate * t)), 0.0);
    NavState s;
    s.t_s = t;
    s.pos = geodetic_from_ned(p_tp, start);
    s.v_eb_n_mps = Vec3(speed * std::cos(rate * t), speed * std::sin(rate * t), 0.0);
    s.C_b_n = dcm_from_euler({0.0, 0.0, rate * t});
    states.push_back(s);
  }
  return states;
}

template <class M>
void BM_Mechanization(benchmark::State& state) {
  const std::vector<NavState> truth = turn_truth();
  const std::vector<ImuIncrement> imu = ideal_imu(truth);
  M ins(truth.front());
  std::size_t i = 0;
  double t = 0.0;
  for (auto _ : state) {
    // Keep the time running on so every step is a valid one; the increments repeat every 20 s.
    ImuIncrement inc = imu[i];
    t += inc.dt_s;
    inc.t_s = t;
    benchmark::DoNotOptimize(ins.step(inc));
    if (++i == imu.size()) i = 0;
  }
  benchmark::DoNotOptimize(ins.state());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK_TEMPLATE(BM_Mechanization, PrecisionNedIns);
BENCHMARK_TEMPLATE(BM_Mechanization, FirstOrderEciIns);

void BM_PlanarIns(benchmark::State& state) {
  PlanarState s0;
  s0.pos = {51 * kDegToRad, -1 * kDegToRad, 50.0};
  s0.speed_mps = 20.0;
  PlanarIns ins(s0, {0.5});
  double t = 0.0;
  for (auto _ : state) {
    t += 0.01;
    benchmark::DoNotOptimize(ins.step(PlanarImuSample{t, 0.12, 0.0, 2.4}, 20.0));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_PlanarIns);

void BM_IdealImu(benchmark::State& state) {
  const std::vector<NavState> truth = turn_truth();
  for (auto _ : state)
    benchmark::DoNotOptimize(ideal_imu(truth));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(truth.size() - 1));
}
BENCHMARK(BM_IdealImu);

}  // namespace

BENCHMARK_MAIN();
