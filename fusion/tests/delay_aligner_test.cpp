#include "navgw/fusion/delay_aligner.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

// Records what reaches it, in order, as "<input>@<time in ms>".
class RecordingNavigator final : public Navigator {
 public:
  explicit RecordingNavigator(std::vector<std::string>& log) : log_(log) {}
  void update(const Measurement& m) override {
    static constexpr std::array<const char*, std::variant_size_v<Measurement>> kNames{
        "imu", "esc", "wheels", "gear", "steering", "baro", "mag", "gnss", "timeouts"};
    add(kNames[m.index()], measurement_time_s(m));
  }
  // A vehicle at 20 m/s north, level, at the time it is asked for; the publication time is the caller's.
  void fill(double t_s, Solution& out) const override {
    const double published_t_s = out.t_s;
    out = Solution{};
    out.t_s = published_t_s;
    out.lat_rad = 48.0 * kDegToRad;
    out.vn_mps = 20.0;
    out.speed_mps = 20.0;
    out.accel_z_mps2 = -nav::gravity_n({out.lat_rad, 0.0, 0.0}).z();
    log_.push_back("fill@" + std::to_string(std::lround(t_s * 1e3)));
  }

 private:
  void add(const char* what, double t_s) {
    log_.push_back(what + ("@" + std::to_string(std::lround(t_s * 1e3))));
  }
  std::vector<std::string>& log_;
};

TEST(DelayAlignedNavigator, HandsInputsOverInMeasurementTimeOrderOnceTheHorizonHasPassed) {
  // GIVEN wheel speeds 60 ms late and a baro 20 ms late, the IMU on time: H = 60 ms
  std::vector<std::string> log;
  InputDelays delays;
  delays.wheels_s = 0.06;
  delays.baro_s = 0.02;
  DelayAlignedNavigator n(std::make_unique<RecordingNavigator>(log), delays);
  EXPECT_DOUBLE_EQ(n.horizon_s(), 0.06);
  // WHEN the IMU arrives every 10 ms, wheels every 20 ms and the baro at 50 ms, stamped on arrival
  for (int k = 1; k <= 10; ++k) {
    const double t = 0.01 * k;
    n.update(nav::ImuSample{t, nav::Vec3::Zero(), nav::Vec3::Zero()});
    if (k % 2 == 0) {
      WheelSample w;
      w.t_s = t;
      n.update(w);
    }
    if (k == 5) n.update(BaroSample{t, 95000.0});
  }
  // THEN by arrival 100 ms everything measured up to 40 ms went on, in measurement-time order: the wheel
  // speeds of -40..40 ms (arrived 20..100 ms) each after the IMU sample of its time, the baro measured at
  // 30 ms (arrived at 50 ms) after the IMU sample of 30 ms
  const std::vector<std::string> expected{"wheels@-40", "wheels@-20", "wheels@0", "imu@10", "imu@20",
                                          "wheels@20",  "imu@30",     "baro@30",  "imu@40", "wheels@40"};
  EXPECT_EQ(log, expected);
  EXPECT_EQ(n.queued(), 6U);  // the IMU samples of 50..100 ms
  // AND a solution asked for at 100 ms is the navigator's for 40 ms, 60 ms ahead: 1.2 m further north
  Solution s;
  s.t_s = 1234.5;
  n.fill(0.1, s);
  EXPECT_EQ(log.back(), "fill@40");
  EXPECT_EQ(s.t_s, 1234.5);  // the publisher's time stamp is left as it is
  const double R_N = nav::radii_of_curvature(48.0 * kDegToRad).R_N_m;
  EXPECT_NEAR((s.lat_rad - 48.0 * kDegToRad) * R_N, 1.2, 1e-6);
  EXPECT_NEAR(s.distance_m, 1.2, 1e-12);
  EXPECT_NEAR(s.vn_mps, 20.0, 1e-9);  // the specific force balances gravity: no acceleration
}

TEST(DelayAlignment, OnlyConfiguredLatenciesPutTheNavigatorOnAHorizon) {
  // GIVEN latencies of 0 and of up to 1 s
  InputDelays d;
  EXPECT_EQ(d.horizon_s(), 0.0);
  d.magnetometer_s = 0.25;
  d.imu_s = 0.01;
  EXPECT_EQ(d.horizon_s(), 0.25);
}

TEST(ExtrapolateSolution, FollowsAConstantTurnToSecondOrder) {
  // GIVEN a car at 15 m/s heading north turning right at 0.3 rad/s (radius 50 m), level: specific force
  // centripetal 4.5 m/s^2 to the right and -g up
  const nav::Geodetic p0{48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
  Solution s;
  s.lat_rad = p0.lat_rad;
  s.lon_rad = p0.lon_rad;
  s.h_m = p0.h_m;
  s.vn_mps = 15.0;
  s.speed_mps = 15.0;
  s.rate_z_radps = 0.3;
  const double g = nav::gravity_n(p0).z();
  s.accel_y_mps2 = 15.0 * 0.3;
  s.accel_z_mps2 = -g;
  // WHEN it is moved 100 ms ahead
  const double dt = 0.1;
  extrapolate_solution(s, dt);
  // THEN heading, velocity and position follow the circle: heading 0.03 rad, velocity rotated by it (to
  // first order: east 0.45 m/s), position r sin 0.03 north and r (1 - cos 0.03) = 2.25 cm east, to second
  // order in dt (the third-order term v w^2 dt^3 / 6 = 0.22 mm is beyond an extrapolation's model)
  EXPECT_NEAR(s.heading_rad, 0.03, 1e-12);
  EXPECT_NEAR(s.ve_mps, 15.0 * std::sin(0.03), 1e-3);
  EXPECT_NEAR(s.vn_mps, 15.0, 1e-2);
  const nav::Vec3 ned = nav::ned_from_geodetic({s.lat_rad, s.lon_rad, s.h_m}, p0);
  EXPECT_NEAR(ned.x(), 50.0 * std::sin(0.03), 3e-4);
  EXPECT_NEAR(ned.y(), 50.0 * (1.0 - std::cos(0.03)), 1e-4);
  EXPECT_NEAR(ned.z(), 0.0, 1e-6);
  EXPECT_NEAR(s.distance_m, 1.5, 1e-12);
}

}  // namespace
}  // namespace navgw::gw
