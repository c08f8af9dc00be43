// The vehicle inputs every navigator takes the same way, in one component that each navigator holds:
// the wheel odometer with the gear (a tick counter's direction signals meaning reverse) and the steering
// angle, the travelled distance, when the wheels last moved, the GNSS outcome, the sensor-use, timeout
// and event bits of the status frame, and the filters' mode decision.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <variant>

#include "navgw/fusion/measurement.hpp"
#include "navgw/fusion/navigator.hpp"
#include "navgw/fusion/solution.hpp"
#include "navgw/nav/kalman.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/sample_interval.hpp"

namespace navgw::gw {

class VehicleInputs {
 public:
  explicit VehicleInputs(const nav::OdometryConfig& odometry, const nav::SampleIntervalConfig& intervals = {})
      : config_(odometry), odometer_(odometry) {
    intervals_.fill(nav::SampleInterval(intervals));
  }

  // A navigator's update(), with the time rule of nav/sample_interval.hpp for every sensor: a sample not
  // after its sensor's previous one is dropped and counted; a gap in the wheel samples restarts the
  // odometer (no distance across it); a gap in the samples the navigator integrates (its
  // propagation_sensor()) is bridged by navigator.bridge(t_s, gap_s) before the sample is taken, and when
  // that held a solution through it, the discontinuity is flagged. The gear, the steering angle and the
  // timeouts are taken here, every other measurement goes to navigator.on(sample).
  template <class NavigatorT>
  void dispatch(const Measurement& measurement, NavigatorT& navigator) {
    std::visit(
        [&](const auto& sample) {
          using T = std::decay_t<decltype(sample)>;
          if constexpr (std::is_same_v<T, SensorTimeouts>) {
            on(sample);
          } else {
            const std::uint8_t sensor = sensor_of<T>();
            const nav::IntervalKind kind = interval(sensor).next(sample.t_s);
            if (kind == nav::IntervalKind::kNotIncreasing) {
              ++time_faults_.out_of_order;
              return;
            }
            if (kind == nav::IntervalKind::kGap) {
              ++time_faults_.gaps;
              if (sensor == kSensorWheels) odometer_.reset();
              if (sensor == navigator.propagation_sensor() &&
                  navigator.bridge(sample.t_s, interval(sensor).dt_s())) {
                ++time_faults_.bridged;
                bridged_at_s_ = sample.t_s;
                time_faults_.last_gap_s = interval(sensor).dt_s();
              }
            }
            if constexpr (std::is_same_v<T, GearSample> || std::is_same_v<T, SteeringSample>) {
              on(sample);
            } else {
              navigator.on(sample);
            }
          }
        },
        measurement);
  }
  // The learned cycle of a sensor's samples (SensorBit; 0 until learned), and the time rule's bound.
  [[nodiscard]] double cycle_s(std::uint8_t sensor) const noexcept {
    return intervals_[sensor_index(sensor)].cycle_s();
  }
  [[nodiscard]] double gap_bound_s(std::uint8_t sensor) const noexcept {
    return intervals_[sensor_index(sensor)].bound_s();
  }

  void on(const GearSample& s) noexcept {
    gear_ = s.gear;
    used_.mark(kSensorGear, s.t_s);
  }
  void on(const SteeringSample& s) noexcept {
    steering_rad_ = s.road_wheel_angle_rad;
    used_.mark(kSensorSteering, s.t_s);
  }
  void on(const SensorTimeouts& s) noexcept { timed_out_ = s.timed_out; }

  // The odometer's input from a wheel sample, with the latest gear and steering angle: a wheel whose
  // direction signal says backwards has its speed negated; on a tick counter (magnitudes, whose sign the
  // gear gives) any backwards signal means reverse. The navigator adds its rates and attitude.
  [[nodiscard]] nav::OdometryInput odometry_input(const WheelSample& sample) const noexcept;

  // Runs the odometer on `in` (of the sample at in.t_s). False, with nothing changed, when the time did
  // not increase; else the odometry, the distance, the wheels' last motion and the slip event follow it.
  bool update_odometer(const nav::OdometryInput& in);

  [[nodiscard]] const nav::OdometryOutput& odometry() const noexcept { return odo_; }
  [[nodiscard]] bool have_odometry() const noexcept { return have_odo_; }  // the latest output is usable
  [[nodiscard]] double odometer_speed_mps() const noexcept { return have_odo_ ? odo_.speed_mps : 0.0; }
  [[nodiscard]] double max_wheel_speed_mps() const noexcept { return max_wheel_mps_; }  // of the latest
  // No wheel has turned for longer than the time a standstill needs (kWheelsAtRestS).
  [[nodiscard]] bool wheels_silent(double t_s) const noexcept {
    return t_s - wheels_moving_at_s_ > kWheelsAtRestS;
  }

  void mark_used(std::uint8_t sensor_bit, double t_s) noexcept { used_.mark(sensor_bit, t_s); }
  void set_event(std::uint8_t bit, bool on) noexcept { gw::set_event(events_, bit, on); }
  // A filter update's outcome: its rejection event follows the latest update.
  void note(const nav::UpdateResult& r, std::uint8_t rejected_event) noexcept {
    set_event(rejected_event, r.rejected > 0);
  }
  // A fix's outcome: the rejection event, and the time GNSS was last used (also for the USED bit).
  void note_gnss(double t_s, const GnssOutcome& outcome) noexcept;
  [[nodiscard]] std::uint8_t timed_out() const noexcept { return timed_out_; }

  // The status part of a solution: the timed-out, event and used bits, the time faults.
  void fill_status(double t_s, Solution& out) const noexcept;
  // A filter's speed and distance: the odometer's, scaled by its estimated scale error (the wheel speed is
  // multiplied by 1 + odo_scale_error).
  void fill_odometry(double odo_scale_error, Solution& out) const noexcept;
  // Time since the latest GNSS aiding, or since the start without any.
  [[nodiscard]] double dead_reckoning_s(double t_s, double start_t_s) const noexcept;
  // A filter's mode: invalid when its output must not be used, aligning until the vehicle first moves,
  // navigating with GNSS used within kUsedHoldS, dead reckoning otherwise.
  [[nodiscard]] NavMode filter_mode(double t_s, bool usable, bool moved) const noexcept;

 private:
  static constexpr double kWheelsAtRestS = 1.0;  // wheels silent this long before a standstill is declared

  template <class T>
  static constexpr std::uint8_t sensor_of() noexcept {
    if constexpr (std::is_same_v<T, nav::ImuSample>) return kSensorImu;
    if constexpr (std::is_same_v<T, EscSample>) return kSensorEsc;
    if constexpr (std::is_same_v<T, WheelSample>) return kSensorWheels;
    if constexpr (std::is_same_v<T, BaroSample>) return kSensorBaro;
    if constexpr (std::is_same_v<T, MagSample>) return kSensorMag;
    if constexpr (std::is_same_v<T, GnssSample>) return kSensorGnss;
    if constexpr (std::is_same_v<T, GearSample>) return kSensorGear;
    if constexpr (std::is_same_v<T, SteeringSample>) return kSensorSteering;
  }
  static std::size_t sensor_index(std::uint8_t sensor) noexcept {
    return static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(sensor)));
  }
  nav::SampleInterval& interval(std::uint8_t sensor) noexcept { return intervals_[sensor_index(sensor)]; }

  nav::OdometryConfig config_;
  nav::WheelOdometer odometer_;
  nav::OdometryOutput odo_{};
  bool have_odo_ = false;
  double max_wheel_mps_ = 0.0;
  double wheels_moving_at_s_ = -1e9;
  double distance_m_ = 0.0;  // sum of the usable outputs' distances
  nav::Gear gear_ = nav::Gear::kUnknown;
  std::optional<double> steering_rad_;
  double last_gnss_t_s_ = -1e9;
  SensorUse used_;
  std::uint8_t timed_out_ = 0;
  std::uint8_t events_ = 0;
  std::array<nav::SampleInterval, 8> intervals_;  // per SensorBit position
  TimeFaults time_faults_;
  double bridged_at_s_ = -1e9;  // when the latest gap was bridged (TIME_DISCONTINUITY)
};

}  // namespace navgw::gw
