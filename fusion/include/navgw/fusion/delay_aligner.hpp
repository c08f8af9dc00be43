// Sensors with latency (inputs.<sensor>.delay_s): a frame that arrives at t describes the time t - delay.
// Fusing it on arrival would pair, say, a wheel speed of 60 ms ago with the IMU's present, so that every
// acceleration shows up as an odometer error. DelayAlignedNavigator puts the navigator on a fusion time
// horizon delayed by the largest configured latency H (the scheme of PX4 EKF2's delayed fusion horizon):
// every input is queued at its measurement time and handed to the navigator in measurement-time order
// once the arrivals have reached that time + H, so each measurement is fused after exactly the IMU samples
// that precede it. The solution, H old, is then brought forward to the present by extrapolating it with
// its own velocity, specific force and angular rate (extrapolate_solution): over the H <= 1 s a latency
// can be, the extrapolation's error (the change of acceleration over H, times H^2 / 2) is far below the
// navigation accuracy. The GNSS receiver's latency is compensated inside the navigators (GnssSample's
// age_s) and does not set H.
#pragma once

#include <cstdint>
#include <memory>
#include <variant>
#include <vector>

#include "navgw/fusion/navigator.hpp"

namespace navgw::gw {

// The latencies of the inputs other than GNSS, s.
struct InputDelays {
  double imu_s = 0.0, esc_s = 0.0, wheels_s = 0.0, gear_s = 0.0, steering_s = 0.0, baro_s = 0.0,
         magnetometer_s = 0.0;
  // H: the largest of them.
  [[nodiscard]] double horizon_s() const noexcept;
  // The latency of a measurement's sensor (0 for GNSS, whose latency the navigators compensate, and for
  // the timeouts, which describe the moment they are reported).
  [[nodiscard]] double of(const Measurement& measurement) const noexcept;
};

// Moves a solution dt_s forward in time: position with its NED velocity (Groves (2013) eq. 2.111), velocity
// with the specific force resolved in NED plus gravity (the Coriolis term, < 2e-3 m/s^2, neglected),
// attitude with the Euler-angle rates of its vehicle-frame angular rate (roll-pitch-yaw kinematics),
// distance with its speed. Accuracies are left as they are.
void extrapolate_solution(Solution& s, double dt_s) noexcept;

class DelayAlignedNavigator final : public Navigator {
 public:
  DelayAlignedNavigator(std::unique_ptr<Navigator> inner, const InputDelays& delays);

  void update(const Measurement& measurement) override;
  // The inner navigator's solution for t_s - H, extrapolated by H.
  void fill(double t_s, Solution& out) const override;

  [[nodiscard]] double horizon_s() const noexcept { return horizon_s_; }
  // Inputs waiting for the horizon.
  [[nodiscard]] std::size_t queued() const noexcept { return heap_.size(); }

 private:
  struct Queued {
    double t_s;           // measurement time
    std::uint64_t order;  // arrival order: equal times leave in it
    Measurement measurement;
  };

  std::unique_ptr<Navigator> inner_;
  InputDelays delays_;
  double horizon_s_;
  std::vector<Queued> heap_;  // a min-heap on (t_s, order)
  std::uint64_t arrivals_ = 0;
};

}  // namespace navgw::gw
