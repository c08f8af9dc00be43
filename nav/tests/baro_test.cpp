#include "navgw/nav/baro.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

namespace navgw::nav {
namespace {

// ICAO standard atmosphere table (ICAO Doc 7488 / ISO 2533), geopotential height -> pressure.
struct IsaRow {
  double h_m;
  double p_pa;
};
constexpr IsaRow kIsaTable[] = {
    {0.0, 101325.0},    {1000.0, 89874.6},  {2000.0, 79495.2}, {5000.0, 54019.9},
    {11000.0, 22632.1}, {15000.0, 12044.6}, {20000.0, 5474.9},
};

TEST(Baro, StandardAtmosphereMatchesTheIcaoTable) {
  for (const IsaRow& row : kIsaTable) {
    // The table is rounded to 0.05 Pa; in height that is 0.05 Pa / (rho g) = 0.05 R T / (p g0).
    EXPECT_NEAR(isa_pressure_pa(row.h_m), row.p_pa, 0.06) << row.h_m;
    const double T = std::max(288.15 - 0.0065 * row.h_m, 216.65);
    const double tol_m = 0.06 * 287.05287 * T / (row.p_pa * 9.80665);
    EXPECT_NEAR(isa_pressure_altitude_m(row.p_pa), row.h_m, tol_m) << row.h_m;
  }
}

TEST(Baro, PressureAltitudeAndPressureAreInverses) {
  for (double h = -400.0; h <= 19000.0; h += 733.0) {
    EXPECT_NEAR(isa_pressure_altitude_m(isa_pressure_pa(h)), h, 1e-7) << h;
  }
}

TEST(Baro, GeometricHeightExceedsGeopotential) {
  EXPECT_NEAR(geometric_from_geopotential_m(1000.0), 1000.0 * 6356766.0 / (6356766.0 - 1000.0), 1e-9);
  EXPECT_NEAR(geometric_from_geopotential_m(1000.0) - 1000.0, 0.157, 0.001);
}

// Pressure on a day whose sea-level pressure is qnh (ISA lapse and temperature otherwise).
double pressure_on_day(double h_m, double qnh_pa) {
  return isa_pressure_pa(h_m) * qnh_pa / 101325.0;
}

TEST(Baro, QnhCalibrationRemovesTheWeather) {
  // GIVEN a high-pressure day, QNH 1030 hPa, at an airfield 300 m above sea level
  const double qnh = 103000.0;
  const double p = pressure_on_day(300.0, qnh);
  EXPECT_NEAR(qnh_from_reference_pa(p, 300.0), qnh, 1e-6);
  BarometricAltimeter alt;
  const BaroHeight standard = alt.height(p);
  // The standard setting reads ~140 m low (16.75 hPa at ~8.3 m/hPa near sea level).
  EXPECT_LT(standard.height_m, 300.0 - 130.0);
  alt.set_qnh(qnh);
  const BaroHeight h = alt.height(p);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h.mode, BaroMode::kQnh);
  EXPECT_NEAR(h.height_m, 300.0, 1e-6);
  EXPECT_NEAR(alt.height(pressure_on_day(1250.0, qnh)).height_m, 1250.0, 1e-6);
}

TEST(Baro, ReferenceCalibrationAtAKnownHeight) {
  const double qnh = 99500.0;  // low pressure
  BarometricAltimeter alt;
  alt.calibrate(pressure_on_day(250.0, qnh), 250.0);
  EXPECT_EQ(alt.mode(), BaroMode::kReference);
  EXPECT_NEAR(alt.height(pressure_on_day(250.0, qnh)).height_m, 250.0, 1e-9);
  // The day's profile is the ISA lapse through the reference point (whose ISA temperature the calibration
  // assumes), so heights 500 m up are exact.
  EXPECT_NEAR(alt.height(pressure_on_day(750.0, qnh)).height_m, 750.0, 1e-6);
  // The same calibration equals QNH mode.
  BarometricAltimeter q;
  q.set_qnh(qnh_from_reference_pa(pressure_on_day(250.0, qnh), 250.0));
  EXPECT_NEAR(q.height(pressure_on_day(750.0, qnh)).height_m,
              alt.height(pressure_on_day(750.0, qnh)).height_m, 1e-6);
}

TEST(Baro, HeightChangeModeNeedsNoCalibration) {
  // GIVEN an unknown weather offset (QNH 1030 hPa) and a 100 m climb from 400 m
  const double qnh = 103000.0;
  BarometricAltimeter alt;
  alt.start_height_change(pressure_on_day(400.0, qnh));
  EXPECT_EQ(alt.mode(), BaroMode::kHeightChange);
  EXPECT_NEAR(alt.height(pressure_on_day(400.0, qnh)).height_m, 0.0, 1e-9);
  // THEN the change is right to 0.3 % (the assumed temperature, that of the pressure altitude 261 m, is
  // 0.9 K warm for 400 m), against 140 m of absolute error.
  const double climb = alt.height(pressure_on_day(500.0, qnh)).height_m;
  EXPECT_NEAR(climb, 100.0, 0.4);
  EXPECT_GT(climb, 100.2);
  // With the actual air temperature at the start the change is exact for this profile.
  alt.start_height_change(pressure_on_day(400.0, qnh), 288.15 - 0.0065 * 400.0);
  EXPECT_NEAR(alt.height(pressure_on_day(500.0, qnh)).height_m, 100.0, 1e-6);
}

TEST(Baro, OutOfRangePressureIsRejected) {
  BarometricAltimeter alt;
  EXPECT_EQ(alt.height(0.0).status, BaroStatus::kPressureOutOfRange);
  EXPECT_EQ(alt.height(1013.25).status, BaroStatus::kPressureOutOfRange);  // hPa passed as Pa
  EXPECT_EQ(alt.height(std::nan("")).status, BaroStatus::kPressureOutOfRange);
  EXPECT_TRUE(alt.height(95000.0).ok());
  alt.use_standard();
  EXPECT_EQ(alt.mode(), BaroMode::kStandard);
}

}  // namespace
}  // namespace navgw::nav
