// `navgw run`: the live gateway. One Boost.Asio event loop on one thread serves every bus: SocketCAN
// ports with kernel filters for the mapped ids, the pipeline (pipeline.hpp), a timer for the output slots
// on the kernel's receive clock (CLOCK_REALTIME, the clock of SO_TIMESTAMPNS) with its steps removed
// (receive_clock.hpp: the physics never see a step), SIGINT/SIGTERM for a clean
// shutdown, systemd notification (READY, WATCHDOG, STATUS) when started by systemd, and a periodic log line
// of the counters. Interfaces that go down, disappear or report bus-off are reported and reopened by the
// ports; the loop never exits for them. The output bus goes through an OutputLink (output_link.hpp): send
// failures and another transmitter on the output ids are logged at a bounded rate and published.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "navgw/fusion/solution.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"

namespace navgw::gw {

struct RunOptions {
  std::optional<double> duration_s;  // stop after this long (tests, measurements); nullopt: until a signal
};

// Runs until SIGINT/SIGTERM (or the duration). Returns the process exit status.
int run_daemon(Config config, const RunOptions& options);

// What the SocketCAN ports of all buses did, summed: the transmit side of the health line.
struct PortTotals {
  std::uint64_t rx_kernel_drops = 0;
  std::uint64_t tx_sent = 0;     // frames the kernel accepted
  std::uint64_t tx_dropped = 0;  // frames given up on a full transmit queue
  std::uint64_t tx_failed = 0;   // frames the kernel refused (e.g. link down)
};

// The periodic health log line of `navgw run`: the pipeline's counters in the words of
// describe_frame_use/describe_rejections, the ports' totals and the mode by its NAV_MODE label, e.g.
// "rx 120 frames (100 decoded, 0 unknown id, 20 unmapped); rejected: 0 checksum, ...; mode navigating".
[[nodiscard]] std::string health_line(const PipelineCounters& counters, const PortTotals& ports,
                                      NavMode mode);

// The period of the systemd watchdog notifications (WATCHDOG=1): `configured_s` (health.watchdog_interval_s)
// when positive, else half of systemd's watchdog period `systemd_usec` (WATCHDOG_USEC, the unit's
// WatchdogSec; 0 when the service has none), the margin sd_watchdog_enabled(3) recommends; nullopt: no
// notifications. Within [1 us, 1e15 us]: the timer neither spins nor overflows.
[[nodiscard]] std::optional<std::chrono::microseconds> watchdog_interval(double configured_s,
                                                                         std::uint64_t systemd_usec) noexcept;

}  // namespace navgw::gw
