// Choosing and configuring the navigator from the configuration (navigator_factory.hpp).
#include "navgw/gateway/navigator_factory.hpp"

#include <numbers>

#include "navgw/fusion/fallback_navigator.hpp"
#include "navgw/fusion/ins_navigator.hpp"
#include "navgw/fusion/planar_navigator.hpp"
#include "navgw/nav/imu_grades.hpp"

namespace navgw::gw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The gyro and accelerometer bias wander as the grade states it, not inflated. Inflation (nav-notes:
// 10-20x the Allan instability) is the usual cover for scale-factor and cross-coupling errors in a filter
// that has no other place for them; this one carries them as manoeuvre-dependent process noise
// (nav::unestimated_imu_noise), so inflating the biases as well counted them twice. Measured on the
// independent drive (docs/accuracy.md): with 10x the filter forgot at every stop's end what the stop had
// taught it about the z gyro bias within a minute or two (a consumer unit's bias sigma back at 100 deg/h
// while driving straight), took the odometer's and constraints' small residuals for bias changes, and
// turned a 0.2-0.5 deg heading into 3-6 deg; and each stop's zero-rate update then moved the heading and,
// through the distance since, the position by metres.
constexpr double kBiasInflation = 1.0;

// The part every navigator shares: odometer, start, heading and height sources, stored calibration.
CommonNavigatorConfig common_config_from(const Config& c) {
  CommonNavigatorConfig n;
  n.odometry = odometer_from(c);
  if (c.init.source != InitSource::kGnss) {
    n.initial_position =
        nav::Geodetic{c.init.latitude_deg * kDeg, c.init.longitude_deg * kDeg, c.init.height_m};
  }
  if (c.init.heading_configured) n.initial_heading_rad = c.init.heading_deg * kDeg;
  n.initial_heading_sigma_rad = c.init.heading_sigma_deg * kDeg;
  switch (c.navigation.heading) {
    case HeadingSourceConfig::kGyro:
      n.heading = nav::HeadingSource::kGyro;
      break;
    case HeadingSourceConfig::kOdometry:
      n.heading = nav::HeadingSource::kDifferentialOdometry;
      break;
    case HeadingSourceConfig::kMagnetometer:
      n.heading = nav::HeadingSource::kMagnetometer;
      break;
    case HeadingSourceConfig::kGyroMagnetometer:
      n.heading = nav::HeadingSource::kGyroSmoothedMagnetic;
      break;
  }
  n.has_magnetometer = c.mag.has_value();
  if (c.mag) n.declination_rad = c.mag->declination_deg * kDeg;
  n.has_baro = c.baro.has_value();
  n.calibration = c.init.calibration;
  n.sample_intervals.gap_cycles = c.health.timeout_cycles;
  n.validity.max_position_sigma_m = c.navigation.max_position_sigma_m;
  return n;
}

InsNavigatorConfig ins_config_from(const Config& c) {
  InsNavigatorConfig n;
  n.common = common_config_from(c);
  const nav::ImuSensorConfig imu = nav::imu_grade_config(c.navigation.imu_grade);
  n.ekf.process = nav::process_noise_from_imu(imu, kBiasInflation);
  // The bias priors from the grade as well: a consumer gyro's turn-on bias (~200 deg/h) is far outside the
  // defaults' 25 deg/h, and a filter that is sure of a wrong bias calibrates the wrong states.
  n.ekf.initial = nav::initial_sigma_from_imu(imu);
  n.ekf.max_horizontal_sigma_m = c.navigation.max_position_sigma_m;
  n.ekf.imu_range.gyro_radps = c.imu->gyro_range * si_scale(c.imu->gyro_unit);
  n.ekf.imu_range.accel_mps2 = c.imu->accel_range * si_scale(c.imu->accel_unit);
  return n;
}

PlanarNavigatorConfig planar_config_from(const Config& c) {
  PlanarNavigatorConfig n;
  n.common = common_config_from(c);
  n.ekf.max_horizontal_sigma_m = c.navigation.max_position_sigma_m;
  const nav::ImuSensorConfig imu = nav::imu_grade_config(c.navigation.imu_grade);
  n.ekf.process = nav::planar_process_noise_from_imu(imu);
  n.ekf.initial = nav::planar_initial_sigma_from_imu(imu);
  return n;
}

}  // namespace

nav::OdometryConfig odometer_from(const Config& c) {
  nav::OdometryConfig o;
  o.geometry = {c.vehicle.wheelbase_m, c.vehicle.track_front_m, c.vehicle.track_rear_m};
  for (std::size_t i = 0; i < 4; ++i)
    o.wheels[i] = {c.vehicle.wheel_radius_m > 0 ? c.vehicle.wheel_radius_m : 0.31, c.vehicle.wheel_scale[i]};
  o.compensation = c.vehicle.turn_compensation;
  o.speed_wheels = c.vehicle.speed_wheels;
  if (c.wheels) {
    const WheelsConfig& w = *c.wheels;
    o.sign = w.signed_speeds ? nav::SpeedSign::kSigned : nav::SpeedSign::kMagnitudeWithGear;
    if (w.kind == WheelInput::kTicks) {
      o.input = nav::WheelInputKind::kTickCounter;
      o.ticks.width_bits = w.counter_bits;
      o.ticks.ticks_per_revolution = w.ticks_per_revolution;
      o.sign = nav::SpeedSign::kMagnitudeWithGear;
    } else if (w.unit == SpeedUnit::kRpm || w.unit == SpeedUnit::kRadps) {
      o.input = nav::WheelInputKind::kAngularSpeedRadps;
    }
  }
  return o;
}

double wheel_speed_si_scale(const WheelsConfig& w) noexcept {
  if (w.kind == WheelInput::kTicks) return 1.0;
  switch (w.unit) {
    case SpeedUnit::kKmh:
      return 1.0 / 3.6;
    case SpeedUnit::kMph:
      return 0.44704;
    case SpeedUnit::kRpm:
      return 2.0 * std::numbers::pi / 60.0;
    case SpeedUnit::kMps:
    case SpeedUnit::kRadps:
      break;
  }
  return 1.0;
}

DrNavigatorConfig dr_config_from(const Config& c) {
  DrNavigatorConfig d;
  d.common = common_config_from(c);
  d.rate_source = c.imu ? RateSource::kImu : c.esc ? RateSource::kEsc : RateSource::kNone;
  d.standstill_bias = c.navigation.standstill_bias;
  d.odometry_bias = c.navigation.odometry_bias;

  if (c.baro) {
    d.baro_height_change_only = c.baro->mode == BaroModeConfig::kHeightChange;
    d.baro_standard = c.baro->mode == BaroModeConfig::kStandard;
    if (c.baro->mode == BaroModeConfig::kQnh) d.baro_qnh_pa = c.baro->qnh_hpa * 100.0;
  }
  return d;
}

std::unique_ptr<Navigator> make_navigator(const Config& config) {
  if (config.navigation.mode == NavigationMode::kFilter) {
    // The strapdown filter on a six-axis IMU; the planar filter on an ESC cluster's yaw rate; dead
    // reckoning behind either.
    std::unique_ptr<Navigator> filter;
    if (config.imu) {
      filter = std::make_unique<InsNavigator>(ins_config_from(config));
    } else {
      filter = std::make_unique<PlanarNavigator>(planar_config_from(config));
    }
    return std::make_unique<FallbackNavigator>(
        std::move(filter), std::make_unique<DeadReckoningNavigator>(dr_config_from(config)));
  }
  return std::make_unique<DeadReckoningNavigator>(dr_config_from(config));
}

InputDelays input_delays_from(const Config& c) noexcept {
  InputDelays d;
  if (c.imu) d.imu_s = c.imu->delay_s;
  if (c.esc) d.esc_s = c.esc->delay_s;
  if (c.wheels) d.wheels_s = c.wheels->delay_s;
  if (c.gear) d.gear_s = c.gear->delay_s;
  if (c.steering) d.steering_s = c.steering->delay_s;
  if (c.baro) d.baro_s = c.baro->delay_s;
  if (c.mag) d.magnetometer_s = c.mag->delay_s;
  return d;
}

std::unique_ptr<Navigator> with_delay_alignment(std::unique_ptr<Navigator> navigator, const Config& config) {
  const InputDelays delays = input_delays_from(config);
  if (!(delays.horizon_s() > 0.0)) return navigator;
  return std::make_unique<DelayAlignedNavigator>(std::move(navigator), delays);
}

}  // namespace navgw::gw
