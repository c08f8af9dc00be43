// The output bus as `navgw run` uses it: the pipeline's frames go out through the port, and two faults of
// that bus are watched and reported at a bounded rate.
//
//  - Send failures. A link that is down (ENETDOWN), a transmit queue that stays full because no node
//    acknowledges (ENOBUFS: the port retries, then drops) or any other refused write fails every frame of
//    every slot, about 1,000 a second. The log gets one line when sending starts to fail (interface and
//    errno text), one line per report interval (10 s) while it keeps failing with the frames lost in that
//    interval, and one line when it has recovered (frames went out and none was lost for the recovery
//    time, 1 s) with the frames lost meanwhile. The recovery time bounds the state changes to about one
//    pair of lines a second on a link that flaps. Frames lost are the port's tx_dropped + tx_errors, the
//    count NAV_DIAGNOSTICS publishes as TX_DROPPED.
//  - A second transmitter on navgw's output ids. The port also receives the output ids. navgw's own
//    socket never receives navgw's frames (CAN_RAW_RECV_OWN_MSGS off: SocketCanOptions::receive_own),
//    while other nodes and the host's other sockets do (CAN_RAW_LOOPBACK), so a frame received on an
//    output id was sent by someone else: another node, or a second navgw. Such frames never reach the
//    pipeline; they are counted (NAV_EVENTS FOREIGN_FRAMES), flagged while the last one is younger than
//    the hold time (3 s, FOREIGN_TRANSMITTER), and logged once when they appear (id, message, interface)
//    and once when they have stopped for the hold time.
//
// Time comes from the clock given: a monotonic clock live, so that a CLOCK_REALTIME step neither ends nor
// prolongs an episode. Log lines go to the sink given; the caller decides where they are printed.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include "navgw/gateway/can_port.hpp"
#include "navgw/gateway/output.hpp"
#include "navgw/gateway/output_quantities.hpp"

namespace navgw::gw {

struct OutputLinkOptions {
  std::chrono::nanoseconds report_interval = std::chrono::seconds(10);  // "still failing" lines
  std::chrono::nanoseconds recovery = std::chrono::seconds(1);      // loss-free sending before "recovered"
  std::chrono::nanoseconds foreign_hold = std::chrono::seconds(3);  // FOREIGN_TRANSMITTER after a frame
};

struct LinkLogLine {
  bool warning = false;  // else information
  std::string text;      // starts with the interface: "vcan0: sending fails (Network is down): ..."
};

class OutputLink {
 public:
  using Clock = std::function<std::int64_t()>;  // nanoseconds of a monotonic clock
  using LogSink = std::function<void(const LinkLogLine&)>;

  // `outputs`: the messages navgw sends (Pipeline::output_message_counts()); their ids are watched.
  OutputLink(CanPort& port, std::vector<OutputMessageCount> outputs, Clock clock, LogSink log,
             OutputLinkOptions options = {});

  // Starts the port. Frames on navgw's output ids are taken here, every other frame goes to on_frame;
  // send errors (HealthKind::kSendError) are taken here, every other health event goes to on_health.
  void start(CanPort::FrameHandler on_frame, CanPort::HealthHandler on_health);
  // Sends one frame of the pipeline (its OutputSink) and reports a change of the send state.
  void send(const can::Frame& frame);
  // The reports that fall due with time alone: "still failing", "recovered", "gone quiet". Call it at
  // least every 100 ms (`navgw run` does on every output slot).
  void poll();
  // For the output frames: the pipeline's set_link_diagnostics().
  [[nodiscard]] LinkDiagnostics diagnostics() const noexcept;

 private:
  void on_foreign(const OutputMessageCount& message);
  void check_sends();
  void check_foreign();
  [[nodiscard]] const OutputMessageCount* output_of(const can::Frame& frame) const noexcept;

  CanPort& port_;
  std::vector<OutputMessageCount> outputs_;
  Clock clock_;
  LogSink log_;
  OutputLinkOptions options_;

  // Send state: counters seen at the last check, the episode of failure.
  std::uint64_t seen_sent_ = 0;
  std::uint64_t seen_lost_ = 0;
  std::uint64_t seen_errors_ = 0;
  std::error_code last_error_;  // of the latest kSendError
  std::string reason_;          // of the latest loss
  bool failing_ = false;
  bool sent_since_loss_ = false;
  std::int64_t failing_since_ns_ = 0;
  std::int64_t last_loss_ns_ = 0;
  std::int64_t last_report_ns_ = 0;
  std::uint64_t lost_in_episode_ = 0;
  std::uint64_t lost_since_report_ = 0;

  // Foreign frames.
  std::uint64_t foreign_frames_ = 0;
  bool foreign_active_ = false;
  std::int64_t foreign_since_ns_ = 0;
  std::int64_t last_foreign_ns_ = 0;
  std::uint64_t foreign_in_episode_ = 0;
};

}  // namespace navgw::gw
