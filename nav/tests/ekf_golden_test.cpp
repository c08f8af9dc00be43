// Golden state trajectory: one fixed, deterministic simulated drive through the EKF (ekf_drive.hpp),
// sampled at 1 Hz, compared with the committed nav/tests/golden/ekf_drive.csv. Any change of the filter's
// numeric behaviour (models, tuning, gating, the simulator, the harness) shows up here, so it changes only
// on purpose.
//
// Regenerating after an intended change: run the test with NAVGW_UPDATE_GOLDEN=1, e.g.
//   NAVGW_UPDATE_GOLDEN=1 ./nav/nav_tests --gtest_filter='EkfGolden.*'
// from the build tree; it rewrites the file in the source tree (NAVGW_SOURCE_DIR) and passes. Review the
// diff and commit it with the change. On a mismatch the test prints the first differing row and column and
// writes the new trajectory to NAVGW_TEST_OUTPUT_DIR/ekf_drive.csv for inspection.
//
// Tolerance: |now - golden| <= 1e-6 * max(|golden|, scale) per column, scale the column's typical size
// (1 m, 1 m/s, 1 deg, 1 deg/h, 1 mg, 1e-3 for the odometer scale); integer columns (flags, counters) must
// match exactly. Why 1e-6: the build is x86-64 SSE2 without FMA contraction or -ffast-math, and the
// simulator draws its own normals (sensor_sim.hpp), so g++ and clang, with or without sanitizers, compute
// the same operations and differ at most in a last bit where Eigen or a compiler orders a sum differently;
// the filter is stable, so such 1e-16 differences stay far below 1e-6 after 16000 steps. Any real change of
// behaviour (one noise value, one random draw, one gate decision) moves the states by 1e-4 or more of their
// scale, as EkfGolden.DetectsAChangedTuning demonstrates. The CSV holds 12 significant digits (rounding
// 5e-13 relative).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ekf_drive.hpp"
#include "navgw/nav/ekf.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

using namespace ekf;
using test::DriveOptions;
using test::DriveSample;

constexpr double kRestS = 40.0;  // the parked start of test_drive()
constexpr double kRelTolerance = 1e-6;
constexpr double kDegPerHour = kDegToRad / 3600.0;
constexpr double kMilliG = 9.80665e-3;

// The fixed scenario: industrial IMU, seed 41, 120 s of driving, GNSS for the first 60 s, baro and
// magnetic heading throughout.
DriveOptions golden_drive() {
  DriveOptions o;
  o.seed = 41;
  o.drive_duration_s = 120.0;
  o.gnss_off_after_s = kRestS + 60.0;
  o.faults.magnetometer = true;
  o.faults.sample_period_s = 1.0;
  return o;
}

enum class Kind : std::uint8_t { kValue, kAngleDeg, kExact };

struct Column {
  std::string name;
  double scale = 1.0;  // typical magnitude: the tolerance is kRelTolerance * max(|golden|, scale)
  Kind kind = Kind::kValue;
};

using Row = std::vector<double>;

std::vector<Column> columns() {
  std::vector<Column> c{{"t_s", 1.0}};
  for (const char* n : {"north_m", "east_m", "down_m"})
    c.push_back({n, 1.0});
  for (const char* n : {"v_north_mps", "v_east_mps", "v_down_mps"})
    c.push_back({n, 1.0});
  for (const char* n : {"roll_deg", "pitch_deg", "yaw_deg"})
    c.push_back({n, 1.0, Kind::kAngleDeg});
  for (const char* n : {"gyro_bias_x_dph", "gyro_bias_y_dph", "gyro_bias_z_dph"})
    c.push_back({n, 1.0});
  for (const char* n : {"accel_bias_x_mg", "accel_bias_y_mg", "accel_bias_z_mg"})
    c.push_back({n, 1.0});
  c.push_back({"odo_scale", 1e-3});
  c.push_back({"mount_pitch_deg", 1.0});
  c.push_back({"mount_yaw_deg", 1.0});
  c.push_back({"baro_bias_m", 1.0});
  // 1-sigma of every error state, in the units above (attitude errors in deg).
  const char* sigma_names[kStateCount] = {
      "sigma_north_m",         "sigma_east_m",        "sigma_down_m",        "sigma_v_north_mps",
      "sigma_v_east_mps",      "sigma_v_down_mps",    "sigma_att_north_deg", "sigma_att_east_deg",
      "sigma_att_down_deg",    "sigma_gyro_x_dph",    "sigma_gyro_y_dph",    "sigma_gyro_z_dph",
      "sigma_accel_x_mg",      "sigma_accel_y_mg",    "sigma_accel_z_mg",    "sigma_odo_scale",
      "sigma_mount_pitch_deg", "sigma_mount_yaw_deg", "sigma_baro_bias_m"};
  for (int i = 0; i < kStateCount; ++i)
    c.push_back({sigma_names[i], i == kOdoScale ? 1e-3 : 1.0});
  c.push_back({"flags", 1.0, Kind::kExact});
  for (std::size_t i = 0; i < kEkfSensorCount; ++i)
    c.push_back({std::string("rejected_") + std::string(ekf_sensor_name(static_cast<EkfSensor>(i))), 1.0,
                 Kind::kExact});
  return c;
}

// The error-state sigmas in the CSV's units.
EkfVector sigma_units() {
  EkfVector u = EkfVector::Ones();
  u.segment<3>(kAtt).setConstant(kRadToDeg);
  u.segment<3>(kGyroBias).setConstant(1.0 / kDegPerHour);
  u.segment<3>(kAccelBias).setConstant(1.0 / kMilliG);
  u(kMountPitch) = u(kMountYaw) = kRadToDeg;
  return u;
}

Row row_of(const DriveSample& s, const Geodetic& start) {
  const EkfState& x = s.state;
  const Vec3 r = curvilinear_ned(x.nav.pos, start);
  const Euler att = euler_from_dcm(x.nav.C_b_n);
  Row row{s.t_s, r.x(), r.y(), r.z()};
  for (int i = 0; i < 3; ++i)
    row.push_back(x.nav.v_eb_n_mps(i));
  for (double a : {att.roll_rad, att.pitch_rad, att.yaw_rad})
    row.push_back(a * kRadToDeg);
  for (int i = 0; i < 3; ++i)
    row.push_back(x.gyro_bias_radps(i) / kDegPerHour);
  for (int i = 0; i < 3; ++i)
    row.push_back(x.accel_bias_mps2(i) / kMilliG);
  row.push_back(x.odo_scale_error);
  row.push_back(x.mount_pitch_rad * kRadToDeg);
  row.push_back(x.mount_yaw_rad * kRadToDeg);
  row.push_back(x.baro_bias_m);
  const EkfVector sigma = s.sigma.cwiseProduct(sigma_units());
  for (int i = 0; i < kStateCount; ++i)
    row.push_back(sigma(i));
  row.push_back(static_cast<double>(s.flags));
  for (const SensorHealth& h : s.health)
    row.push_back(static_cast<double>(h.rejected));
  return row;
}

std::vector<Row> run_golden_scenario(const DriveOptions& o) {
  const test::DriveResult r = test::run_drive(o);
  const Geodetic start = test::test_drive(o.drive_duration_s).start.pos;
  std::vector<Row> rows;
  for (const DriveSample& s : r.faults.samples)
    rows.push_back(row_of(s, start));
  return rows;
}

std::string to_csv(const std::vector<Row>& rows) {
  std::string out =
      "# EKF golden state trajectory (nav/tests/ekf_golden_test.cpp); regenerate with "
      "NAVGW_UPDATE_GOLDEN=1\n";
  const std::vector<Column> cols = columns();
  for (std::size_t j = 0; j < cols.size(); ++j)
    out += (j ? "," : "") + cols[j].name;
  out += '\n';
  char buf[32];
  for (const Row& row : rows) {
    for (std::size_t j = 0; j < row.size(); ++j) {
      std::snprintf(buf, sizeof buf, "%.12g", row[j]);
      out += (j ? "," : "") + std::string(buf);
    }
    out += '\n';
  }
  return out;
}

struct Table {
  std::vector<std::string> header;
  std::vector<Row> rows;
};

std::optional<Table> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  Table t;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    if (t.header.empty()) {
      while (std::getline(ss, cell, ','))
        t.header.push_back(cell);
      continue;
    }
    Row row;
    while (std::getline(ss, cell, ','))
      row.push_back(std::strtod(cell.c_str(), nullptr));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// Empty when `now` matches `golden` within the tolerances, else a description of the first difference.
std::string first_difference(const Table& golden, const std::vector<Row>& now) {
  const std::vector<Column> cols = columns();
  std::vector<std::string> names;
  for (const Column& c : cols)
    names.push_back(c.name);
  if (golden.header != names) return "the columns differ from the golden file's";
  if (golden.rows.size() != now.size()) {
    return "row count " + std::to_string(now.size()) + ", golden " + std::to_string(golden.rows.size());
  }
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (golden.rows[i].size() != cols.size()) return "golden row " + std::to_string(i) + " is malformed";
    for (std::size_t j = 0; j < cols.size(); ++j) {
      const double g = golden.rows[i][j], v = now[i][j];
      double diff = std::abs(v - g);
      if (cols[j].kind == Kind::kAngleDeg) diff = std::abs(wrap_pi((v - g) * kDegToRad)) * kRadToDeg;
      const double tol =
          cols[j].kind == Kind::kExact ? 0.0 : kRelTolerance * std::max(std::abs(g), cols[j].scale);
      if (!(diff <= tol)) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "row %zu (t = %.0f s), column %s: golden %.12g, now %.12g (|diff| %.3g > %.3g)", i,
                      now[i][0], cols[j].name.c_str(), g, v, diff, tol);
        return buf;
      }
    }
  }
  return {};
}

const std::string kGoldenPath = std::string(NAVGW_SOURCE_DIR) + "/nav/tests/golden/ekf_drive.csv";

TEST(EkfGolden, StateTrajectoryMatchesTheCommittedFile) {
  // GIVEN the fixed scenario (seed 41 printed for the record)
  std::printf("seed %llu\n", static_cast<unsigned long long>(golden_drive().seed));
  const std::vector<Row> now = run_golden_scenario(golden_drive());
  ASSERT_GT(now.size(), 100U);  // the filter initialises within the first seconds of the 40 s rest
  const char* update = std::getenv("NAVGW_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::filesystem::create_directories(std::filesystem::path(kGoldenPath).parent_path());
    std::ofstream(kGoldenPath) << to_csv(now);
    std::printf("NAVGW_UPDATE_GOLDEN=1: wrote %zu rows to %s\n", now.size(), kGoldenPath.c_str());
  }
  // WHEN compared with the golden file
  const std::optional<Table> golden = read_csv(kGoldenPath);
  ASSERT_TRUE(golden) << "missing " << kGoldenPath << ": generate it with NAVGW_UPDATE_GOLDEN=1";
  const std::string diff = first_difference(*golden, now);
  // THEN every row and column agrees within the tolerance
  if (!diff.empty()) {
    std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
    const std::string out = std::string(NAVGW_TEST_OUTPUT_DIR) + "/ekf_drive.csv";
    std::ofstream(out) << to_csv(now);
    ADD_FAILURE() << "EKF trajectory differs from " << kGoldenPath << ": " << diff
                  << "\nnew trajectory: " << out
                  << "\nif the change is intended, regenerate with NAVGW_UPDATE_GOLDEN=1";
  }
}

TEST(EkfGolden, DetectsAChangedTuning) {
  // GIVEN the same scenario with the bias process noise inflated 10 % more (a tuning change)
  DriveOptions o = golden_drive();
  o.bias_inflation *= 1.1;
  const std::optional<Table> golden = read_csv(kGoldenPath);
  ASSERT_TRUE(golden) << kGoldenPath;
  // THEN the comparison reports a difference
  const std::string diff = first_difference(*golden, run_golden_scenario(o));
  std::printf("changed tuning: %s\n", diff.c_str());
  EXPECT_FALSE(diff.empty());
}

TEST(EkfGolden, ComparisonHonoursTheTolerancePerColumn) {
  // GIVEN a golden table and copies of it perturbed by 0.5 and 2 times the tolerance in one cell
  const std::optional<Table> golden = read_csv(kGoldenPath);
  ASSERT_TRUE(golden) << kGoldenPath;
  ASSERT_GT(golden->rows.size(), 10U);
  const std::size_t row = 10, col = 2;  // east_m, scale 1 m
  const double g = golden->rows[row][col];
  const double tol = kRelTolerance * std::max(std::abs(g), 1.0);
  std::vector<Row> inside = golden->rows, outside = golden->rows, flipped = golden->rows;
  inside[row][col] += 0.5 * tol;
  outside[row][col] += 2.0 * tol;
  flipped[row][columns().size() - 1] += 1.0;  // one more rejection: integers are exact
  // THEN only the perturbations beyond the tolerance are reported, with their row and column
  EXPECT_EQ(first_difference(*golden, golden->rows), "");
  EXPECT_EQ(first_difference(*golden, inside), "");
  EXPECT_NE(first_difference(*golden, outside).find("row 10 "), std::string::npos);
  EXPECT_NE(first_difference(*golden, outside).find("column east_m"), std::string::npos);
  EXPECT_NE(first_difference(*golden, flipped).find("column rejected_odometry_yaw_rate"), std::string::npos);
  // AND an angle column compares across the +-180 deg wrap
  Table wrapped = *golden;
  std::vector<Row> unwrapped = golden->rows;
  const std::size_t yaw = 9;
  wrapped.rows[row][yaw] = 179.9999999;
  unwrapped[row][yaw] = -179.9999999;
  EXPECT_EQ(first_difference(wrapped, unwrapped), "");
}

}  // namespace
}  // namespace navgw::nav
