// Choosing and configuring the navigator from the configuration (navigator.hpp).
#include "navgw/gateway/navigator.hpp"

#include <numbers>

#include "navgw/gateway/dr_navigator.hpp"
#include "navgw/gateway/fallback_navigator.hpp"
#include "navgw/gateway/ins_navigator.hpp"
#include "navgw/gateway/planar_navigator.hpp"
#include "navgw/nav/sensor_sim.hpp"

namespace navgw::gw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Filters are tuned with the bias sigmas inflated over the Allan instability to cover unmodelled scale
// factor and cross-coupling errors (nav-notes: 10-20x).
constexpr double kBiasInflation = 10.0;

InsNavigatorConfig ins_config_from(const Config& c) {
  InsNavigatorConfig n;
  const OdometerFromConfig odometer = odometer_from(c);
  n.odometry = odometer.odometry;
  n.speed_scale = odometer.speed_scale;
  // config.cpp accepts only the grade names parse_imu_grade knows.
  const nav::ImuSensorConfig imu = nav::imu_grade_config(*nav::parse_imu_grade(c.navigation.imu_grade));
  n.ekf.process = nav::process_noise_from_imu(imu, kBiasInflation);
  // The bias priors from the grade as well: a consumer gyro's turn-on bias (~200 deg/h) is far outside the
  // defaults' 25 deg/h, and a filter that is sure of a wrong bias calibrates the wrong states.
  n.ekf.initial = nav::initial_sigma_from_imu(imu);
  n.ekf.max_horizontal_sigma_m = c.navigation.max_position_sigma_m;
  n.ekf.imu_range.gyro_radps = c.imu->gyro_range * si_scale(c.imu->gyro_unit);
  n.ekf.imu_range.accel_mps2 = c.imu->accel_range * si_scale(c.imu->accel_unit);
  if (c.init.source != InitSource::kGnss) {
    n.initial_position =
        nav::Geodetic{c.init.latitude_deg * kDeg, c.init.longitude_deg * kDeg, c.init.height_m};
  }
  n.initial_heading_rad = c.init.heading_deg * kDeg;
  n.initial_heading_sigma_rad = c.init.heading_sigma_deg * kDeg;
  n.heading_from_magnetometer = c.mag && (c.navigation.heading == HeadingSourceConfig::kMagnetometer ||
                                          c.navigation.heading == HeadingSourceConfig::kGyroMagnetometer);
  if (c.mag) n.declination_rad = c.mag->declination_deg * kDeg;
  n.has_baro = c.baro.has_value();
  n.calibration = c.init.calibration;
  return n;
}

PlanarNavigatorConfig planar_config_from(const Config& c) {
  PlanarNavigatorConfig n;
  const OdometerFromConfig odometer = odometer_from(c);
  n.odometry = odometer.odometry;
  n.speed_scale = odometer.speed_scale;
  n.ekf.max_horizontal_sigma_m = c.navigation.max_position_sigma_m;
  // config.cpp accepts only the grade names parse_imu_grade knows.
  const nav::ImuSensorConfig imu = nav::imu_grade_config(*nav::parse_imu_grade(c.navigation.imu_grade));
  n.ekf.process = nav::planar_process_noise_from_imu(imu);
  n.ekf.initial = nav::planar_initial_sigma_from_imu(imu);
  if (c.init.source != InitSource::kGnss) {
    n.initial_position =
        nav::Geodetic{c.init.latitude_deg * kDeg, c.init.longitude_deg * kDeg, c.init.height_m};
  }
  if (c.init.heading_configured) n.initial_heading_rad = c.init.heading_deg * kDeg;
  n.initial_heading_sigma_rad = c.init.heading_sigma_deg * kDeg;
  n.heading_from_magnetometer = c.mag && (c.navigation.heading == HeadingSourceConfig::kMagnetometer ||
                                          c.navigation.heading == HeadingSourceConfig::kGyroMagnetometer);
  if (c.mag) n.declination_rad = c.mag->declination_deg * kDeg;
  n.has_baro = c.baro.has_value();
  n.calibration = c.init.calibration;
  return n;
}

}  // namespace

nav::OdometryInput odometry_input(const WheelSample& sample, double speed_scale, nav::Gear gear,
                                  std::optional<double> steering_angle_rad) noexcept {
  nav::OdometryInput in;
  in.t_s = sample.t_s;
  in.gear = gear;
  for (std::size_t i = 0; i < nav::kWheelCount; ++i) {
    in.wheel_valid[i] = sample.valid[i];
    in.wheel_ticks[i] = sample.ticks[i];
    const bool backwards = sample.backwards[i].value_or(false);
    in.wheel_speed[i] = sample.speed[i] * speed_scale * (backwards ? -1.0 : 1.0);
  }
  in.steering_angle_rad = steering_angle_rad;
  return in;
}

OdometerFromConfig odometer_from(const Config& c) {
  OdometerFromConfig out;
  nav::OdometryConfig& o = out.odometry;
  o.geometry = {c.vehicle.wheelbase_m, c.vehicle.track_front_m, c.vehicle.track_rear_m};
  for (std::size_t i = 0; i < 4; ++i)
    o.wheels[i] = {c.vehicle.wheel_radius_m > 0 ? c.vehicle.wheel_radius_m : 0.31, c.vehicle.wheel_scale[i]};
  o.compensation = c.vehicle.turn_compensation == "axle_average" ? nav::TurnCompensation::kAxleAverage
                                                                 : nav::TurnCompensation::kLeverArm;
  o.speed_wheels = c.vehicle.speed_wheels == "front" ? nav::SpeedWheels::kFrontAxle
                   : c.vehicle.speed_wheels == "all" ? nav::SpeedWheels::kAllFour
                                                     : nav::SpeedWheels::kRearAxle;
  if (c.wheels) {
    const WheelsConfig& w = *c.wheels;
    o.sign = w.signed_speeds ? nav::SpeedSign::kSigned : nav::SpeedSign::kMagnitudeWithGear;
    if (w.kind == WheelInput::kTicks) {
      o.input = nav::WheelInputKind::kTickCounter;
      o.ticks.width_bits = w.counter_bits;
      o.ticks.ticks_per_revolution = w.ticks_per_revolution;
      o.sign = nav::SpeedSign::kMagnitudeWithGear;
    } else {
      switch (w.unit) {
        case SpeedUnit::kKmh:
          out.speed_scale = 1.0 / 3.6;
          break;
        case SpeedUnit::kMps:
          out.speed_scale = 1.0;
          break;
        case SpeedUnit::kMph:
          out.speed_scale = 0.44704;
          break;
        case SpeedUnit::kRpm:
          out.speed_scale = 2.0 * std::numbers::pi / 60.0;
          o.input = nav::WheelInputKind::kAngularSpeedRadps;
          break;
        case SpeedUnit::kRadps:
          o.input = nav::WheelInputKind::kAngularSpeedRadps;
          break;
      }
    }
  }
  return out;
}

std::unique_ptr<Navigator> make_navigator(const Config& config) {
  if (config.navigation.mode == "ins") {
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

}  // namespace navgw::gw
