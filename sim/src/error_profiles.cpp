#include "navgw/sim/error_profiles.hpp"

#include <array>

namespace navgw::nav {

namespace {

constexpr double kG_mps2 = 9.80665;
constexpr double kDegPerHour_radps = kDegToRad / 3600.0;
constexpr double kMilliG_mps2 = 1e-3 * kG_mps2;

// One triad's part of the mismatched profile, in the units of the header's table.
struct TriadMismatch {
  double instability;     // deg/h or mg, Gauss-Markov sigma
  double random_walk;     // deg/h/sqrt(s) or mg/sqrt(s)
  double scale_factor;    // dimensionless
  double cross_coupling;  // dimensionless
  double warmup;          // deg/s or mg
  double thermal_cycle;   // deg/h or mg
  double coloured;        // deg/s or m/s^2
  double coloured_time_s;
};

struct GradeMismatch {
  TriadMismatch gyro;
  TriadMismatch accel;
  double g_sensitivity_dps_per_g;
  std::array<double, 3> mounting_deg;  // roll, pitch, yaw
};

constexpr double kCorrelationTime_s = 60.0;
constexpr double kWarmupTime_s = 120.0;
constexpr double kThermalCyclePeriod_s = 1200.0;
constexpr double kTyreSpeedCoeff_s2pm2 = 2e-6;
constexpr double kTyreLoadCoeff_s2pm = 1.5e-3;

std::optional<GradeMismatch> mismatch_of(ImuGrade grade) noexcept {
  switch (grade) {
    case ImuGrade::kConsumer:
      return GradeMismatch{{20.0, 0.3, 0.01, 0.01, 0.05, 10.0, 0.01, 1.0},
                           {0.1, 0.01, 0.01, 0.01, 2.0, 0.3, 0.01, 0.5},
                           0.1,
                           {0.5, 1.0, 1.5}};
    case ImuGrade::kIndustrial:
      return GradeMismatch{{4.0, 0.05, 2e-3, 1e-3, 0.005, 2.0, 0.002, 1.0},
                           {7.2e-3, 2e-3, 2e-3, 1e-3, 0.3, 0.05, 0.003, 0.5},
                           0.01,
                           {0.3, 0.5, 0.8}};
    case ImuGrade::kTactical:
    case ImuGrade::kNavigation:
    case ImuGrade::kAutomotiveEsc:
      break;
  }
  return std::nullopt;
}

// Sets a triad's in-run bias, scale factor and coupling; `unit` converts instability and random walk
// (deg/h or mg) to SI.
void set_triad(InertialTriadErrors& e, const TriadMismatch& m, double unit) noexcept {
  e.bias_instability_sigma = m.instability * unit;
  e.bias_correlation_time_s = kCorrelationTime_s;
  e.bias_random_walk = m.random_walk * unit;
  e.scale_factor_sigma = m.scale_factor;
  e.cross_coupling_sigma = m.cross_coupling;
}

void scale_triad(InertialTriadErrors& e, double k) noexcept {
  e.turn_on_bias_sigma *= k;
  e.bias_instability_sigma *= k;
  e.bias_random_walk *= k;
  e.scale_factor_sigma *= k;
  e.cross_coupling_sigma *= k;
  e.noise_density *= k;
}

}  // namespace

std::string_view error_profile_name(ErrorProfile profile) noexcept {
  switch (profile) {
    case ErrorProfile::kMatched:
      return "matched";
    case ErrorProfile::kMismatched:
      return "mismatched";
  }
  return "unknown";
}

std::optional<ErrorProfile> parse_error_profile(std::string_view name) noexcept {
  for (ErrorProfile p : kErrorProfiles)
    if (name == error_profile_name(p)) return p;
  return std::nullopt;
}

bool has_mismatched_profile(ImuGrade grade) noexcept {
  return mismatch_of(grade).has_value();
}

bool apply_error_profile(SimulatorConfig& config, ImuGrade grade, ErrorProfile profile) noexcept {
  if (profile == ErrorProfile::kMatched) return true;
  const std::optional<GradeMismatch> m = mismatch_of(grade);
  if (!m) return false;
  ImuSensorConfig& imu = config.imu;
  set_triad(imu.gyro, m->gyro, kDegPerHour_radps);
  set_triad(imu.accel, m->accel, kMilliG_mps2);
  imu.gyro_g_sensitivity_sigma = m->g_sensitivity_dps_per_g * kDegToRad / kG_mps2;
  ImuUnmodelledErrors& u = config.imu_unmodelled;
  u.mounting = {m->mounting_deg[0] * kDegToRad, m->mounting_deg[1] * kDegToRad,
                m->mounting_deg[2] * kDegToRad};
  u.gyro_thermal = {m->gyro.warmup * kDegToRad, kWarmupTime_s, m->gyro.thermal_cycle * kDegPerHour_radps,
                    kThermalCyclePeriod_s};
  u.accel_thermal = {m->accel.warmup * kMilliG_mps2, kWarmupTime_s, m->accel.thermal_cycle * kMilliG_mps2,
                     kThermalCyclePeriod_s};
  u.gyro_coloured = {m->gyro.coloured * kDegToRad, m->gyro.coloured_time_s};
  u.accel_coloured = {m->accel.coloured, m->accel.coloured_time_s};
  u.quantization_carry = false;
  config.wheels.radius_speed_coeff_s2pm2 = kTyreSpeedCoeff_s2pm2;
  config.wheels.radius_load_coeff_s2pm = kTyreLoadCoeff_s2pm;
  return true;
}

void scale_imu_errors(SimulatorConfig& config, double factor) noexcept {
  scale_triad(config.imu.gyro, factor);
  scale_triad(config.imu.accel, factor);
  config.imu.gyro_g_sensitivity_sigma *= factor;
  ImuUnmodelledErrors& u = config.imu_unmodelled;
  for (ThermalDrift* d : {&u.gyro_thermal, &u.accel_thermal}) {
    d->warmup_sigma *= factor;
    d->sine_sigma *= factor;
  }
  u.gyro_coloured.sigma *= factor;
  u.accel_coloured.sigma *= factor;
}

}  // namespace navgw::nav
