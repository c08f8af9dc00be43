#include "navgw/gateway/fake_port.hpp"

#include <algorithm>
#include <boost/asio/post.hpp>

namespace navgw::gw {

FakeCanPort::FakeCanPort(boost::asio::io_context& io, std::string interface,
                         std::optional<std::vector<can::IdFilter>> filters)
    : io_(io), interface_(std::move(interface)), filters_(std::move(filters)) {}

void FakeCanPort::start(FrameHandler on_frame, HealthHandler on_health) {
  on_frame_ = std::move(on_frame);
  on_health_ = std::move(on_health);
}

bool FakeCanPort::passes_filter(const can::Frame& frame) const noexcept {
  if (frame.kind == can::FrameKind::kError) return true;  // governed by the error mask, not the id filters
  if (!filters_) return true;
  if (frame.kind == can::FrameKind::kRemote) return false;
  return std::any_of(filters_->begin(), filters_->end(), [&](const can::IdFilter& f) {
    return f.id == frame.id && f.extended == frame.extended;
  });
}

void FakeCanPort::inject(const can::TimedFrame& frame) {
  boost::asio::post(io_, [this, frame, alive = std::weak_ptr<bool>(alive_)] {
    if (alive.expired() || closed_ || !passes_filter(frame.frame)) return;
    if (frame.frame.kind == can::FrameKind::kError) {
      ++counters_.rx_error_frames;
      if (!on_health_) return;
      HealthEvent ev;
      ev.kind = HealthKind::kErrorFrame;
      ev.t_ns = frame.t_ns;
      ev.error_class = frame.frame.id;
      std::copy_n(frame.frame.data.begin(), ev.error_data.size(), ev.error_data.begin());
      on_health_(ev);
      return;
    }
    ++counters_.rx_frames;
    if (on_frame_) on_frame_(frame);
  });
}

SendStatus FakeCanPort::send(const can::Frame& frame) {
  if (closed_ || sent_.size() >= tx_capacity_) {
    ++counters_.tx_dropped;
    return SendStatus::kDropped;
  }
  if (send_error_) {
    ++counters_.tx_errors;
    if (on_health_) {
      HealthEvent ev;
      ev.kind = HealthKind::kSendError;
      ev.ec = send_error_;
      on_health_(ev);
    }
    return SendStatus::kError;
  }
  sent_.push_back(frame);
  ++counters_.tx_frames;
  return SendStatus::kSent;
}

void FakeCanPort::close() {
  closed_ = true;
  alive_.reset();
}

}  // namespace navgw::gw
