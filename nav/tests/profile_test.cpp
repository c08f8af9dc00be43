// Every Groves motion profile -> ideal IMU from the kinematics -> both mechanizations reproduce the
// profile. The final errors are asserted and written, as a Markdown table, to the test output directory
// (docs/accuracy.md records them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "groves_profile.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

struct FinalErrors {
  double position_m = 0.0;
  double max_position_m = 0.0;
  double velocity_mps = 0.0;
  double attitude_rad = 0.0;
};

template <class M>
FinalErrors run(const std::vector<NavState>& truth, const std::vector<ImuIncrement>& imu) {
  M ins(truth.front());
  FinalErrors e;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ(ins.step(imu[i]), StepStatus::kOk);
    e.max_position_m =
        std::max(e.max_position_m, ned_from_geodetic(ins.state().pos, truth[i + 1].pos).norm());
  }
  const NavState s = ins.state();
  e.position_m = ned_from_geodetic(s.pos, truth.back().pos).norm();
  e.velocity_mps = (s.v_eb_n_mps - truth.back().v_eb_n_mps).norm();
  e.attitude_rad = rotvec_from_dcm(s.C_b_n.transpose() * truth.back().C_b_n).norm();
  return e;
}

// How well the truth's own positions agree with its velocities: the truth position integrated from the
// truth velocities (midpoint curvilinear rates, Groves eq. 2.111) against the tabulated position. No
// mechanization can beat this, since the IMU only determines the velocity.
double truth_inconsistency_m(const std::vector<NavState>& truth) {
  Geodetic p = truth.front().pos;
  double worst = 0.0;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const double dt = truth[i].t_s - truth[i - 1].t_s;
    const Geodetic mid{0.5 * (truth[i].pos.lat_rad + truth[i - 1].pos.lat_rad),
                       0.5 * (truth[i].pos.lon_rad + truth[i - 1].pos.lon_rad),
                       0.5 * (truth[i].pos.h_m + truth[i - 1].pos.h_m)};
    const Vec3 rate = geodetic_rate(mid, 0.5 * (truth[i].v_eb_n_mps + truth[i - 1].v_eb_n_mps));
    p = {p.lat_rad + rate.x() * dt, p.lon_rad + rate.y() * dt, p.h_m + rate.z() * dt};
    worst = std::max(worst, ned_from_geodetic(p, truth[i].pos).norm());
  }
  return worst;
}

struct ProfileCase {
  int index;
  const char* motion;
  double precision_bound_m;  // final position error bound of the precision mechanization
  double eci_bound_m;        // regression bound of the first-order ECI mechanization
};

TEST(GrovesProfiles, BothMechanizationsReproduceEveryProfile) {
  // Bounds: the precision mechanization within 1 cm (the car profiles 1 and 2 are the criterion),
  // except the boat profile whose tabulated heights disagree with its down velocity by ~6 cm at the start
  // (see truth_inconsistency_m). The first-order ECI bounds are ~1.5 x the recorded errors: they only
  // catch regressions of a method whose error is dominated by the growth of its non-orthonormal attitude
  // matrix (det C_b_i reaches 1.10 over the boat profile).
  const std::vector<ProfileCase> cases{{0, "stationary", 0.01, 0.01},
                                       {1, "car, two 90 deg turns", 0.01, 0.4},
                                       {2, "car, to 30 m/s", 0.01, 10.0},
                                       {3, "aircraft", 0.01, 6.0e3},
                                       {4, "boat", 0.08, 1.1e4}};
  std::string table =
      "| profile | motion | duration s | truth pos/vel consistency m | precision NED: pos m / vel m/s / att "
      "rad | "
      "first-order ECI: pos m / vel m/s / att rad |\n|---|---|---|---|---|---|\n";
  for (const ProfileCase& c : cases) {
    const std::vector<NavState> truth = test::read_groves_profile(test::groves_profile_path(c.index));
    ASSERT_GT(truth.size(), 1000U);
    const std::vector<ImuIncrement> imu = ideal_imu(truth);
    const FinalErrors p = run<PrecisionNedIns>(truth, imu);
    const FinalErrors f = run<FirstOrderEciIns>(truth, imu);
    const double consistency = truth_inconsistency_m(truth);
    char row[512];
    std::snprintf(row, sizeof row, "| %d | %s | %.0f | %.1e | %.1e / %.1e / %.1e | %.3g / %.3g / %.1e |\n",
                  c.index, c.motion, truth.back().t_s - truth.front().t_s, consistency, p.position_m,
                  p.velocity_mps, p.attitude_rad, f.position_m, f.velocity_mps, f.attitude_rad);
    table += row;
    EXPECT_LT(p.position_m, c.precision_bound_m) << "profile " << c.index;
    EXPECT_LT(p.max_position_m, std::max(c.precision_bound_m, 2.0 * consistency)) << "profile " << c.index;
    EXPECT_LT(p.velocity_mps, 1e-4) << "profile " << c.index;
    EXPECT_LT(p.attitude_rad, 1e-9) << "profile " << c.index;
    EXPECT_LT(f.position_m, c.eci_bound_m) << "profile " << c.index;
    // The precision mechanization is far better wherever the body moves.
    if (c.index > 0) {
      EXPECT_LT(100.0 * p.position_m, f.position_m) << "profile " << c.index;
    }
  }
  std::printf("%s", table.c_str());
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  std::ofstream(std::string(NAVGW_TEST_OUTPUT_DIR) + "/ins_profile_accuracy.md") << table;
}

TEST(GrovesProfiles, ReaderRejectsMalformedRows) {
  const std::string dir = NAVGW_TEST_OUTPUT_DIR;
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/bad_profile.csv";
  std::ofstream(path) << "0,51,0,10,0,0,0,0,0,0\n0.01,51,0,10,0,0,0,0,0\n";
  try {
    (void)test::read_groves_profile(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navgw::nav
