// The INS navigator (navigation.mode = "ins"): the error-state EKF of nav/ekf.hpp on a full 6-axis IMU,
// aided by wheel odometry (forward speed + non-holonomic constraints), ZUPT/ZARU at standstill,
// barometric height, magnetic heading and GNSS. A car's ESC cluster (yaw rate + two accelerations) is not
// enough for the 3-D mechanization: with only an ESC the planar filter (planar_navigator.hpp) runs instead,
// and this navigator only marks ESC samples as seen. The gateway's make_navigator() (navigator_factory.hpp)
// puts dead reckoning behind it (fallback_navigator.hpp).
//
// Life cycle: the filter starts at the first standstill (stationary detector and wheels agree) once a
// position is known (configured, or the latest GNSS fix): coarse levelling from the mean specific force,
// heading from the magnetometer when configured, else from the configuration; fine alignment follows in
// the filter (ZUPT/ZARU at rest, GNSS velocity when driving). A vehicle that is already moving starts from
// a GNSS fix with velocity instead: heading from the GNSS course, level from the specific force. Mode:
// kInitialising before that, kAligning while at rest before the first motion, kNavigating with GNSS used in
// the last 3 s, kCoasting otherwise, kInvalid on a numerical fault or an IMU timeout.
#pragma once

#include <array>
#include <optional>

#include "navgw/fusion/navigator.hpp"
#include "navgw/fusion/vehicle_inputs.hpp"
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
  CommonNavigatorConfig common;  // initial_heading_rad nullopt: north, unless the magnetometer gives it
  nav::EkfConfig ekf;
  double min_course_speed_mps = 3.0;  // in-motion start: GNSS course as the heading above this speed
};

class InsNavigator final : public Navigator {
 public:
  explicit InsNavigator(const InsNavigatorConfig& config);

  void update(const Measurement& measurement) override;
  void fill(double t_s, Solution& out) const override;

  [[nodiscard]] const nav::Ekf& ekf() const noexcept { return ekf_; }

 private:
  friend class VehicleInputs;  // dispatch() hands the samples to on() and gaps to bridge()
  [[nodiscard]] static constexpr std::uint8_t propagation_sensor() noexcept { return kSensorImu; }
  // A gap of gap_s in the IMU's samples, ending at t_s. A short one (heading growth up to
  // kMaxCarriedHeadingRad) the filter holds its state through (nav::Ekf::bridge_gap) up to one IMU cycle
  // before t_s, and the sample at t_s integrates that cycle. After a longer one the vehicle may have turned
  // further than the linearised error model carries: the filter starts again (at the next standstill, or
  // in motion from a GNSS course) from the held position with its accuracy grown through the gap, the
  // sensor-error estimates kept; dead reckoning covers meanwhile (FallbackNavigator). True when the filter
  // was running.
  bool bridge(double t_s, double gap_s);
  void on(const nav::ImuSample& sample);
  void on(const EscSample& sample);
  void on(const WheelSample& sample);
  void on(const BaroSample& sample);
  void on(const MagSample& sample);
  void on(const GnssSample& sample);

  void initialize(double t_s, const nav::StationaryStatus& rest);
  void initialize_in_motion(double t_s);
  // The start common to both: height sigma, baro bias, stored calibration (after a gap: the held one's,
  // and with held_position the held position's accuracy).
  void start_filter(double t_s, nav::EkfInitialState& init, bool held_position);

  InsNavigatorConfig config_;
  nav::Ekf ekf_;
  nav::StationaryDetector detector_;
  VehicleInputs inputs_;
  double last_imu_t_s_ = -1.0;
  double last_zupt_t_s_ = -1e9;
  bool stationary_ = false;
  bool moved_ = false;
  std::optional<nav::Geodetic> fix_;
  double fix_t_s_ = -1e9;
  std::optional<nav::Vec3> fix_velocity_;
  double fix_velocity_sigma_mps_ = 0.0;
  double fix_sigma_height_m_ = 0.0;  // of the latest fix
  std::optional<double> baro_height_m_;
  std::optional<double> mag_heading_rad_;
  double start_t_s_ = 0.0;
  // What a restart after a gap starts from (bridge()).
  struct Restart {
    nav::Geodetic position;
    double sigma_horizontal_m = 0.0;
    double sigma_height_m = 0.0;
    double heading_rad = 0.0;
    double sigma_heading_rad = 0.0;
    nav::EkfState calibration;  // the bias, scale and mounting estimates
  };
  std::optional<Restart> restart_;
};

}  // namespace navgw::gw
