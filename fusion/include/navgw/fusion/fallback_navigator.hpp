// The Kalman filter with dead reckoning behind it (navigation.mode = "ins", and "auto" with the filter's
// sensors): both navigators see every input; the solution is the filter's while it is usable (not
// invalid, position and heading valid) and dead reckoning's when it is not — a numerical fault, a
// covariance beyond navigation.max_position_sigma_m, a filter that has not started (before its first
// standstill, or with no GNSS fix to start in motion; dead reckoning then publishes from its own start,
// the configured pose or the first fix, as soon as it has one). At the hand-over the dead reckoning restarts
// from the filter's last usable solution, extrapolated to the hand-over time, with that solution's accuracies
// as the start of its error budget and the distance carried on; the filter's solution returns as soon as it
// is usable again. NAV_INTEGRITY FILTER_KIND says which navigator the published solution comes from.
#pragma once

#include <cstdint>
#include <memory>

#include "navgw/fusion/dr_navigator.hpp"
#include "navgw/fusion/navigator.hpp"

namespace navgw::gw {

class FallbackNavigator final : public Navigator {
 public:
  FallbackNavigator(std::unique_ptr<Navigator> filter,
                    std::unique_ptr<DeadReckoningNavigator> dead_reckoning);

  void update(const Measurement& measurement) override;
  void fill(double t_s, Solution& out) const override;

  // The published solution comes from dead reckoning.
  [[nodiscard]] bool falling_back() const noexcept { return falling_back_; }
  // Hand-overs from the filter to dead reckoning so far.
  [[nodiscard]] std::uint32_t fallbacks() const noexcept { return fallbacks_; }

  // What counts as a usable solution.
  [[nodiscard]] static bool usable(const Solution& s) noexcept;

 private:
  // The decision, at most every kCheckIntervalS of input time.
  void check(double t_s);

  std::unique_ptr<Navigator> filter_;
  std::unique_ptr<DeadReckoningNavigator> dr_;
  bool falling_back_ = false;
  bool have_usable_ = false;
  Solution last_usable_;            // the filter's latest usable solution
  double last_usable_t_s_ = 0.0;    // its time
  double distance_offset_m_ = 0.0;  // added to dead reckoning's distance after a hand-over
  double next_check_s_ = -1e300;
  std::uint8_t timed_out_ = 0;  // the latest SensorTimeouts bits
  std::uint32_t fallbacks_ = 0;
};

}  // namespace navgw::gw
