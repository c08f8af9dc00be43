#include "navgw/gateway/output_link.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>

namespace navgw::gw {
namespace {

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

// As candump and cansend write them: 3 hex digits for 11-bit ids, 8 for 29-bit ones.
std::string id_text(std::uint32_t id, bool extended) {
  return extended ? fmt::format("0x{:08X}", id) : fmt::format("0x{:03X}", id);
}

}  // namespace

OutputLink::OutputLink(CanPort& port, std::vector<OutputMessageCount> outputs, Clock clock, LogSink log,
                       OutputLinkOptions options)
    : port_(port),
      outputs_(std::move(outputs)),
      clock_(std::move(clock)),
      log_(std::move(log)),
      options_(options) {
  const PortCounters& c = port_.counters();
  seen_sent_ = c.tx_frames;
  seen_lost_ = c.tx_dropped + c.tx_errors;
  seen_errors_ = c.tx_errors;
}

const OutputMessageCount* OutputLink::output_of(const can::Frame& frame) const noexcept {
  const auto it = std::find_if(outputs_.begin(), outputs_.end(), [&](const OutputMessageCount& m) {
    return m.id == frame.id && m.extended == frame.extended;
  });
  return it == outputs_.end() ? nullptr : &*it;
}

void OutputLink::start(CanPort::FrameHandler on_frame, CanPort::HealthHandler on_health) {
  port_.start(
      [this, on_frame = std::move(on_frame)](const can::TimedFrame& f) {
        if (const OutputMessageCount* m = output_of(f.frame)) {
          on_foreign(*m);
        } else if (on_frame) {
          on_frame(f);
        }
      },
      [this, on_health = std::move(on_health)](const HealthEvent& e) {
        if (e.kind == HealthKind::kSendError) {
          last_error_ = e.ec;  // reported by check_sends(), at its rate
        } else if (on_health) {
          on_health(e);
        }
      });
}

void OutputLink::send(const can::Frame& frame) {
  port_.send(frame);
  check_sends();
}

void OutputLink::poll() {
  check_sends();
  check_foreign();
}

LinkDiagnostics OutputLink::diagnostics() const noexcept {
  return {seen_lost_, foreign_frames_, foreign_active_};
}

void OutputLink::check_sends() {
  const std::int64_t now = clock_();
  const PortCounters& c = port_.counters();
  const std::uint64_t lost = c.tx_dropped + c.tx_errors;
  const std::uint64_t new_lost = lost - seen_lost_;
  const bool new_errors = c.tx_errors != seen_errors_;
  const bool new_sent = c.tx_frames != seen_sent_;
  seen_lost_ = lost;
  seen_errors_ = c.tx_errors;
  seen_sent_ = c.tx_frames;
  const std::string& iface = port_.interface_name();
  if (new_lost > 0) {
    // A refused write names its errno; a drop is the port giving up on a full queue (ENOBUFS retried).
    reason_ = new_errors && last_error_ ? last_error_.message()
                                        : "transmit queue full: " + std::generic_category().message(ENOBUFS);
    last_loss_ns_ = now;
    sent_since_loss_ = false;
    lost_in_episode_ += new_lost;
    lost_since_report_ += new_lost;
    if (!failing_) {
      failing_ = true;
      failing_since_ns_ = now;
      last_report_ns_ = now;
      log_({true, fmt::format("{}: sending fails ({}): output frames are lost, reported every {:g} s until "
                              "sending recovers",
                              iface, reason_, seconds(options_.report_interval.count()))});
      return;
    }
  } else if (new_sent) {
    sent_since_loss_ = true;
  }
  if (!failing_) return;
  if (sent_since_loss_ && now - last_loss_ns_ >= options_.recovery.count()) {
    log_({false, fmt::format("{}: sending recovered after {:.1f} s: {} frame(s) lost meanwhile", iface,
                             seconds(last_loss_ns_ - failing_since_ns_), lost_in_episode_)});
    failing_ = false;
    lost_in_episode_ = 0;
    lost_since_report_ = 0;
    return;
  }
  if (now - last_report_ns_ >= options_.report_interval.count()) {
    log_({true,
          fmt::format("{}: sending still fails ({}): {} frame(s) lost in the last {:.0f} s, {} in {:.0f} s",
                      iface, reason_, lost_since_report_, seconds(now - last_report_ns_), lost_in_episode_,
                      seconds(now - failing_since_ns_))});
    last_report_ns_ = now;
    lost_since_report_ = 0;
  }
}

void OutputLink::on_foreign(const OutputMessageCount& message) {
  const std::int64_t now = clock_();
  ++foreign_frames_;
  last_foreign_ns_ = now;
  if (!foreign_active_) {
    foreign_active_ = true;
    foreign_since_ns_ = now;
    foreign_in_episode_ = 0;
    log_({true, fmt::format("{}: another transmitter sends on navgw's output id {} ({}): frames with "
                            "navgw's ids may not be navgw's (NAV_EVENTS FOREIGN_TRANSMITTER)",
                            port_.interface_name(), id_text(message.id, message.extended), message.name)});
  }
  ++foreign_in_episode_;
}

void OutputLink::check_foreign() {
  if (!foreign_active_) return;
  const std::int64_t now = clock_();
  if (now - last_foreign_ns_ < options_.foreign_hold.count()) return;
  foreign_active_ = false;
  log_({false,
        fmt::format("{}: the other transmitter on navgw's output ids has gone quiet: {} frame(s) in "
                    "{:.1f} s, none for {:g} s",
                    port_.interface_name(), foreign_in_episode_,
                    seconds(last_foreign_ns_ - foreign_since_ns_), seconds(options_.foreign_hold.count()))});
}

}  // namespace navgw::gw
