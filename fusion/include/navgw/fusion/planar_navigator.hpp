// The planar filter navigator (navigation.mode = "ins" with an ESC cluster and no six-axis IMU): the
// planar Kalman filter of nav/planar_ekf.hpp driven by the ESC yaw rate and the wheel odometer, aided by
// GNSS position and velocity, the differential-odometry yaw rate of the rear axle, the zero angular rate
// at standstill and, when configured, the magnetic heading. The height is carried: the barometer's
// height change from the start, else the GNSS height, else the initial height.
//
// Life cycle: the filter starts once a position (configured, or the first GNSS fix) and a heading
// (configured, the magnetometer, or the GNSS course at speed) are known. Mode: kInitialising before that,
// kAligning until the vehicle first moves, kNavigating with GNSS used in the last 3 s, kDeadReckoning
// otherwise, kInvalid on a numerical fault or a yaw-rate timeout.
#pragma once

#include <optional>

#include "navgw/fusion/navigator.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/planar_ekf.hpp"

namespace navgw::gw {

struct PlanarNavigatorConfig {
  nav::PlanarEkfConfig ekf;
  nav::OdometryConfig odometry;
  double speed_scale = 1.0;  // converts the wheel signal unit to the odometer's input unit
  std::optional<nav::Geodetic> initial_position;  // nullopt: the first GNSS fix
  std::optional<double> initial_heading_rad;      // nullopt: magnetometer or GNSS course
  double initial_position_sigma_m = 10.0;
  double initial_heading_sigma_rad = 0.035;  // 2 deg, the default of [init] heading_sigma_deg
  bool heading_from_magnetometer = false;
  double declination_rad = 0.0;
  bool has_baro = false;
  double min_course_speed_mps = 3.0;  // GNSS course used as the initial heading above this speed
  StoredCalibration calibration;      // the filter's starting calibration (the state file's)
};

class PlanarNavigator final : public Navigator {
 public:
  explicit PlanarNavigator(const PlanarNavigatorConfig& config);

  void on_imu(const nav::ImuSample& sample) override;
  void on_esc(const EscSample& sample) override;
  void on_wheels(const WheelSample& sample) override;
  void on_gear(double t_s, nav::Gear gear) override;
  void on_steering(double t_s, double road_wheel_angle_rad) override;
  void on_baro(double t_s, double pressure_pa) override;
  void on_mag(double t_s, const nav::Vec3& field_b) override;
  void on_gnss(const GnssSample& sample) override;
  void on_timeouts(double t_s, std::uint8_t timed_out) override;
  void fill(double t_s, Solution& out) const override;

  [[nodiscard]] const nav::PlanarEkf& ekf() const noexcept { return ekf_; }

 private:
  void try_initialize(double t_s);
  void note(const nav::UpdateResult& r, std::uint8_t rejected_event);

  PlanarNavigatorConfig config_;
  nav::PlanarEkf ekf_;
  nav::WheelOdometer odometer_;
  nav::OdometryOutput odo_{};
  bool have_odo_ = false;
  double wheels_moving_at_s_ = -1e9;
  double last_wheel_t_s_ = -1.0;
  nav::Gear gear_ = nav::Gear::kUnknown;
  std::optional<double> steering_rad_;
  double yaw_rate_radps_ = 0.0;  // latest raw ESC yaw rate
  bool have_yaw_rate_ = false;
  std::optional<double> accel_x_mps2_, accel_y_mps2_;
  bool stationary_ = false;
  bool moved_ = false;
  std::optional<nav::Geodetic> fix_;
  std::optional<double> course_rad_;  // GNSS course of the latest fix at speed
  double course_sigma_rad_ = 0.0;
  double fix_sigma_horizontal_m_ = 0.0;
  double fix_sigma_vertical_m_ = 0.0;
  double last_gnss_t_s_ = -1e9;
  std::optional<double> baro_height_m_;
  std::optional<double> baro_offset_m_;  // baro height minus the filter's height at the start
  std::optional<double> mag_heading_rad_;
  double height_m_ = 0.0;
  bool height_known_ = false;
  bool gnss_height_ = false;  // the height follows GNSS (no barometer)
  double start_height_sigma_m_ = 0.0;
  double start_t_s_ = 0.0;
  double distance_m_ = 0.0;
  SensorUse used_;
  std::uint8_t timed_out_ = 0;
  std::uint8_t events_ = 0;
};

}  // namespace navgw::gw
