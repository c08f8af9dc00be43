// Accuracy of the EKF on simulated urban drives (ekf_drive.hpp's test_drive: 50-60 km/h streets, stops,
// right and left turns, a hill): 40 s parked alignment, 300 s of driving with GNSS, then 300 s without.
// The simulator runs its full error models (turn-on and in-run biases, scale factors, cross-coupling,
// g-sensitivity, quantization, correlated GNSS errors, 1-3 % tyre radius errors); the filter gets its
// process noise from the IMU grade. Prints one Markdown table row per IMU grade over `seeds` seeds:
// maximum horizontal error during the unaided phase as % of the distance travelled unaided, largest
// heading and height (baro) error of the unaided phase, mean and worst.
//   nav_ekf_accuracy [seeds [per-seed]]   (default 10: seeds 1..10; any second argument also prints
//   each run)
// Not a timed benchmark: accuracy only, deterministic for a seed.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../tests/ekf_drive.hpp"
#include "navgw/nav/rotation.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  const bool per_seed = argc > 2;
  std::printf(
      "| grade | seeds | unaided distance (mean) | max horizontal error / distance: mean | worst | "
      "max heading error: mean | worst | max height error: mean | worst |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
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
      if (per_seed) {
        std::printf(
            "%s seed %d: %.0f m, %.2f m (%.3f %%), heading %.3f deg, height %.2f m, odo scale error "
            "%.5f (sigma %.5f)\n",
            std::string(navgw::nav::imu_grade_name(grade)).c_str(), s, r.distance_after_gnss_m,
            r.max_horizontal_error_after_gnss_m,
            100.0 * r.max_horizontal_error_after_gnss_m / r.distance_after_gnss_m,
            r.max_heading_error_after_gnss_rad * navgw::nav::kRadToDeg, r.max_height_error_after_gnss_m,
            r.odo_scale_estimate - r.odo_scale_truth, r.odo_scale_sigma);
      }
    }
    const double n = seeds;
    std::printf("| %s | %d | %.0f m | %.3f %% | %.3f %% | %.3f deg | %.3f deg | %.2f m | %.2f m |\n",
                std::string(navgw::nav::imu_grade_name(grade)).c_str(), seeds, distance.sum / n, rel.sum / n,
                rel.worst, heading.sum / n, heading.worst, height.sum / n, height.worst);
  }
  return 0;
}
