#include "navgw/nav/imu_grades.hpp"

namespace navgw::nav {

namespace {

constexpr double kG_mps2 = 9.80665;
constexpr double kDegPerHour_radps = kDegToRad / 3600.0;
constexpr double kDegPerRootHour_radprs = kDegToRad / 60.0;  // deg/sqrt(h) -> rad/sqrt(s)
constexpr double kMpsPerRootHour_mpsprs = 1.0 / 60.0;        // m/s/sqrt(h) -> m/s/sqrt(s)
constexpr double kMilliG_mps2 = 1e-3 * kG_mps2;

InertialTriadErrors gyro_errors(double turn_on_dph, double instability_dph, double arw_dprh, double scale,
                                double coupling, double quantum_dps, double range_dps) noexcept {
  InertialTriadErrors e;
  e.turn_on_bias_sigma = turn_on_dph * kDegPerHour_radps;
  e.bias_instability_sigma = instability_dph * kDegPerHour_radps;
  e.noise_density = arw_dprh * kDegPerRootHour_radprs;
  e.scale_factor_sigma = scale;
  e.cross_coupling_sigma = coupling;
  e.quantum = quantum_dps * kDegToRad;
  e.range = range_dps * kDegToRad;
  return e;
}

InertialTriadErrors accel_errors(double turn_on_mg, double instability_mg, double vrw_mpsprh, double scale,
                                 double coupling, double quantum_mps2, double range_g) noexcept {
  InertialTriadErrors e;
  e.turn_on_bias_sigma = turn_on_mg * kMilliG_mps2;
  e.bias_instability_sigma = instability_mg * kMilliG_mps2;
  e.noise_density = vrw_mpsprh * kMpsPerRootHour_mpsprs;
  e.scale_factor_sigma = scale;
  e.cross_coupling_sigma = coupling;
  e.quantum = quantum_mps2;
  e.range = range_g * kG_mps2;
  return e;
}

}  // namespace

ImuSensorConfig imu_grade_config(ImuGrade grade) noexcept {
  ImuSensorConfig c;
  const double g_sens = kDegToRad / kG_mps2;  // 1 deg/s per g in rad/s per m/s^2
  switch (grade) {
    case ImuGrade::kConsumer:
      c.gyro = gyro_errors(200.0, 10.0, 0.2, 5e-3, 5e-3, 500.0 / 32768.0, 500.0);
      c.accel = accel_errors(1.0, 0.05, 0.2, 5e-3, 5e-3, 4.0 * kG_mps2 / 32768.0, 4.0);
      c.gyro_g_sensitivity_sigma = 0.1 * g_sens;
      break;
    case ImuGrade::kIndustrial:
      c.gyro = gyro_errors(25.0, 2.0, 0.1, 1e-3, 5e-4, 0.00625, 125.0);
      c.accel = accel_errors(0.2, 3.6e-3, 0.1, 1e-3, 5e-4, 8.0 * kG_mps2 / 32768.0, 8.0);
      c.gyro_g_sensitivity_sigma = 0.01 * g_sens;
      break;
    case ImuGrade::kTactical:
      c.gyro = gyro_errors(1.0, 0.1, 0.1, 150e-6, 100e-6, 0.0, 1000.0);
      c.accel = accel_errors(1.0, 0.05, 0.05, 300e-6, 100e-6, 0.0, 50.0);
      c.gyro_g_sensitivity_sigma = g_sens / 3600.0;  // 1 deg/h per g
      break;
    case ImuGrade::kNavigation:
      c.gyro = gyro_errors(0.03, 0.003, 0.003, 5e-6, 5e-6, 0.0, 400.0);
      c.accel = accel_errors(0.015, 0.005, 0.03, 10e-6, 5e-6, 0.0, 30.0);
      break;
    case ImuGrade::kAutomotiveEsc:
      // Noise given as rms at 100 Hz: density = rms * sqrt(0.01 s).
      c.gyro = gyro_errors(0.5 * 3600.0, 0.05 * 3600.0, 0.1 * 0.1 * 60.0, 1e-2, 1e-2, 0.01, 100.0);
      c.accel = accel_errors(10.0, 1.0, 0.05 * 0.1 * 60.0, 1e-2, 1e-2, 0.01, 2.0);
      c.gyro_g_sensitivity_sigma = 0.05 * g_sens;
      c.axes.gyro = {false, false, true};
      c.axes.accel = {true, true, false};
      break;
  }
  return c;
}

std::string_view imu_grade_name(ImuGrade grade) noexcept {
  switch (grade) {
    case ImuGrade::kConsumer:
      return "consumer";
    case ImuGrade::kIndustrial:
      return "industrial";
    case ImuGrade::kTactical:
      return "tactical";
    case ImuGrade::kNavigation:
      return "navigation";
    case ImuGrade::kAutomotiveEsc:
      return "esc";
  }
  return "unknown";
}

std::optional<ImuGrade> parse_imu_grade(std::string_view name) noexcept {
  for (ImuGrade g : kImuGrades)
    if (name == imu_grade_name(g)) return g;
  return std::nullopt;
}

}  // namespace navgw::nav
