#include "navgw/tools/ins_offline.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/input_error.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

// The InputError message of `f()`, or "" if it did not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<nav::ImuSample> read_all(const std::string& text, double t0 = 0.0) {
  std::istringstream in(text);
  ImuCsvReader reader(in, "IMU.csv", t0);
  std::vector<nav::ImuSample> samples;
  nav::ImuSample s;
  while (reader.next(s))
    samples.push_back(s);
  return samples;
}

TEST(InsCli, MechanizationNames) {
  EXPECT_EQ(parse_mechanization("ned"), InsMechanization::kPrecisionNed);
  EXPECT_EQ(parse_mechanization("eci-first-order"), InsMechanization::kFirstOrderEci);
  EXPECT_EQ(parse_mechanization("NED"), std::nullopt);
  EXPECT_EQ(mechanization_name(InsMechanization::kFirstOrderEci), "eci-first-order");
  EXPECT_EQ(mechanization_name(InsMechanization::kPrecisionNed), "ned");
}

TEST(InsCli, ParsesTheInitialState) {
  const nav::NavState s = parse_ins_init("12.5,51.0,-0.5,10,1,2,-3,0,+5,90");
  EXPECT_EQ(s.t_s, 12.5);
  EXPECT_DOUBLE_EQ(s.pos.lat_rad, 51.0 * kDegToRad);
  EXPECT_DOUBLE_EQ(s.pos.lon_rad, -0.5 * kDegToRad);
  EXPECT_EQ(s.pos.h_m, 10.0);
  EXPECT_EQ(s.v_eb_n_mps, nav::Vec3(1, 2, -3));
  const nav::Euler e = nav::euler_from_dcm(s.C_b_n);
  EXPECT_NEAR(e.pitch_rad, 5 * kDegToRad, 1e-15);
  EXPECT_NEAR(e.yaw_rad, 90 * kDegToRad, 1e-15);
  EXPECT_EQ(parse_ins_init(" 0 , 0, 0, 0, 0, 0, 0, 0, 0, 0 ").t_s, 0.0);
}

TEST(InsCli, RejectsABadInitialState) {
  EXPECT_NE(error_of([] { (void)parse_ins_init("0,51,0,10,0,0,0,0,0"); }).find("got 9 fields"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_ins_init("0,51,0,10,0,0,0,0,0,0,0"); }).find("got 11"),
            std::string::npos);
  EXPECT_EQ(error_of([] { (void)parse_ins_init("0,51,x,10,0,0,0,0,0,0"); }),
            "--init: field 3 (LON_DEG): 'x' is not a finite number");
  EXPECT_NE(error_of([] { (void)parse_ins_init("0,51,0,nan,0,0,0,0,0,0"); }).find("field 4 (H_M)"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)parse_ins_init("0,91,0,0,0,0,0,0,0,0");
            }).find("LAT_DEG): 91 is outside [-90, 90]"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_ins_init("0,0,0,0,0,0,0,0,95,0"); }).find("PITCH_DEG"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_ins_init("0,0,0,0,0,0,0,0,0,"); }).find("field 10 (YAW_DEG): ''"),
            std::string::npos);
}

TEST(InsCli, ReadsImuCsvInAnyColumnOrder) {
  // GIVEN reordered columns, an extra column, spaces, CRLF line ends and a blank line THEN every sample is
  // read.
  const std::vector<nav::ImuSample> s = read_all(
      "fz,t,temp_c,wx,wy,wz,fx,fy\r\n-9.8, 0.01, 25, 0.1,0.2,0.3, 1,2\r\n\r\n-9.7,0.02,25,-1e-3,0,0,0,0\n");
  ASSERT_EQ(s.size(), 2U);
  EXPECT_EQ(s[0].t_s, 0.01);
  EXPECT_EQ(s[0].omega_ib_b_radps, nav::Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s[0].f_ib_b_mps2, nav::Vec3(1, 2, -9.8));
  EXPECT_EQ(s[1].t_s, 0.02);
  EXPECT_EQ(s[1].omega_ib_b_radps.x(), -1e-3);
  EXPECT_TRUE(read_all("t,wx,wy,wz,fx,fy,fz\n").empty());
}

TEST(InsCli, RejectsBadImuCsvWithTheLineNumber) {
  const auto error = [](const std::string& text, double t0 = 0.0) {
    return error_of([&] { (void)read_all(text, t0); });
  };
  EXPECT_EQ(error(""), "IMU.csv:0: empty file: expected the header t,wx,wy,wz,fx,fy,fz");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fz\n0.01,0,0,0,0,0\n"),
            "IMU.csv:1: header lacks column 'fy' (expected t,wx,wy,wz,fx,fy,fz)");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz,wx\n"), "IMU.csv:1: column 'wx' appears twice in the header");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz\n0.01,0,0,0,0,0,0\n0.02,0,0,0,0,0\n"),
            "IMU.csv:3: expected 7 fields as in the header, got 6");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz\n0.01,0,0,0,0,0,0\n0.02,0,NaN,0,0,0,0\n"),
            "IMU.csv:3: field 3 (wy): 'NaN' is not a finite number");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz\n0.01,0,0,0,0,0,0\n0.02,0,0,0,0,1e999,0\n"),
            "IMU.csv:3: field 6 (fy): '1e999' is not a finite number");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz\n0.01,0,0,0,0,0,0\n\n0.01,0,0,0,0,0,0\n"),
            "IMU.csv:4: time 0.01 is not after the previous sample's (0.01)");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz\n5,0,0,0,0,0,0\n", 5.0),
            "IMU.csv:2: time 5 is not after the --init time (5)");
  EXPECT_EQ(error("t,wx,wy,wz,fx,fy,fz\n0.01,0,0,0,0,0,0\n0.02,0,0,0,0,0,0x1\n"),
            "IMU.csv:3: field 7 (fz): '0x1' is not a finite number");
}

std::string number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  EXPECT_EQ(ec, std::errc());
  return std::string(buf, end);
}

std::string imu_row(const nav::ImuSample& s) {
  return number(s.t_s) + "," + number(s.omega_ib_b_radps.x()) + "," + number(s.omega_ib_b_radps.y()) + "," +
         number(s.omega_ib_b_radps.z()) + "," + number(s.f_ib_b_mps2.x()) + "," + number(s.f_ib_b_mps2.y()) +
         "," + number(s.f_ib_b_mps2.z()) + "\n";
}

TEST(InsCli, RunsTheMechanizationAndWritesOneRowPerSample) {
  // GIVEN 10 s of a closed-form stationary IMU at 45 deg WHEN run through either mechanization THEN NAV.csv
  // has the header and one row per sample, and the position stays put.
  const nav::Geodetic pos{45 * kDegToRad, 10 * kDegToRad, 100.0};
  std::string imu = "t,wx,wy,wz,fx,fy,fz\n";
  for (int i = 1; i <= 1000; ++i) {
    imu += imu_row({100.0 + i * 0.01, nav::omega_ie_n(pos.lat_rad), -nav::gravity_n(pos)});
  }
  for (const InsMechanization m : {InsMechanization::kPrecisionNed, InsMechanization::kFirstOrderEci}) {
    std::istringstream in(imu);
    std::ostringstream out;
    const InsRunSummary summary =
        run_offline_ins(in, "IMU.csv", parse_ins_init("100,45,10,100,0,0,0,0,0,0"), m, out);
    EXPECT_EQ(summary.samples, 1000U);
    EXPECT_NEAR(summary.final_state.t_s, 110.0, 1e-9);
    // (The first-order ECI one drifts by ~1e-4 m in 10 s from its start-of-interval gravitation.)
    EXPECT_LT(nav::ned_from_geodetic(summary.final_state.pos, pos).norm(), 1e-3) << mechanization_name(m);
    std::istringstream nav_csv(out.str());
    const TrajectoryLoad load = read_trajectory_csv(nav_csv);
    ASSERT_TRUE(load.ok()) << load.error->to_string("NAV.csv");
    ASSERT_EQ(load.points.size(), 1000U);
    EXPECT_EQ(out.str().substr(0, out.str().find('\n')),
              "t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg");
    EXPECT_NEAR(load.points.front().t_s, 100.01, 1e-12);
    EXPECT_NEAR(load.points.back().lat_rad, pos.lat_rad, 1e-11);
  }
}

// The time rule (nav/sample_interval.hpp) and the IMU's range: a 100 Hz stationary IMU whose next sample
// comes an hour later, or carries 1e308, ends the run with the line named and writes no NaN row.
TEST(InsCli, ATimeGapOrAnImpossibleSampleEndsTheRunWithTheLine) {
  const nav::Geodetic pos{45 * kDegToRad, 10 * kDegToRad, 100.0};
  std::string imu = "t,wx,wy,wz,fx,fy,fz\n";
  for (int i = 1; i <= 100; ++i)
    imu += imu_row({100.0 + i * 0.01, nav::omega_ie_n(pos.lat_rad), -nav::gravity_n(pos)});
  const auto run = [&](const std::string& last_row, std::string& rows) {
    std::istringstream in(imu + last_row);
    std::ostringstream out;
    const std::string error = error_of([&] {
      (void)run_offline_ins(in, "IMU.csv", parse_ins_init("100,45,10,100,0,0,0,0,0,0"),
                            InsMechanization::kPrecisionNed, out);
    });
    rows = out.str();
    return error;
  };
  std::string rows;
  for (const double gap_s : {0.5, 30.0, 3600.0, 86400.0}) {
    const std::string error =
        run(imu_row({101.0 + gap_s, nav::omega_ie_n(pos.lat_rad), -nav::gravity_n(pos)}), rows);
    EXPECT_EQ(error.rfind("IMU.csv:102: a time gap of ", 0), 0U) << error;
    EXPECT_NE(error.find("cannot bridge it"), std::string::npos) << error;
    EXPECT_EQ(rows.find("nan"), std::string::npos);
  }
  EXPECT_EQ(run("101.01,1e308,0,0,0,0,-9.8\n", rows),
            "IMU.csv:102: a rate above 1000 rad/s or a specific force above 10000 m/s^2 is outside any IMU's "
            "range");
  EXPECT_EQ(rows.find("nan"), std::string::npos);
  // A sample one cycle on is integrated as before.
  EXPECT_EQ(run(imu_row({101.01, nav::omega_ie_n(pos.lat_rad), -nav::gravity_n(pos)}), rows), "");
}

// ---------------------------------------------------------------------------------------------------------
// End to end: the real `navgw` binary on the ideal IMU of Groves profile 1 (car, two 90 deg turns).

int run_binary(const std::string& args, const std::string& stderr_path) {
  const std::string command = std::string("'") + NAVGW_BINARY + "' " + args + " 2>'" + stderr_path + "'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nav::NavState to_nav_state(const TrajectoryPoint& p) {
  nav::NavState s;
  s.t_s = p.t_s;
  s.pos = {p.lat_rad, p.lon_rad, p.h_m};
  s.v_eb_n_mps = nav::Vec3(p.vn_mps, p.ve_mps, p.vd_mps);
  s.C_b_n = nav::dcm_from_euler({p.roll_rad, p.pitch_rad, p.yaw_rad});
  return s;
}

TEST(InsCliEndToEnd, ReproducesGrovesProfile1WithBothMechanizations) {
  const TrajectoryLoad profile =
      load_trajectory_csv(std::string(NAVGW_TESTDATA) + "/groves_profiles/Profile_1.csv");
  ASSERT_TRUE(profile.ok()) << profile.error->to_string("Profile_1.csv");
  std::vector<nav::NavState> truth;
  for (const TrajectoryPoint& p : profile.points)
    truth.push_back(to_nav_state(p));
  const std::string dir = std::string(NAVGW_TEST_OUTPUT_DIR) + "/ins_e2e";
  std::filesystem::create_directories(dir);
  {
    std::ofstream imu(dir + "/imu.csv");
    imu << "t,wx,wy,wz,fx,fy,fz\n";
    for (const nav::ImuIncrement& inc : nav::ideal_imu(truth))
      imu << imu_row(nav::to_sample(inc));
  }
  const TrajectoryPoint& p0 = profile.points.front();
  const std::string init = number(p0.t_s) + "," + number(p0.lat_rad / kDegToRad) + "," +
                           number(p0.lon_rad / kDegToRad) + "," + number(p0.h_m) + "," + number(p0.vn_mps) +
                           "," + number(p0.ve_mps) + "," + number(p0.vd_mps) + "," +
                           number(p0.roll_rad / kDegToRad) + "," + number(p0.pitch_rad / kDegToRad) + "," +
                           number(p0.yaw_rad / kDegToRad);
  // Precision NED (default) within 1 cm of the truth after 60 s; first-order ECI within 0.4 m.
  for (const auto& [flag, bound_m] :
       {std::pair<std::string, double>{"", 0.01}, {" --mechanization eci-first-order", 0.4}}) {
    const std::string out = dir + "/nav.csv";
    ASSERT_EQ(run_binary("ins --imu '" + dir + "/imu.csv' --init " + init + " --out '" + out + "'" + flag,
                         dir + "/stderr.txt"),
              0)
        << read_file(dir + "/stderr.txt");
    const TrajectoryLoad nav_out = load_trajectory_csv(out);
    ASSERT_TRUE(nav_out.ok()) << nav_out.error->to_string(out);
    ASSERT_EQ(nav_out.points.size(), truth.size() - 1);
    const nav::NavState last = to_nav_state(nav_out.points.back());
    EXPECT_EQ(last.t_s, truth.back().t_s);
    EXPECT_LT(nav::ned_from_geodetic(last.pos, truth.back().pos).norm(), bound_m) << flag;
    EXPECT_LT((last.v_eb_n_mps - truth.back().v_eb_n_mps).norm(), 10 * bound_m) << flag;
  }
}

TEST(InsCliEndToEnd, BadInputFailsWithTheLineNumberAndLeavesNoOutput) {
  const std::string dir = std::string(NAVGW_TEST_OUTPUT_DIR) + "/ins_e2e_bad";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/imu.csv") << "t,wx,wy,wz,fx,fy,fz\n0.01,0,0,0,0,0,-9.8\n0.02,0,0,nan,0,0,-9.8\n";
  const std::string out = dir + "/nav.csv";
  EXPECT_EQ(run_binary("ins --imu '" + dir + "/imu.csv' --init 0,51,0,10,0,0,0,0,0,0 --out '" + out + "'",
                       dir + "/stderr.txt"),
            1);
  EXPECT_NE(read_file(dir + "/stderr.txt").find("imu.csv:3: field 4 (wz): 'nan' is not a finite number"),
            std::string::npos)
      << read_file(dir + "/stderr.txt");
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_NE(
      run_binary("ins --imu '" + dir + "/imu.csv' --init 0,51,0 --out '" + out + "'", dir + "/stderr.txt"),
      0);
  EXPECT_NE(read_file(dir + "/stderr.txt").find("--init: expected 10"), std::string::npos);
  EXPECT_NE(run_binary("ins --imu '" + dir + "/missing.csv' --init 0,51,0,10,0,0,0,0,0,0 --out '" + out + "'",
                       dir + "/stderr.txt"),
            0);
  EXPECT_NE(read_file(dir + "/stderr.txt").find("missing.csv: cannot open: No such file or directory"),
            std::string::npos);
}

}  // namespace
}  // namespace navgw::gw
