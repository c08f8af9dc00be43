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
#include "navgw/fusion/vehicle_inputs.hpp"
#include "navgw/nav/alignment.hpp"
#include "navgw/nav/baro.hpp"
#include "navgw/nav/dead_reckoning.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/odometry_gyro_bias.hpp"

namespace navgw::gw {

enum class RateSource : std::uint8_t { kNone, kImu, kEsc };

struct DrNavigatorConfig {
  // The start (nullopt position: wait for the first GNSS fix; nullopt heading: north, or the fix's course),
  // the heading source, the barometer. The stored calibration is the filters' only.
  CommonNavigatorConfig common;
  RateSource rate_source = RateSource::kNone;
  bool standstill_bias = true;
  bool odometry_bias = false;
  bool baro_height_change_only = false;
  std::optional<double> baro_qnh_pa;  // QNH mode
  bool baro_standard = false;
  // Accuracy model.
  double gyro_bias_sigma_radps = 1.7e-3;    // 0.1 deg/s before any calibration
  double gyro_arw_radps_per_rthz = 1.0e-3;  // yaw-rate noise density (ESC class)
  double odometer_scale_sigma = 0.01;       // 1 % tyre radius uncertainty
  double standstill_min_s = 1.0;            // rest needed before a bias estimate is taken
};

class DeadReckoningNavigator final : public Navigator {
 public:
  explicit DeadReckoningNavigator(const DrNavigatorConfig& config);

  void update(const Measurement& measurement) override;
  void fill(double t_s, Solution& out) const override;

  // Restarts dead reckoning at t_s from another navigator's solution for that time (position, heading,
  // and their 1-sigma accuracies as the start of the error budget): FallbackNavigator's hand-over from an
  // unusable filter. The distance restarts at 0.
  void continue_from(double t_s, const Solution& s);

 private:
  friend class VehicleInputs;  // dispatch() hands the samples to on() and gaps to bridge()
  // The samples dead reckoning integrates: the rate source's, or the wheels' without one.
  [[nodiscard]] std::uint8_t propagation_sensor() const noexcept;
  // A gap of gap_s in them, ending at t_s: restarts at t_s from the solution before it, its accuracies
  // grown through the gap (grow_through_gap), the distance carried on. True when there was a solution.
  bool bridge(double t_s, double gap_s);
  void on(const nav::ImuSample& sample);
  void on(const EscSample& sample);
  void on(const WheelSample& sample);
  void on(const BaroSample& sample);
  void on(const MagSample& sample);
  void on(const GnssSample& sample);

  void start(double t_s, const nav::Geodetic& position, double heading_rad);
  void rate_sample(double t_s, const nav::Vec3& omega_radps, bool full_triad);
  void step_dr(double t_s, const std::optional<nav::Vec3>& omega_nb, std::optional<double> yaw_rate);
  void update_standstill(double t_s, bool stationary, const nav::Vec3& omega_radps);
  [[nodiscard]] double bias_sigma_radps() const noexcept;
  [[nodiscard]] double heading_sigma_rad(double t_s) const noexcept;

  DrNavigatorConfig config_;
  VehicleInputs inputs_;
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
  double distance_before_m_ = 0.0;  // travelled before the latest bridged gap
};

}  // namespace navgw::gw
