// The dead-reckoning navigator (navigation.mode = "dead_reckoning"): wheel odometry with turn
// compensation, heading from the gyro (full IMU or the ESC's yaw rate) with its bias learned at
// standstill and optionally against differential odometry while driving, levelling at rest, barometric
// height, and a known initial pose. All physics comes from nav/; this class wires it to measurements.
//
// Accuracy model (1 sigma, reported in the Solution): heading sigma grows from its initial value with the
// residual gyro bias, sigma_psi(t) = sqrt(sigma_psi0^2 + (sigma_b t)^2 + ARW^2 t); the horizontal position
// sigma grows with the distance travelled as sqrt((sigma_s D)^2 + (sum |ds| sigma_psi)^2) — the along-track
// scale-factor and cross-track heading terms of the course's dead-reckoning error budget (the heading error
// is correlated from step to step, hence the linear sum) — reported as north = east = sigma_h / sqrt 2.
#pragma once

#include <memory>
#include <optional>

#include "navgw/fusion/navigator.hpp"
#include "navgw/nav/alignment.hpp"
#include "navgw/nav/baro.hpp"
#include "navgw/nav/dead_reckoning.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/odometry_gyro_bias.hpp"

namespace navgw::gw {

enum class RateSource : std::uint8_t { kNone, kImu, kEsc };

struct DrNavigatorConfig {
  nav::OdometryConfig odometry;
  double speed_scale = 1.0;  // converts the wheel signal unit to the odometer's input unit
  nav::HeadingSource heading = nav::HeadingSource::kGyro;
  RateSource rate_source = RateSource::kNone;
  bool standstill_bias = true;
  bool odometry_bias = false;
  bool has_baro = false;
  bool baro_height_change_only = false;
  std::optional<double> baro_qnh_pa;  // QNH mode
  bool baro_standard = false;
  double declination_rad = 0.0;
  // Initial pose; nullopt: wait for the first GNSS fix.
  std::optional<nav::Geodetic> initial_position;
  double initial_heading_rad = 0.0;
  // Accuracy model.
  double initial_heading_sigma_rad = 0.035;  // 2 deg, the default of [init] heading_sigma_deg
  double gyro_bias_sigma_radps = 1.7e-3;     // 0.1 deg/s before any calibration
  double gyro_arw_radps_per_rthz = 1.0e-3;   // yaw-rate noise density (ESC class)
  double odometer_scale_sigma = 0.01;        // 1 % tyre radius uncertainty
  double max_position_sigma_m = 50.0;        // position invalid beyond this
  double standstill_min_s = 1.0;             // rest needed before a bias estimate is taken
};

class DeadReckoningNavigator final : public Navigator {
 public:
  explicit DeadReckoningNavigator(const DrNavigatorConfig& config);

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

  // Restarts dead reckoning at another navigator's solution (position, heading, and their 1-sigma
  // accuracies as the start of the error budget), as of its time: FallbackNavigator's hand-over from an
  // invalid filter. The distance restarts at 0.
  void continue_from(const Solution& s);

 private:
  void start(double t_s, const nav::Geodetic& position, double heading_rad);
  void rate_sample(double t_s, const nav::Vec3& omega_radps, bool full_triad);
  void step_dr(double t_s, const std::optional<nav::Vec3>& omega_nb, std::optional<double> yaw_rate);
  void update_standstill(double t_s, bool stationary, const nav::Vec3& omega_radps);
  [[nodiscard]] double bias_sigma_radps() const noexcept;
  [[nodiscard]] double heading_sigma_rad(double t_s) const noexcept;

  DrNavigatorConfig config_;
  nav::WheelOdometer odometer_;
  nav::OdometryOutput odo_{};
  bool have_odo_ = false;
  double odo_t_s_ = 0.0;
  nav::Gear gear_ = nav::Gear::kUnknown;
  std::optional<double> steering_rad_;
  std::optional<nav::DeadReckoner> dr_;
  nav::Geodetic origin_{};
  double t_start_s_ = 0.0;
  double t_last_s_ = 0.0;

  // Rates (vehicle frame), bias and its sources.
  nav::Vec3 omega_radps_ = nav::Vec3::Zero();  // latest, bias-corrected
  nav::Vec3 f_mps2_ = nav::Vec3::Zero();
  nav::Vec3 gyro_bias_radps_ = nav::Vec3::Zero();
  std::optional<double> bias_sigma_from_rest_radps_;
  double bias_time_s_ = 0.0;  // when the bias was last estimated
  nav::StationaryDetector detector_;
  nav::GyroBiasAtRest at_rest_;
  double rest_since_s_ = -1.0;
  bool stationary_ = false;
  nav::OdometryGyroBiasEstimator odo_bias_;
  double last_rate_t_s_ = -1.0;
  nav::LevelAttitude level_{};
  bool levelled_ = false;

  // Height.
  nav::BarometricAltimeter altimeter_;
  bool baro_calibrated_ = false;
  std::optional<double> baro_height_m_;
  std::optional<double> mag_heading_rad_;

  // Accuracy bookkeeping.
  double initial_heading_sigma_rad_;       // at the start of dead reckoning
  double initial_position_sigma_m_ = 0.0;  // horizontal, at the start
  double cross_track_sigma_m_ = 0.0;       // sum |ds| sigma_psi
  double distance_abs_m_ = 0.0;
  double last_distance_m_ = 0.0;

  SensorUse used_;
  std::uint8_t timed_out_ = 0;
  std::uint8_t events_ = 0;
};

}  // namespace navgw::gw
