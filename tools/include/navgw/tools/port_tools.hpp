// The work behind `navgw port listen|send|demo` (cli_port.cpp wires it to CLI11): a SocketCAN port
// (socketcan_port.hpp) from the command line. Each function opens its sockets, runs a Boost.Asio loop until
// it is done and writes what it reports to the streams given (received frames and the demo's report to
// `out`, health events and the ports' counters to `err`). Socket failures throw std::system_error naming
// the interface; the CLI decides the exit status from the returned figures.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "navgw/can/frame.hpp"
#include "navgw/can/id_filter.hpp"
#include "navgw/gateway/can_port.hpp"

namespace navgw::gw {

struct ListenOptions {
  std::string interface;
  std::optional<std::vector<can::IdFilter>> filters;  // nullopt: every frame
  std::uint64_t count = 0;                            // stop after this many frames; 0: no limit
  double timeout_s = 0.0;                             // stop after this many seconds; 0: no limit
  bool classic_only = false;                          // no CAN FD reception
};

// Prints each received frame as a candump -L line on `out` (flushed per line) until `count` frames, the
// timeout, SIGINT or SIGTERM; then the port's counters on `err`. Returns the frames received.
[[nodiscard]] std::uint64_t listen_on_port(const ListenOptions& options, std::FILE* out, std::FILE* err);

// Sends the frames, given in can-utils syntax (123#DEAD, 123##1..., 123#R) and all parsed first, in order
// and `interval_ms` apart, lets queued retries finish and prints the port's counters on `err`. Throws
// InputError "frame 'TEXT': <problem> at column N" for a frame that does not parse, std::runtime_error
// "INTERFACE: cannot send 'TEXT'" if the socket refuses one. Returns the counters (tx_dropped: frames given
// up after the retry budget).
PortCounters send_on_port(const std::string& interface, const std::vector<std::string>& frames,
                          double interval_ms, std::FILE* err);

struct PortDemoResult {
  bool passed = false;  // every wanted frame arrived, nothing unwanted passed, no kernel drops
  int unexpected = 0;   // frames received that the filters should have kept out
};

// The self-checking demo: `cycles` transmissions at `rate_hz` of a vehicle-like traffic mix (classic
// 11-bit, J1939-style 29-bit, CAN FD, plus ids the receiver has not asked for, two of which share the low
// bits of wanted ids) through the kernel, received by a second socket with exact-id kernel filters. Prints
// the first `show` received frames with their send-to-receive-stamp latency, a table of sent and received
// per stream and the latency percentiles on `out`, both ports' counters on `err`.
[[nodiscard]] PortDemoResult run_port_demo(const std::string& interface, int cycles, double rate_hz, int show,
                                           std::FILE* out, std::FILE* err);

}  // namespace navgw::gw
