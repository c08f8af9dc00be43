// Accuracy of the EKF on simulated urban drives (ekf_drive.hpp's test_drive: 50-60 km/h streets, stops,
// right and left turns, a hill): 40 s parked alignment, 300 s of driving with GNSS, then 300 s without.
// The simulator runs its full error models (turn-on and in-run biases, scale factors, cross-coupling,
// g-sensitivity, quantization, correlated GNSS errors, 1-3 % tyre radius errors); the filter gets its
// process noise from the IMU grade. Prints one Markdown table row per IMU grade over `seeds` seeds:
// maximum horizontal error during the unaided phase as % of the distance travelled unaided, largest
// heading and height (baro) error of the unaided phase, mean and worst. Then, for the height, what the
// simulated sensor errors alone allow (DriveResult::gnss_height_offset_floor_m, baro_drift_after_gnss_m;
// the same for both grades, which share a seed's GNSS and baro errors): the height error of an estimator
// that knew every height change exactly and used the fixes optimally, rms and worst over the seeds, and
// that floor with the unaided baro drift added (an estimator that follows the baro once GNSS is gone).
//   nav_ekf_accuracy [seeds [per-seed]]   (default 10: seeds 1..10; any second argument also prints
//   each run)
//   nav_ekf_accuracy floor [sequences]    (default 4000) the same floors from the GNSS and baro alone over
//   many seeds, and how the harness's ways of weighing the fixes compare with the optimal estimate
// Not a timed benchmark: accuracy only, deterministic for a seed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../tests/ekf_drive.hpp"
#include "navgw/nav/baro.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/sensor_sim.hpp"

namespace {

using navgw::nav::ImuGrade;
namespace test = navgw::nav::test;

constexpr double kRestS = 40.0;  // the parked start of test_drive()

struct Stat {
  double sum = 0.0;
  double worst = 0.0;
  void add(double v) {
    sum += v;
    worst = std::max(worst, v);
  }
};

// The simulated GNSS and baro draw their errors independently of the motion, so a receiver and a
// barometer parked at the drive's start give each seed's error sequences of the drive (the baro's to the
// ~0.5 % its scale changes with height). Per sequence: the fixes' vertical errors over the GNSS phase,
// the constant offset estimated from them, and the baro's error change over the unaided phase.
void print_floors(int sequences) {
  using namespace navgw::nav;
  const SimulatorConfig sc = default_simulator_config(ImuGrade::kIndustrial);
  constexpr double kGnssDt = 0.1, kBaroDt = 0.04;  // the harness's rates
  const double gnss_off_s = kRestS + 300.0, end_s = kRestS + 600.0;
  const double phi = std::exp(-kGnssDt / sc.gnss.correlation_time_s);
  const double w_end = 1.0 / (1.0 + phi), w_interior = (1.0 - phi) / (1.0 + phi);
  NavState parked;
  parked.pos = test::test_drive(0.0).start.pos;
  // Offset estimates: exact (both ends weighted), the harness's white-equivalent fusion starting from the
  // first fix with sigma sqrt(1 + phi) (the first end only), with the fix's own sigma, and with the first
  // fix weighed like every other (the plain mean).
  const std::array<const char*, 4> names{"exact (AR(1) BLUE)",
                                         "white-equivalent, first fix sqrt(1 + phi) sigma",
                                         "white-equivalent, first fix sigma", "white-equivalent, plain mean"};
  const std::array<double, 4> w_first{w_end, w_end, 1.0, w_interior};
  const std::array<double, 4> w_last{w_end, w_interior, w_interior, w_interior};
  std::array<double, 4> sum_sq{};
  int exact_over = 0, with_drift_over = 0;
  double drift_sum = 0.0, drift_sq = 0.0;
  for (int s = 1; s <= sequences; ++s) {
    const auto seed = static_cast<std::uint64_t>(s);
    GnssSensor gnss(sc.gnss, derive_seed(seed, stream_index(SimStream::kGnss)));
    BaroSensor baro(sc.baro, derive_seed(seed, stream_index(SimStream::kBaro)));
    std::vector<double> y;
    for (int k = 0; k * kGnssDt < gnss_off_s - 1e-9; ++k) {
      parked.t_s = k * kGnssDt;
      y.push_back(gnss.update(parked).pos.h_m - parked.pos.h_m);
    }
    double baro_off = 0.0, baro_end = 0.0;  // mean errors over the last second of each phase
    int n_off = 0, n_end = 0;
    for (int k = 0; k * kBaroDt < end_s - 1e-9; ++k) {
      parked.t_s = k * kBaroDt;
      const double e = isa_pressure_altitude_m(baro.update(parked).pressure_pa) - parked.pos.h_m;
      if (parked.t_s < gnss_off_s && parked.t_s >= gnss_off_s - 1.0) {
        baro_off += e;
        ++n_off;
      }
      if (parked.t_s >= end_s - 1.0) {
        baro_end += e;
        ++n_end;
      }
    }
    const double d = baro_end / n_end - baro_off / n_off;
    drift_sum += d;
    drift_sq += d * d;
    for (std::size_t v = 0; v < names.size(); ++v) {
      const double c = test::weighted_constant_estimate(y, w_first[v], w_interior, w_last[v]);
      sum_sq[v] += c * c;
      if (v == 0) {
        exact_over += std::abs(c) > 2.0 ? 1 : 0;
        with_drift_over += std::abs(c + d) > 2.0 ? 1 : 0;
      }
    }
  }
  const double n = sequences;
  std::printf("%d GNSS (2 m vertical, 30 s) and baro sequences, GNSS for %.0f s, then %.0f s without:\n",
              sequences, gnss_off_s, end_s - gnss_off_s);
  for (std::size_t v = 0; v < names.size(); ++v)
    std::printf("  height offset rms, %s: %.3f m\n", names[v], std::sqrt(sum_sq[v] / n));
  const double drift_mean = drift_sum / n;
  std::printf("  baro drift over the unaided phase: mean %+.3f m, sd %.3f m\n", drift_mean,
              std::sqrt(drift_sq / n - drift_mean * drift_mean));
  std::printf("  |exact offset| > 2 m: %.2f %%; |exact offset + drift| > 2 m: %.2f %%\n",
              100.0 * exact_over / n, 100.0 * with_drift_over / n);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "floor") {
    print_floors(argc > 2 ? std::max(1, std::atoi(argv[2])) : 4000);
    return 0;
  }
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  const bool per_seed = argc > 2;
  std::printf(
      "| grade | seeds | unaided distance (mean) | max horizontal error / distance: mean | worst | "
      "max heading error: mean | worst | max height error: mean | worst |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  Stat floor_sq, floor_abs, floor_with_drift;
  for (const ImuGrade grade : {ImuGrade::kIndustrial, ImuGrade::kConsumer}) {
    Stat distance, rel, heading, height;
    for (int s = 1; s <= seeds; ++s) {
      test::DriveOptions o;
      o.grade = grade;
      o.seed = static_cast<std::uint64_t>(s);
      o.drive_duration_s = 600.0;
      o.gnss_off_after_s = kRestS + 300.0;
      const test::DriveResult r = test::run_drive(o);
      distance.add(r.distance_after_gnss_m);
      rel.add(100.0 * r.max_horizontal_error_after_gnss_m / r.distance_after_gnss_m);
      heading.add(r.max_heading_error_after_gnss_rad * navgw::nav::kRadToDeg);
      height.add(r.max_height_error_after_gnss_m);
      if (grade == ImuGrade::kIndustrial) {
        floor_sq.add(r.gnss_height_offset_floor_m * r.gnss_height_offset_floor_m);
        floor_abs.add(std::abs(r.gnss_height_offset_floor_m));
        floor_with_drift.add(std::abs(r.gnss_height_offset_floor_m + r.baro_drift_after_gnss_m));
      }
      if (per_seed) {
        std::printf(
            "%s seed %d: %.0f m, %.2f m (%.3f %%), heading %.3f deg, height %.2f m (final %+.2f m; floor "
            "%+.2f m, baro drift %+.2f m), odo scale error %.5f (sigma %.5f)\n",
            std::string(navgw::nav::imu_grade_name(grade)).c_str(), s, r.distance_after_gnss_m,
            r.max_horizontal_error_after_gnss_m,
            100.0 * r.max_horizontal_error_after_gnss_m / r.distance_after_gnss_m,
            r.max_heading_error_after_gnss_rad * navgw::nav::kRadToDeg, r.max_height_error_after_gnss_m,
            r.final_height_error_m, r.gnss_height_offset_floor_m, r.baro_drift_after_gnss_m,
            r.odo_scale_estimate - r.odo_scale_truth, r.odo_scale_sigma);
      }
    }
    const double n = seeds;
    std::printf("| %s | %d | %.0f m | %.3f %% | %.3f %% | %.3f deg | %.3f deg | %.2f m | %.2f m |\n",
                std::string(navgw::nav::imu_grade_name(grade)).c_str(), seeds, distance.sum / n, rel.sum / n,
                rel.worst, heading.sum / n, heading.worst, height.sum / n, height.worst);
  }
  std::printf(
      "\nheight floor from the GNSS errors: rms %.2f m, worst %.2f m; with the unaided baro drift: worst "
      "%.2f m\n",
      std::sqrt(floor_sq.sum / seeds), floor_abs.worst, floor_with_drift.worst);
  return 0;
}
