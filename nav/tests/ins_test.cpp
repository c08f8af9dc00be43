#include "navgw/nav/ins.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/rotation.hpp"
#include "trajectories.hpp"

namespace navgw::nav {
namespace {

constexpr double kDeg = kDegToRad;

static_assert(StrapdownMechanization<PrecisionNedIns>);
static_assert(StrapdownMechanization<FirstOrderEciIns>);

struct Errors {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double attitude_rad = 0.0;
};

Errors errors(const NavState& estimate, const NavState& truth) {
  return {ned_from_geodetic(estimate.pos, truth.pos).norm(), (estimate.v_eb_n_mps - truth.v_eb_n_mps).norm(),
          rotvec_from_dcm(estimate.C_b_n.transpose() * truth.C_b_n).norm()};
}

// Runs a mechanization on a closed-form trajectory with constant ideal IMU output, at a fixed rate.
template <class M, class Trajectory>
Errors run_closed_form(const Trajectory& truth, double dt_s, double duration_s) {
  M ins(truth.at(0.0));
  const auto steps = static_cast<long>(std::llround(duration_s / dt_s));
  for (long i = 1; i <= steps; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    const double t_prev = static_cast<double>(i - 1) * dt_s;
    EXPECT_EQ(ins.step(to_increment(truth.imu(t), t_prev)), StepStatus::kOk);
  }
  return errors(ins.state(), truth.at(duration_s));
}

TEST(PrecisionNedIns, StationaryOneHourAt45Degrees) {
  // GIVEN a body at rest at 45 deg latitude with ideal sensors at 100 Hz WHEN navigating for an hour
  // THEN position stays within 0.1 m and velocity within 1 mm/s (issue 4, scope 7).
  const test::Stationary truth{{45 * kDeg, 10 * kDeg, 100.0},
                               dcm_from_euler({2 * kDeg, -1 * kDeg, 30 * kDeg})};
  const Errors e = run_closed_form<PrecisionNedIns>(truth, 0.01, 3600.0);
  std::printf("precision, 1 h stationary: %.3e m, %.3e m/s, %.3e rad\n", e.position_m, e.velocity_mps,
              e.attitude_rad);
  EXPECT_LT(e.position_m, 0.1);
  EXPECT_LT(e.velocity_mps, 1e-3);
  EXPECT_LT(e.attitude_rad, 1e-9);
}

TEST(FirstOrderEciIns, StationaryOneHourAt45Degrees) {
  // The first-order ECI mechanization takes gravitation at the start of each interval; as the ECI
  // position turns with the Earth this leaves a velocity error of ~1/2 |d gamma/dt| dt per step, growing
  // at ~2e-6 m/s^2 and bounded by the Schuler oscillation.
  const test::Stationary truth{{45 * kDeg, 10 * kDeg, 100.0},
                               dcm_from_euler({2 * kDeg, -1 * kDeg, 30 * kDeg})};
  const Errors e = run_closed_form<FirstOrderEciIns>(truth, 0.01, 3600.0);
  std::printf("first-order ECI, 1 h stationary: %.3e m, %.3e m/s, %.3e rad\n", e.position_m, e.velocity_mps,
              e.attitude_rad);
  EXPECT_LT(e.position_m, 20.0);
  EXPECT_LT(e.velocity_mps, 0.05);
  EXPECT_LT(e.attitude_rad, 1e-6);
}

TEST(PrecisionNedIns, StationaryWithVariableIntervals) {
  // GIVEN intervals drawn uniformly from 1..10 ms (1 kHz..100 Hz) THEN the result is as good as at a fixed
  // rate.
  const unsigned seed = 4242;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> interval(0.001, 0.01);
  const test::Stationary truth{{45 * kDeg, 10 * kDeg, 100.0}, dcm_from_euler({0.0, 0.0, -2.0})};
  PrecisionNedIns ins(truth.at(0.0));
  double t = 0.0;
  while (t < 600.0) {
    const double t_next = t + interval(rng);
    ASSERT_EQ(ins.step(to_increment(truth.imu(t_next), t)), StepStatus::kOk);
    t = t_next;
  }
  const Errors e = errors(ins.state(), truth.at(t));
  EXPECT_LT(e.position_m, 1e-3);
  EXPECT_LT(e.velocity_mps, 1e-5);
}

TEST(PrecisionNedIns, ConstantVelocityEastAlongAParallel) {
  // GIVEN 30 m/s due east at 51 deg with the closed-form IMU of the inertial circular motion WHEN
  // navigating 10 minutes at 100 Hz and at 1 kHz THEN both stay within 1 mm of the closed-form truth.
  const test::EastAlongParallel truth{{51 * kDeg, -1 * kDeg, 50.0}, 30.0};
  for (const double dt : {0.01, 0.001}) {
    const Errors e = run_closed_form<PrecisionNedIns>(truth, dt, 600.0);
    std::printf("precision, east 30 m/s 600 s, dt %.3f: %.3e m, %.3e m/s\n", dt, e.position_m,
                e.velocity_mps);
    EXPECT_LT(e.position_m, 1e-3);
    EXPECT_LT(e.velocity_mps, 1e-5);
    EXPECT_LT(e.attitude_rad, 1e-9);
  }
  const Errors eci = run_closed_form<FirstOrderEciIns>(truth, 0.01, 600.0);
  std::printf("first-order ECI, east 30 m/s 600 s: %.3e m, %.3e m/s\n", eci.position_m, eci.velocity_mps);
  EXPECT_LT(eci.position_m, 5.0);
}

template <class M>
Errors run_circle(const test::TangentPlaneCircle& circle, double dt_s, int steps) {
  std::vector<NavState> truth;
  for (int i = 0; i <= steps; ++i)
    truth.push_back(circle.at(i * dt_s));
  const std::vector<ImuIncrement> imu = ideal_imu(truth);
  M ins(truth.front());
  for (const ImuIncrement& inc : imu)
    EXPECT_EQ(ins.step(inc), StepStatus::kOk);
  return errors(ins.state(), truth.back());
}

TEST(PrecisionNedIns, ConstantTurn) {
  // GIVEN three laps of a 50 m radius turn at 10 m/s (ideal IMU from the exact trajectory) THEN the
  // precision mechanization reproduces the truth to well below a millimetre; the first-order ECI one
  // drifts (its attitude matrix loses orthonormality at 0.2 rad/s).
  const test::TangentPlaneCircle circle{{45 * kDeg, 20 * kDeg, 200.0}, 50.0, 10.0};
  const int steps = static_cast<int>(3 * 2 * kPi * 50.0 / 10.0 / 0.01);
  const Errors e = run_circle<PrecisionNedIns>(circle, 0.01, steps);
  const Errors eci = run_circle<FirstOrderEciIns>(circle, 0.01, steps);
  std::printf("constant turn, 3 laps: precision %.3e m %.3e m/s %.3e rad; first-order ECI %.3e m %.3e m/s\n",
              e.position_m, e.velocity_mps, e.attitude_rad, eci.position_m, eci.velocity_mps);
  EXPECT_LT(e.position_m, 1e-4);
  EXPECT_LT(e.velocity_mps, 1e-6);
  EXPECT_LT(e.attitude_rad, 1e-10);
  EXPECT_GT(eci.position_m, 100 * e.position_m);
}

// Classical coning in inertial space (cone half-angle beta, frequency Omega) of a body at rest on the
// Earth: C_b_i(t) = R_x(Omega t) R_y(beta) R_x(-Omega t), whose body rate is
// omega_ib_b = Omega [cos(beta) - 1, -sin(beta) sin(Omega t), sin(beta) cos(Omega t)]. The attitude
// increments are integrated in closed form, the velocity increments by 8-point Gauss-Legendre quadrature.
struct Coning {
  Geodetic pos{45 * kDeg, 0.0, 0.0};
  double beta_rad = 5 * kDeg;
  double omega_radps = 2 * kPi * 2.0;

  [[nodiscard]] Mat3 C_b_i(double t) const {
    const Mat3 Rx = Eigen::AngleAxisd(omega_radps * t, Vec3::UnitX()).toRotationMatrix();
    return Rx * Eigen::AngleAxisd(beta_rad, Vec3::UnitY()).toRotationMatrix() * Rx.transpose();
  }
  [[nodiscard]] Mat3 C_b_n(double t) const { return C_e_n(pos.lat_rad, pos.lon_rad) * C_i_e(t) * C_b_i(t); }
  [[nodiscard]] NavState at(double t) const {
    NavState s;
    s.t_s = t;
    s.pos = pos;
    s.C_b_n = C_b_n(t);
    return s;
  }
  [[nodiscard]] ImuIncrement increment(double t0, double t1) const {
    const double sb = std::sin(beta_rad), w = omega_radps;
    ImuIncrement inc;
    inc.t_s = t1;
    inc.dt_s = t1 - t0;
    inc.dtheta_ib_b_rad =
        Vec3(w * (std::cos(beta_rad) - 1.0) * (t1 - t0), sb * (std::cos(w * t1) - std::cos(w * t0)),
             sb * (std::sin(w * t1) - std::sin(w * t0)));
    static constexpr std::array<double, 4> x{0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                             0.9602898564975363};
    static constexpr std::array<double, 4> wt{0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                              0.1012285362903763};
    const Vec3 minus_g = -gravity_n(pos);
    const double mid = 0.5 * (t0 + t1), half = 0.5 * (t1 - t0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      for (const double sign : {-1.0, 1.0}) {
        inc.dv_ib_b_mps += wt[i] * half * (C_b_n(mid + sign * half * x[i]).transpose() * minus_g);
      }
    }
    return inc;
  }
};

double coning_attitude_error(const Coning& coning, double dt_s, double duration_s, bool alternate_intervals) {
  PrecisionNedIns ins(coning.at(0.0));
  double t = 0.0;
  for (long i = 0; t < duration_s - 1e-9; ++i) {
    // Alternating intervals of 2/3 and 4/3 dt keep the mean rate but exercise the unequal-interval weight.
    const double h = alternate_intervals ? dt_s * (i % 2 == 0 ? 2.0 / 3.0 : 4.0 / 3.0) : dt_s;
    EXPECT_EQ(ins.step(coning.increment(t, t + h)), StepStatus::kOk);
    t += h;
  }
  return rotvec_from_dcm(ins.state().C_b_n.transpose() * coning.C_b_n(t)).norm();
}

TEST(PrecisionNedIns, ConingErrorShrinksWithTheFourthPowerOfTheInterval) {
  // GIVEN classical coning (5 deg half-angle at 2 Hz) for 60 s WHEN the interval is halved THEN the
  // attitude drift of the two-sample algorithm falls by ~2^4 = 16 (uncorrected integration would fall by
  // only 4) and matches the drift rate Omega sin^2(beta) (Omega h)^4 / 60: per interval the exact coning
  // term is 1/2 sin^2(beta) (x - sin x), x = Omega h, and the two-sample term
  // (dtheta_prev x dtheta)/12 = 4 sin^2(beta) sin^2(x/2) sin(x) / 12; their series differ by
  // sin^2(beta) x^5 / 60 (the classical Omega beta^2 (2 Omega h)^4 / 960 for the update interval 2h).
  const Coning coning;
  const double duration = 60.0;
  const double e1 = coning_attitude_error(coning, 0.01, duration, false);
  const double e2 = coning_attitude_error(coning, 0.005, duration, false);
  const double w = coning.omega_radps, b = coning.beta_rad;
  const double predicted = w * std::pow(std::sin(b), 2) * std::pow(w * 0.01, 4) / 60.0 * duration;
  std::printf("coning: error %.3e rad at 10 ms, %.3e rad at 5 ms (ratio %.2f); predicted %.3e rad\n", e1, e2,
              e1 / e2, predicted);
  EXPECT_GT(e1 / e2, 14.0);
  EXPECT_LT(e1 / e2, 18.0);
  EXPECT_NEAR(e1 / predicted, 1.0, 0.15);
  // Unequal intervals keep the fourth order.
  const double a1 = coning_attitude_error(coning, 0.01, duration, true);
  const double a2 = coning_attitude_error(coning, 0.005, duration, true);
  std::printf("coning, alternating intervals: %.3e rad, %.3e rad (ratio %.2f)\n", a1, a2, a1 / a2);
  EXPECT_GT(a1 / a2, 14.0);
  EXPECT_LT(a1, 3.0 * e1);
}

TEST(PrecisionNedIns, RejectsBadIncrementsAndKeepsItsState) {
  const test::Stationary truth{{45 * kDeg, 0.0, 0.0}};
  for (const double dt :
       {0.0, -0.01, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    PrecisionNedIns precise(truth.at(0.0));
    FirstOrderEciIns first(truth.at(0.0));
    const ImuIncrement bad{1.0, dt, Vec3::Zero(), Vec3::Zero()};
    EXPECT_EQ(precise.step(bad), StepStatus::kBadInterval);
    EXPECT_EQ(first.step(bad), StepStatus::kBadInterval);
    EXPECT_EQ(precise.state().t_s, 0.0);
    EXPECT_EQ(first.state().t_s, 0.0);
  }
  PrecisionNedIns ins(truth.at(0.0));
  ImuIncrement nan_rate = to_increment(truth.imu(0.01), 0.0);
  nan_rate.dv_ib_b_mps.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ins.step(nan_rate), StepStatus::kBadIncrement);
  EXPECT_EQ(ins.state().t_s, 0.0);
  EXPECT_TRUE(ins.state().v_eb_n_mps.allFinite());
  EXPECT_EQ(describe(StepStatus::kBadInterval), "IMU interval is not a positive finite number of seconds");
  EXPECT_EQ(describe(StepStatus::kOk), "ok");
}

TEST(FirstOrderEciIns, ConvertsItsInitialStateBackExactly) {
  NavState s;
  s.t_s = 12.5;
  s.pos = {-20 * kDeg, 130 * kDeg, 1500.0};
  s.v_eb_n_mps = Vec3(3.0, -40.0, 0.5);
  s.C_b_n = dcm_from_euler({0.2, 0.1, -2.5});
  const FirstOrderEciIns ins(s);
  const NavState back = ins.state();
  EXPECT_EQ(back.t_s, s.t_s);
  const Errors e = errors(back, s);
  EXPECT_LT(e.position_m, 1e-8);
  EXPECT_LT(e.velocity_mps, 1e-12);
  EXPECT_LT(e.attitude_rad, 1e-15);
  // ECI velocity includes the Earth's rotation at the initial position.
  EXPECT_NEAR((ins.v_ib_i_mps() - C_e_n(s.pos.lat_rad, s.pos.lon_rad).transpose() * s.v_eb_n_mps).norm(),
              wgs84::kEarthRate_radps * std::hypot(ins.r_ib_i_m().x(), ins.r_ib_i_m().y()), 1e-9);
}

}  // namespace
}  // namespace navgw::nav
