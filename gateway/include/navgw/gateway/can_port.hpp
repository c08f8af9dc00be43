// The asynchronous CAN port: what the gateway's event loop talks to. One port is one bus. Implementations:
// SocketCanPort (the kernel's CAN_RAW sockets on Boost.Asio) and FakeCanPort (in-process, for tests).
//
// Contract of every implementation:
//  - start() arms asynchronous reception on the io_context the port was created with; handlers run on that
//    io_context's thread, never concurrently, and may call send() or close().
//  - Data frames go to the frame handler with their receive time; error frames and link changes go to the
//    health handler only, never to the frame handler (decoders must not see them).
//  - send() never blocks: it writes, queues for a bounded retry, or drops and counts.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <system_error>

#include "navgw/can/frame.hpp"

namespace navgw::gw {

enum class HealthKind : std::uint8_t {
  kErrorFrame,     // a controller/bus error frame (error_class, error_data)
  kInterfaceDown,  // the link went down (ENETDOWN on the socket or IFF_UP cleared)
  kInterfaceUp,    // the link is up again after kInterfaceDown
  kPortLost,       // the interface disappeared (ENODEV); the port reopens with backoff
  kReopened,       // the port reopened after kPortLost
  kReopenFailed,   // one reopen attempt failed (ec); the next one follows after the backoff
  kReceiveError,   // any other receive error (ec)
  kSendError,      // a write failed for a reason other than a full queue (ec); the frame was dropped
};

struct HealthEvent {
  HealthKind kind = HealthKind::kErrorFrame;
  std::int64_t t_ns = 0;          // CLOCK_REALTIME of the event (kernel time for error frames)
  std::uint32_t error_class = 0;  // CAN_ERR_* class bits of an error frame (linux/can/error.h)
  std::array<std::uint8_t, 8> error_data{};
  std::error_code ec;
};

// One line of text for logs: "vcan0: bus-off", "vcan0: interface down (Network is down)".
[[nodiscard]] std::string describe(const HealthEvent& event, std::string_view interface);

struct PortCounters {
  std::uint64_t rx_frames = 0;        // data frames delivered to the frame handler
  std::uint64_t rx_error_frames = 0;  // error frames delivered to the health handler
  std::uint64_t rx_kernel_drops = 0;  // frames the kernel dropped for this socket (SO_RXQ_OVFL, cumulative)
  std::uint64_t rx_errors = 0;        // failed receive calls
  std::uint64_t tx_frames = 0;        // frames written to the kernel
  std::uint64_t tx_retries = 0;       // write attempts that found the queue full (ENOBUFS/EAGAIN)
  std::uint64_t tx_dropped = 0;       // frames given up: retries exhausted, pending queue full, port closed
  std::uint64_t tx_errors = 0;        // writes that failed for another reason
  std::uint64_t reopens = 0;          // successful reopen after the interface disappeared
};

enum class SendStatus : std::uint8_t {
  kSent,     // handed to the kernel
  kQueued,   // the kernel queue was full; the frame waits for a bounded retry
  kDropped,  // not sent and counted in tx_dropped (port closed, or the oldest pending frame was replaced)
  kError,    // the kernel refused the frame (e.g. FD frame on a classic-only socket); counted in tx_errors
};

class CanPort {
 public:
  using FrameHandler = std::function<void(const can::TimedFrame&)>;
  using HealthHandler = std::function<void(const HealthEvent&)>;

  CanPort() = default;
  CanPort(const CanPort&) = delete;
  CanPort& operator=(const CanPort&) = delete;
  virtual ~CanPort() = default;

  virtual void start(FrameHandler on_frame, HealthHandler on_health) = 0;
  virtual SendStatus send(const can::Frame& frame) = 0;
  // Stops reception and drops pending frames; pending handlers complete without effect.
  virtual void close() = 0;
  [[nodiscard]] virtual const PortCounters& counters() const noexcept = 0;
  [[nodiscard]] virtual const std::string& interface_name() const noexcept = 0;
};

}  // namespace navgw::gw
