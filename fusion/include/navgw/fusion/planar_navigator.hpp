// The planar filter navigator (navigation.mode = "ins" with an ESC cluster and no six-axis IMU): the
// planar Kalman filter of nav/planar_ekf.hpp driven by the ESC yaw rate and the wheel odometer, aided by
// GNSS position and velocity, the differential-odometry yaw rate of the rear axle, the zero angular rate
// at standstill and, when configured, the magnetic heading. The height is carried: the barometer's
// height change from the start, else the GNSS height, else the initial height.
//
// Life cycle: the filter starts once a position (configured, or the first GNSS fix) and a heading
// (configured, the magnetometer, or the GNSS course at speed) are known. Mode: kInitialising before that,
// kAligning until the vehicle first moves, kNavigating with GNSS used in the last 3 s, kCoasting
// otherwise, kInvalid on a numerical fault or a yaw-rate timeout.
#pragma once

#include <optional>

#include "navgw/fusion/navigator.hpp"
#include "navgw/fusion/vehicle_inputs.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/planar_ekf.hpp"

namespace navgw::gw {

struct PlanarNavigatorConfig {
  CommonNavigatorConfig common;  // initial_heading_rad nullopt: magnetometer or GNSS course
  nav::PlanarEkfConfig ekf;
  double initial_position_sigma_m = 10.0;
  double min_course_speed_mps = 3.0;  // GNSS course used as the initial heading above this speed
};

class PlanarNavigator final : public Navigator {
 public:
  explicit PlanarNavigator(const PlanarNavigatorConfig& config);

  void update(const Measurement& measurement) override;
  void fill(double t_s, Solution& out) const override;

  [[nodiscard]] const nav::PlanarEkf& ekf() const noexcept { return ekf_; }

 private:
  friend class VehicleInputs;  // dispatch() hands the samples to on() and gaps to bridge()
  [[nodiscard]] static constexpr std::uint8_t propagation_sensor() noexcept { return kSensorEsc; }
  // A gap of gap_s in the ESC's samples, ending at t_s: the filter holds its state through it
  // (nav::PlanarEkf::bridge_gap). True when the filter was running.
  bool bridge(double t_s, double gap_s);
  // The prediction to t_s on the held yaw rate, as long as that is current (within the ESC's gap bound);
  // past it the filter waits for the ESC, whose return bridges the gap.
  void predict_to(double t_s);
  void on(const nav::ImuSample&) {}  // the planar filter runs on the ESC's yaw rate
  void on(const EscSample& sample);
  void on(const WheelSample& sample);
  void on(const BaroSample& sample);
  void on(const MagSample& sample);
  void on(const GnssSample& sample);

  void try_initialize(double t_s);

  PlanarNavigatorConfig config_;
  nav::PlanarEkf ekf_;
  VehicleInputs inputs_;
  double yaw_rate_radps_ = 0.0;  // latest raw ESC yaw rate
  double yaw_rate_t_s_ = 0.0;    // ... its time
  bool have_yaw_rate_ = false;
  std::optional<double> accel_x_mps2_, accel_y_mps2_;
  bool stationary_ = false;
  bool moved_ = false;
  std::optional<nav::Geodetic> fix_;
  std::optional<double> course_rad_;  // GNSS course of the latest fix at speed
  double course_sigma_rad_ = 0.0;
  double fix_sigma_horizontal_m_ = 0.0;
  double fix_sigma_vertical_m_ = 0.0;
  std::optional<double> baro_height_m_;
  std::optional<double> baro_offset_m_;  // baro height minus the filter's height at the start
  std::optional<double> mag_heading_rad_;
  double height_m_ = 0.0;
  bool height_known_ = false;
  bool gnss_height_ = false;  // the height follows GNSS (no barometer)
  double start_height_sigma_m_ = 0.0;
  double start_t_s_ = 0.0;
};

}  // namespace navgw::gw
