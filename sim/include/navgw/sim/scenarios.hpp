#pragma once
// Built-in simulator scenarios: segment trajectories of a passenger car (trajectory.hpp), each starting
// parked so that a navigation system can align before the vehicle moves.
//   urban    ~10 min city drive in Munich: 50 km/h streets, traffic lights, right and left turns at
//            junctions, a hill, a parking stop.
//   highway  ~10 min motorway drive: on-ramp to 120 km/h, gentle curves (R 800-1500 m), long grades.
//   parking  ~1.5 min manoeuvre: drive in, reverse into a bay with a turn, pull out.
//   figure8  figure-of-eight laps (R 15 m circles, both directions) at 15 km/h: a magnetometer swing and
//            a gyro scale-factor exercise.
#include <optional>
#include <span>
#include <string_view>

#include "navgw/sim/trajectory.hpp"

namespace navgw::nav {

[[nodiscard]] std::span<const std::string_view> builtin_scenario_names() noexcept;
// nullopt for an unknown name.
[[nodiscard]] std::optional<TrajectorySpec> builtin_scenario(std::string_view name);

}  // namespace navgw::nav
