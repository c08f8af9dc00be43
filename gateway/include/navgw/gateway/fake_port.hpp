// An in-process CanPort for unit tests of everything above the socket: frames injected by the test are
// delivered through the io_context exactly like received ones (error frames to the health handler), with
// the same receive filters a SocketCanPort would apply in the kernel; sent frames are recorded.
#pragma once

#include <utility>  // before Asio (Boost 1.74 + C++20)

#include <boost/asio/io_context.hpp>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "navgw/can/id_filter.hpp"
#include "navgw/gateway/can_port.hpp"

namespace navgw::gw {

class FakeCanPort final : public CanPort {
 public:
  FakeCanPort(boost::asio::io_context& io, std::string interface,
              std::optional<std::vector<can::IdFilter>> filters = std::nullopt);

  void start(FrameHandler on_frame, HealthHandler on_health) override;
  SendStatus send(const can::Frame& frame) override;
  void close() override;
  [[nodiscard]] const PortCounters& counters() const noexcept override { return counters_; }
  [[nodiscard]] const std::string& interface_name() const noexcept override { return interface_; }

  // Test controls.
  void inject(const can::TimedFrame& frame);  // delivered asynchronously, in injection order
  void set_tx_capacity(std::size_t frames) { tx_capacity_ = frames; }  // beyond it sends are dropped
  // While set, every send is refused as the kernel refuses a write (e.g. ENETDOWN with the link down):
  // counted in tx_errors and reported as a kSendError health event from within send(), as SocketCanPort
  // does. std::error_code{} sends again.
  void set_send_error(std::error_code error) { send_error_ = error; }
  [[nodiscard]] const std::vector<can::Frame>& sent() const noexcept { return sent_; }

 private:
  [[nodiscard]] bool passes_filter(const can::Frame& frame) const noexcept;

  boost::asio::io_context& io_;
  std::string interface_;
  std::optional<std::vector<can::IdFilter>> filters_;
  FrameHandler on_frame_;
  HealthHandler on_health_;
  PortCounters counters_;
  std::vector<can::Frame> sent_;
  std::size_t tx_capacity_ = static_cast<std::size_t>(-1);
  std::error_code send_error_;
  bool closed_ = false;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace navgw::gw
