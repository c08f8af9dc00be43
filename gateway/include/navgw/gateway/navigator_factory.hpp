// The navigator factory: the only code that turns the gateway configuration (config.hpp) into the
// navigators' configurations (fusion/). Geometry, units, the initial pose and the IMU grade's tuning are
// translated here, once.
#pragma once

#include <memory>

#include "navgw/fusion/delay_aligner.hpp"
#include "navgw/fusion/dr_navigator.hpp"
#include "navgw/fusion/navigator.hpp"
#include "navgw/gateway/config.hpp"

namespace navgw::gw {

// The wheel odometer a configuration describes ([vehicle], [inputs.wheels]).
[[nodiscard]] nav::OdometryConfig odometer_from(const Config& config);

// The factor from the wheel signal's unit to SI, the odometer's input unit (m/s, or rad/s for angular
// speeds; tick counters are not scaled).
[[nodiscard]] double wheel_speed_si_scale(const WheelsConfig& wheels) noexcept;

// The navigator navigation.mode asks for: DeadReckoningNavigator, or a filter (InsNavigator on a six-axis
// IMU, PlanarNavigator on an ESC cluster) with dead reckoning behind it (FallbackNavigator).
[[nodiscard]] std::unique_ptr<Navigator> make_navigator(const Config& config);

// The dead-reckoning navigator's configuration (geometry, units, init pose).
[[nodiscard]] DrNavigatorConfig dr_config_from(const Config& config);

// The latencies of the inputs other than GNSS (inputs.<sensor>.delay_s).
[[nodiscard]] InputDelays input_delays_from(const Config& config) noexcept;

// The navigator the configuration asks for, on a delayed fusion horizon when any input has a latency.
[[nodiscard]] std::unique_ptr<Navigator> with_delay_alignment(std::unique_ptr<Navigator> navigator,
                                                              const Config& config);

}  // namespace navgw::gw
