// Dead-reckoning throughput: steps per second of DeadReckoner alone (2-D gyro, 3-D with curvilinear
// position and Earth-rate compensation, gyro-smoothed magnetic heading) and of the wheel-odometry + DR
// pipeline on four wheels. Each iteration is one 100 Hz step of a steady 25 m-radius turn.
#include <benchmark/benchmark.h>

#include <cmath>

#include "navgw/nav/dead_reckoning.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kDt = 0.01;
constexpr double kSpeed = 10.0;
constexpr double kOmega = kSpeed / 25.0;

void run_dr(benchmark::State& state, const DeadReckoningConfig& config, const DrInitialState& initial) {
  DeadReckoner dr(config, initial);
  DrInput in;
  in.speed_mps = kSpeed;
  in.yaw_rate_radps = kOmega;
  in.odometry_yaw_rate_radps = kOmega;
  in.pitch_rad = 0.02;
  in.roll_rad = 0.01;
  double t = 0.0;
  long k = 0;
  for (auto _ : state) {
    t += kDt;
    in.t_s = t;
    // A magnetometer update every tenth step, as at 10 Hz next to a 100 Hz gyro.
    in.magnetic_heading_rad =
        (++k % 10 == 0) ? std::optional<double>(std::remainder(kOmega * t, 2.0 * kPi)) : std::nullopt;
    benchmark::DoNotOptimize(dr.step(in));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Dr2dGyro(benchmark::State& state) {
  run_dr(state, {}, {0.0, 0.0, kSpeed, {}});
}
BENCHMARK(BM_Dr2dGyro);

void BM_Dr3dPitchLlhEarthRate(benchmark::State& state) {
  DeadReckoningConfig c;
  c.dimension = DrDimension::k3D;
  run_dr(state, c, {0.0, 0.0, kSpeed, Geodetic{0.8, 0.2, 120.0}});
}
BENCHMARK(BM_Dr3dPitchLlhEarthRate);

void BM_Dr2dGyroSmoothedMagnetic(benchmark::State& state) {
  DeadReckoningConfig c;
  c.heading_source = HeadingSource::kGyroSmoothedMagnetic;
  run_dr(state, c, {0.0, 0.0, kSpeed, {}});
}
BENCHMARK(BM_Dr2dGyroSmoothedMagnetic);

void BM_FourWheelOdometryPlusDr(benchmark::State& state) {
  OdometryConfig oc;
  oc.speed_wheels = SpeedWheels::kAllFour;
  WheelOdometer odo(oc);
  DeadReckoner dr({}, {0.0, 0.0, kSpeed, {}});
  const VehicleGeometry& g = oc.geometry;
  const double R = kSpeed / kOmega;
  OdometryInput oi;
  oi.wheel_speed = {kOmega * std::hypot(g.wheelbase_m, R + 0.5 * g.track_front_m),
                    kOmega * std::hypot(g.wheelbase_m, R - 0.5 * g.track_front_m),
                    kOmega * (R + 0.5 * g.track_rear_m), kOmega * (R - 0.5 * g.track_rear_m)};
  oi.yaw_rate_radps = kOmega;
  oi.specific_force_x_mps2 = 0.0;
  DrInput in;
  in.yaw_rate_radps = kOmega;
  double t = 0.0;
  for (auto _ : state) {
    t += kDt;
    oi.t_s = t;
    const OdometryOutput o = odo.update(oi);
    in.t_s = t;
    in.speed_mps = o.speed_mps;
    benchmark::DoNotOptimize(dr.step(in));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FourWheelOdometryPlusDr);

}  // namespace
}  // namespace navgw::nav

BENCHMARK_MAIN();
