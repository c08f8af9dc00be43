// The quantity behind each signal name of the navigation output (dbc/nav_output.dbc, or a user's variant
// that keeps its signal names): how the output scheduler reads it from a Solution, and how a consumer
// (SolutionDecoder) writes a decoded value back. One table serves both directions, so the publisher and
// the consumer cannot disagree on a name, unit or scale. Units are the DBC's: degrees for latitude,
// longitude and gyro biases, radians for attitude, metres, m/s, m/s², seconds.
#pragma once

#include <cstdint>
#include <string_view>

#include "navgw/fusion/solution.hpp"

namespace navgw::gw {

// What the live output port observed (OutputLink, `navgw run`); zero in a replay, which has no bus.
struct LinkDiagnostics {
  std::uint64_t tx_dropped = 0;      // frames not sent: given up on a full queue or refused by the kernel
  std::uint64_t foreign_frames = 0;  // frames on navgw's output ids that navgw did not send
  bool foreign_transmitter = false;  // one of them within the hold time (3 s)
};

// Counters the diagnostics frames (NAV_DIAGNOSTICS, NAV_EVENTS) publish.
struct OutputDiagnostics {
  std::uint64_t rejected_checksum = 0;
  std::uint64_t rejected_counter = 0;
  std::uint64_t rejected_length = 0;
  std::uint64_t rejected_range = 0;
  LinkDiagnostics link;
  std::uint64_t clock_steps = 0;  // wall-clock steps the live receive path detected (NAV_EVENTS)
  double wall_offset_s = 0.0;     // wall clock minus the sensor time base (receive_clock.hpp); 0 in replay
};

struct OutputQuantity {
  std::string_view name;
  // The value published in the slot at slot_s (seconds of the sensor time base).
  double (*get)(const Solution& solution, const OutputDiagnostics& diagnostics, double slot_s);
  // Stores a decoded value into the solution; nullptr for what a Solution does not hold (the diagnostics
  // counters, SOLUTION_TIME, which the decoder keeps itself) or what cannot be inverted (VELOCITY_ACCURACY,
  // a root-sum-square of three sigmas).
  void (*set)(Solution& solution, double value);
};

// nullptr for a name navgw does not publish.
[[nodiscard]] const OutputQuantity* find_output_quantity(std::string_view name) noexcept;

}  // namespace navgw::gw
