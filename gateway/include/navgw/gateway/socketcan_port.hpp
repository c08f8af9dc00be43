// CanPort on a Linux CAN_RAW socket, driven by Boost.Asio. See can_port.hpp for the contract.
//
// Kernel features used (Documentation/networking/can.rst): CAN_RAW_FD_FRAMES (classic and FD frames on
// one socket), CAN_RAW_FILTER with exact-id masks, CAN_RAW_ERR_FILTER (error frames as health events),
// SO_TIMESTAMPNS receive timestamps and SO_RXQ_OVFL drop counts read from recvmmsg control messages
// (SIOCGSTAMP would race with the next frame), non-blocking writes with bounded retry on ENOBUFS.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange in C++20

#include <boost/asio/generic/raw_protocol.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "navgw/can/id_filter.hpp"
#include "navgw/gateway/can_port.hpp"

namespace navgw::gw {

struct SocketCanOptions {
  std::string interface;  // e.g. "can0", "vcan0"
  std::optional<std::vector<can::IdFilter>>
      filters;                             // nullopt: every frame; empty: none (transmit-only port)
  bool fd_frames = true;                   // CAN_RAW_FD_FRAMES: also receive and send CAN FD
  std::uint32_t error_mask = 0x1FFFFFFFU;  // CAN_ERR_* classes to receive (CAN_ERR_MASK = all; 0 = none)
  bool receive_own = false;                // CAN_RAW_RECV_OWN_MSGS
  int receive_buffer_bytes = 0;            // SO_RCVBUF; 0 keeps the kernel default
  std::size_t rx_batch = 32;               // frames per recvmmsg call
  std::size_t tx_pending_capacity = 64;    // frames waiting for a retry; the oldest is dropped beyond
  int tx_max_attempts = 8;                 // write attempts per frame before it is dropped
  std::chrono::microseconds tx_retry_interval{500};
  std::chrono::milliseconds link_poll_interval{100};  // IFF_UP polling while the link is down
  std::chrono::milliseconds reopen_backoff_initial{100};
  std::chrono::milliseconds reopen_backoff_max{5000};
};

class SocketCanPort final : public CanPort {
 public:
  // Opens and binds the socket. Throws std::system_error whose what() names the interface and the failed
  // step, e.g. "vcan7: cannot resolve interface index: No such device".
  SocketCanPort(boost::asio::io_context& io, SocketCanOptions options);
  ~SocketCanPort() override;

  void start(FrameHandler on_frame, HealthHandler on_health) override;
  SendStatus send(const can::Frame& frame) override;
  void close() override;
  [[nodiscard]] const PortCounters& counters() const noexcept override { return counters_; }
  [[nodiscard]] const std::string& interface_name() const noexcept override { return options_.interface; }
  [[nodiscard]] bool link_down() const noexcept { return link_down_; }
  [[nodiscard]] std::size_t pending_tx() const noexcept { return pending_count_; }

 private:
  struct RxBuffers;
  struct Pending {
    can::Frame frame;
    int attempts = 0;
  };
  enum class WriteResult : std::uint8_t { kOk, kWouldBlock, kError };

  std::error_code open_socket(std::string& failed_step);
  void arm_receive();
  void on_readable(const boost::system::error_code& ec);
  void handle_receive_errno(int err);
  void emit(HealthKind kind, std::error_code ec = {});
  void poll_link();
  void schedule_reopen();
  WriteResult write_frame(const can::Frame& frame, int& err) noexcept;
  void push_pending(const can::Frame& frame);
  void arm_retry();
  void on_retry();

  SocketCanOptions options_;
  boost::asio::generic::raw_protocol::socket socket_;
  boost::asio::steady_timer retry_timer_;
  boost::asio::steady_timer link_timer_;
  boost::asio::steady_timer reopen_timer_;
  std::unique_ptr<RxBuffers> rx_;
  std::vector<Pending> pending_;  // ring buffer of tx_pending_capacity
  std::size_t pending_head_ = 0;
  std::size_t pending_count_ = 0;
  bool retry_armed_ = false;
  FrameHandler on_frame_;
  HealthHandler on_health_;
  PortCounters counters_;
  std::chrono::milliseconds backoff_{0};
  bool started_ = false;
  bool closed_ = false;
  bool link_down_ = false;
  std::shared_ptr<bool> alive_;  // handlers hold a weak copy: a completion after close() does nothing
};

}  // namespace navgw::gw
