// The INS navigator (navigation.mode = "ins"): the error-state EKF of nav/ekf.hpp on a full 6-axis IMU,
// aided by wheel odometry (forward speed + non-holonomic constraints), ZUPT/ZARU at standstill,
// barometric height, magnetic heading and GNSS. A car's ESC cluster (yaw rate + two accelerations) is not
// enough for the 3-D mechanization: with only an ESC the planar filter (planar_navigator.hpp) runs instead,
// and on_esc() here is ignored. The gateway's make_navigator() (navigator_factory.hpp) puts dead reckoning
// behind it (fallback_navigator.hpp).
//
// Life cycle: the filter starts at the first standstill (stationary detector and wheels agree) once a
// position is known (configured, or the latest GNSS fix): coarse levelling from the mean specific force,
// heading from the magnetometer when configured, else from the configuration; fine alignment follows in
// the filter (ZUPT/ZARU at rest, GNSS velocity when driving). A vehicle that is already moving starts from
// a GNSS fix with velocity instead: heading from the GNSS course, level from the specific force. Mode:
// kInitialising before that, kAligning while at rest before the first motion, kNavigating with GNSS used in
// the last 3 s, kDeadReckoning otherwise, kInvalid on a numerical fault or an IMU timeout.
#pragma once

#include <array>
#include <optional>

#include "navgw/fusion/navigator.hpp"
#include "navgw/nav/alignment.hpp"
#include "navgw/nav/ekf.hpp"
#include "navgw/nav/odometry.hpp"

namespace navgw::gw {

// A GNSS fix that describes the antenna age_s before the filter's time (the receiver's latency,
// inputs.gnss.delay_s), carried forward to that time, first order in the age: the position moves on by
// v age and the velocity changes by a age, with v and a the filter's current NED velocity and acceleration
// (the second-order terms, a age^2 / 2 and the jerk, are millimetres over a receiver's ~0.1 s latency).
// Without the velocity term a late fix reads low while the car accelerates: 0.15 m/s at 1.5 m/s^2 and
// 0.1 s, which the filter takes as an odometer scale error of 1 % at 15 m/s.
struct AlignedFix {
  nav::Geodetic position;
  std::optional<nav::Vec3> v_n_mps;
};
[[nodiscard]] AlignedFix align_late_fix(const nav::Geodetic& position,
                                        const std::optional<nav::Vec3>& v_n_mps, double age_s,
                                        const nav::Vec3& v_now_n_mps, const nav::Vec3& a_now_n_mps) noexcept;

struct InsNavigatorConfig {
  nav::EkfConfig ekf;
  nav::OdometryConfig odometry;
  double speed_scale = 1.0;  // converts the wheel signal unit to the odometer's input unit
  std::optional<nav::Geodetic> initial_position;  // nullopt: the first GNSS fix
  double initial_heading_rad = 0.0;
  double initial_heading_sigma_rad = 0.035;  // 2 deg, the default of [init] heading_sigma_deg
  bool heading_from_magnetometer = false;    // coarse heading and updates from the magnetometer
  double declination_rad = 0.0;
  bool has_baro = false;
  double min_course_speed_mps = 3.0;  // in-motion start: GNSS course as the heading above this speed
  StoredCalibration calibration;      // the filter's starting calibration (the state file's)
};

class InsNavigator final : public Navigator {
 public:
  explicit InsNavigator(const InsNavigatorConfig& config);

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

  [[nodiscard]] const nav::Ekf& ekf() const noexcept { return ekf_; }

 private:
  void initialize(double t_s, const nav::StationaryStatus& rest);
  void initialize_in_motion(double t_s);
  // The start common to both: height sigma, baro bias, stored calibration.
  void start_filter(double t_s, nav::EkfInitialState& init);
  void note(const nav::UpdateResult& r, std::uint8_t rejected_event);

  InsNavigatorConfig config_;
  nav::Ekf ekf_;
  nav::StationaryDetector detector_;
  nav::WheelOdometer odometer_;
  nav::OdometryOutput odo_{};
  bool have_odo_ = false;
  double wheels_moving_at_s_ = -1e9;
  double max_wheel_mps_ = 0.0;
  nav::Gear gear_ = nav::Gear::kUnknown;
  std::optional<double> steering_rad_;
  double last_imu_t_s_ = -1.0;
  double last_zupt_t_s_ = -1e9;
  bool stationary_ = false;
  bool moved_ = false;
  std::optional<nav::Geodetic> fix_;
  double fix_t_s_ = -1e9;
  std::optional<nav::Vec3> fix_velocity_;
  double fix_velocity_sigma_mps_ = 0.0;
  double fix_sigma_height_m_ = 0.0;  // of the latest fix
  double last_gnss_t_s_ = -1e9;
  std::optional<double> baro_height_m_;
  std::optional<double> mag_heading_rad_;
  double start_t_s_ = 0.0;
  double distance_m_ = 0.0;
  double last_wheel_t_s_ = -1.0;
  SensorUse used_;
  std::uint8_t timed_out_ = 0;
  std::uint8_t events_ = 0;
};

}  // namespace navgw::gw
