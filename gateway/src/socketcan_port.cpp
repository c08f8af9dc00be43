#include "navgw/gateway/socketcan_port.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace navgw::gw {
namespace {

std::int64_t realtime_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::error_code errno_code(int err) {
  return {err, std::generic_category()};
}

// Exact-id filter: the mask covers the EFF and RTR flags, so an 11-bit filter never lets a 29-bit id with
// the same low bits through, and remote requests never reach the decoders.
can_filter to_kernel_filter(const can::IdFilter& f) noexcept {
  can_filter k{};
  if (f.extended) {
    k.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    k.can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_EFF_MASK;
  } else {
    k.can_id = f.id & CAN_SFF_MASK;
    k.can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK;
  }
  return k;
}

void from_kernel(const canfd_frame& k, bool is_fd, can::Frame& out) noexcept {
  out = can::Frame{};
  if ((k.can_id & CAN_ERR_FLAG) != 0U) {
    out.kind = can::FrameKind::kError;
    out.id = k.can_id & CAN_ERR_MASK;
  } else {
    out.extended = (k.can_id & CAN_EFF_FLAG) != 0U;
    out.id = k.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    if ((k.can_id & CAN_RTR_FLAG) != 0U) {
      out.kind = can::FrameKind::kRemote;
    } else if (is_fd) {
      out.kind = can::FrameKind::kFd;
      out.brs = (k.flags & CANFD_BRS) != 0;
      out.esi = (k.flags & CANFD_ESI) != 0;
    }
  }
  out.len = std::min<std::uint8_t>(k.len, is_fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
  if (out.kind != can::FrameKind::kRemote) std::memcpy(out.data.data(), k.data, out.len);
}

}  // namespace

// Preallocated recvmmsg buffers: reception never allocates.
struct SocketCanPort::RxBuffers {
  explicit RxBuffers(std::size_t n) : frames(n), iov(n), headers(n), control(n) {
    for (std::size_t i = 0; i < n; ++i) {
      iov[i].iov_base = &frames[i];
      iov[i].iov_len = sizeof(canfd_frame);
    }
  }
  void reset() noexcept {
    for (std::size_t i = 0; i < headers.size(); ++i) {
      msghdr& h = headers[i].msg_hdr;
      h = msghdr{};
      h.msg_iov = &iov[i];
      h.msg_iovlen = 1;
      h.msg_control = control[i].bytes;
      h.msg_controllen = sizeof(control[i].bytes);
      headers[i].msg_len = 0;
    }
  }
  struct alignas(cmsghdr) Control {
    unsigned char bytes[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  };
  std::vector<canfd_frame> frames;
  std::vector<iovec> iov;
  std::vector<mmsghdr> headers;
  std::vector<Control> control;
};

SocketCanPort::SocketCanPort(boost::asio::io_context& io, SocketCanOptions options)
    : options_(std::move(options)),
      socket_(io),
      retry_timer_(io),
      link_timer_(io),
      reopen_timer_(io),
      rx_(std::make_unique<RxBuffers>(std::max<std::size_t>(1, options_.rx_batch))),
      pending_(std::max<std::size_t>(1, options_.tx_pending_capacity)),
      alive_(std::make_shared<bool>(true)) {
  if (options_.interface.empty() || options_.interface.size() >= IFNAMSIZ) {
    throw std::system_error(errno_code(EINVAL), "'" + options_.interface + "': invalid interface name");
  }
  std::string step;
  if (const std::error_code ec = open_socket(step)) {
    throw std::system_error(ec, options_.interface + ": " + step);
  }
}

SocketCanPort::~SocketCanPort() {
  close();
}

std::error_code SocketCanPort::open_socket(std::string& failed_step) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    failed_step = "cannot open a CAN_RAW socket (does this kernel have CAN support?)";
    return errno_code(errno);
  }
  const auto fail = [&](const char* step) {
    const int err = errno;
    ::close(fd);
    failed_step = step;
    return errno_code(err);
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, options_.interface.c_str(), options_.interface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail("cannot resolve interface index");
  const int one = 1;
  if (options_.fd_frames && ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof one) < 0)
    return fail("cannot enable CAN FD frames (CAN_RAW_FD_FRAMES)");
  if (options_.filters) {
    std::vector<can_filter> kernel_filters;
    kernel_filters.reserve(options_.filters->size());
    for (const can::IdFilter& f : *options_.filters)
      kernel_filters.push_back(to_kernel_filter(f));
    const auto bytes = static_cast<socklen_t>(kernel_filters.size() * sizeof(can_filter));
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER,
                     kernel_filters.empty() ? nullptr : kernel_filters.data(), bytes) < 0)
      return fail("cannot set receive filters (CAN_RAW_FILTER)");
  }
  const can_err_mask_t err_mask = options_.error_mask & CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
    return fail("cannot set the error filter (CAN_RAW_ERR_FILTER)");
  const int own = options_.receive_own ? 1 : 0;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) < 0)
    return fail("cannot set CAN_RAW_RECV_OWN_MSGS");
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) < 0)
    return fail("cannot enable receive timestamps (SO_TIMESTAMPNS)");
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) < 0)
    return fail("cannot enable the drop counter (SO_RXQ_OVFL)");
  if (options_.receive_buffer_bytes > 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &options_.receive_buffer_bytes,
                   sizeof options_.receive_buffer_bytes) < 0)
    return fail("cannot set the receive buffer size (SO_RCVBUF)");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) return fail("cannot bind");

  boost::system::error_code bec;
  socket_.assign(boost::asio::generic::raw_protocol(PF_CAN, CAN_RAW), fd, bec);
  if (bec) {
    ::close(fd);
    failed_step = "cannot register the socket with the event loop";
    return errno_code(bec.value());
  }
  // A freshly bound socket on a link that is down receives nothing until it comes up.
  ifreq flags{};
  std::memcpy(flags.ifr_name, options_.interface.c_str(), options_.interface.size() + 1);
  link_down_ = ::ioctl(fd, SIOCGIFFLAGS, &flags) == 0 && (flags.ifr_flags & IFF_UP) == 0;
  return {};
}

void SocketCanPort::start(FrameHandler on_frame, HealthHandler on_health) {
  on_frame_ = std::move(on_frame);
  on_health_ = std::move(on_health);
  started_ = true;
  arm_receive();
  if (link_down_) {
    emit(HealthKind::kInterfaceDown, errno_code(ENETDOWN));
    poll_link();
  }
}

void SocketCanPort::arm_receive() {
  if (closed_ || !socket_.is_open()) return;
  socket_.async_wait(boost::asio::socket_base::wait_read,
                     [this, alive = std::weak_ptr<bool>(alive_)](const boost::system::error_code& ec) {
                       if (alive.expired()) return;
                       on_readable(ec);
                     });
}

void SocketCanPort::on_readable(const boost::system::error_code& ec) {
  if (closed_ || ec == boost::asio::error::operation_aborted) return;
  if (ec) {
    ++counters_.rx_errors;
    emit(HealthKind::kReceiveError, errno_code(ec.value()));
  }
  // Drain what is queued, in batches; the batch bound keeps one busy bus from starving other work.
  constexpr int kMaxBatchesPerWakeup = 8;
  for (int batch = 0; batch < kMaxBatchesPerWakeup && !closed_ && socket_.is_open(); ++batch) {
    rx_->reset();
    const int n = ::recvmmsg(socket_.native_handle(), rx_->headers.data(),
                             static_cast<unsigned>(rx_->headers.size()), MSG_DONTWAIT, nullptr);
    if (n < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK) break;
      if (err == EINTR) continue;
      handle_receive_errno(err);
      if (!socket_.is_open()) return;
      break;
    }
    for (int i = 0; i < n && !closed_; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      msghdr& h = rx_->headers[idx].msg_hdr;
      std::int64_t t_ns = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&h); c != nullptr; c = CMSG_NXTHDR(&h, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          t_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t dropped = 0;
          std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
          counters_.rx_kernel_drops = dropped;
        }
      }
      if (t_ns == 0) t_ns = realtime_now_ns();
      const std::size_t bytes = rx_->headers[idx].msg_len;
      if (bytes != CAN_MTU && bytes != CANFD_MTU) {
        ++counters_.rx_errors;
        continue;
      }
      if (link_down_) {  // traffic proves the link is back before the poll timer notices
        link_down_ = false;
        link_timer_.cancel();
        emit(HealthKind::kInterfaceUp);
      }
      can::TimedFrame tf;
      tf.t_ns = t_ns;
      from_kernel(rx_->frames[idx], bytes == CANFD_MTU, tf.frame);
      if (tf.frame.kind == can::FrameKind::kError) {
        ++counters_.rx_error_frames;
        if (on_health_) {
          HealthEvent ev;
          ev.kind = HealthKind::kErrorFrame;
          ev.t_ns = t_ns;
          ev.error_class = tf.frame.id;
          std::copy_n(tf.frame.data.begin(), ev.error_data.size(), ev.error_data.begin());
          on_health_(ev);
        }
        continue;
      }
      ++counters_.rx_frames;
      if (on_frame_) on_frame_(tf);
    }
    if (static_cast<std::size_t>(n) < rx_->headers.size()) break;
  }
  arm_receive();
}

void SocketCanPort::handle_receive_errno(int err) {
  if (err == ENETDOWN) {  // raw.c reports NETDEV_DOWN as a socket error; the binding survives
    if (!link_down_) {
      link_down_ = true;
      emit(HealthKind::kInterfaceDown, errno_code(err));
      poll_link();
    }
    return;
  }
  if (err == ENODEV || err == ENXIO) {  // the interface was unregistered: the socket is unbound for good
    emit(HealthKind::kPortLost, errno_code(err));
    boost::system::error_code ignored;
    socket_.close(ignored);
    link_down_ = true;
    backoff_ = options_.reopen_backoff_initial;
    schedule_reopen();
    return;
  }
  ++counters_.rx_errors;
  emit(HealthKind::kReceiveError, errno_code(err));
}

void SocketCanPort::emit(HealthKind kind, std::error_code ec) {
  if (!on_health_) return;
  HealthEvent ev;
  ev.kind = kind;
  ev.t_ns = realtime_now_ns();
  ev.ec = ec;
  on_health_(ev);
}

void SocketCanPort::poll_link() {
  link_timer_.expires_after(options_.link_poll_interval);
  link_timer_.async_wait([this, alive = std::weak_ptr<bool>(alive_)](const boost::system::error_code& ec) {
    if (alive.expired() || ec || closed_ || !link_down_ || !socket_.is_open()) return;
    ifreq flags{};
    std::memcpy(flags.ifr_name, options_.interface.c_str(), options_.interface.size() + 1);
    if (::ioctl(socket_.native_handle(), SIOCGIFFLAGS, &flags) == 0 && (flags.ifr_flags & IFF_UP) != 0) {
      link_down_ = false;
      emit(HealthKind::kInterfaceUp);
      return;
    }
    poll_link();
  });
}

void SocketCanPort::schedule_reopen() {
  reopen_timer_.expires_after(backoff_);
  reopen_timer_.async_wait([this, alive = std::weak_ptr<bool>(alive_)](const boost::system::error_code& ec) {
    if (alive.expired() || ec || closed_) return;
    std::string step;
    if (const std::error_code open_ec = open_socket(step)) {
      emit(HealthKind::kReopenFailed, open_ec);
      backoff_ = std::min(backoff_ * 2, options_.reopen_backoff_max);
      schedule_reopen();
      return;
    }
    ++counters_.reopens;
    emit(HealthKind::kReopened);
    arm_receive();
    if (link_down_) {
      poll_link();
    } else {
      emit(HealthKind::kInterfaceUp);
    }
    if (pending_count_ > 0) arm_retry();
  });
}

SocketCanPort::WriteResult SocketCanPort::write_frame(const can::Frame& frame, int& err) noexcept {
  if (!socket_.is_open()) {
    err = ENETDOWN;
    return WriteResult::kError;
  }
  canfd_frame k{};
  k.can_id = frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  std::size_t mtu = CAN_MTU;
  switch (frame.kind) {
    case can::FrameKind::kClassic:
      k.len = std::min<std::uint8_t>(frame.len, CAN_MAX_DLEN);
      break;
    case can::FrameKind::kRemote:
      k.can_id |= CAN_RTR_FLAG;
      k.len = std::min<std::uint8_t>(frame.len, CAN_MAX_DLEN);
      break;
    case can::FrameKind::kFd:
      mtu = CANFD_MTU;
      k.len = static_cast<std::uint8_t>(can::fd_length_for(frame.len));
      k.flags = static_cast<std::uint8_t>((frame.brs ? CANFD_BRS : 0) | (frame.esi ? CANFD_ESI : 0));
      break;
    case can::FrameKind::kError:  // error frames come from controllers; a gateway never forges them
      err = EINVAL;
      return WriteResult::kError;
  }
  if (frame.kind != can::FrameKind::kRemote)
    std::memcpy(k.data, frame.data.data(), std::min<std::size_t>(frame.len, k.len));
  const ssize_t n = ::send(socket_.native_handle(), &k, mtu, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(mtu)) return WriteResult::kOk;
  err = n < 0 ? errno : EIO;
  // ENOBUFS: the interface queue is full — returned immediately even on a blocking socket.
  if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK) return WriteResult::kWouldBlock;
  return WriteResult::kError;
}

SendStatus SocketCanPort::send(const can::Frame& frame) {
  if (closed_) {
    ++counters_.tx_dropped;
    return SendStatus::kDropped;
  }
  if (pending_count_ > 0) {  // keep the bus order: newer frames wait behind the pending ones
    const bool replaced = pending_count_ == pending_.size();
    push_pending(frame);
    if (socket_.is_open()) arm_retry();
    return replaced ? SendStatus::kDropped : SendStatus::kQueued;
  }
  int err = 0;
  switch (write_frame(frame, err)) {
    case WriteResult::kOk:
      ++counters_.tx_frames;
      return SendStatus::kSent;
    case WriteResult::kWouldBlock:
      ++counters_.tx_retries;
      push_pending(frame);
      arm_retry();
      return SendStatus::kQueued;
    case WriteResult::kError:
      break;
  }
  if (err == ENETDOWN && !socket_.is_open()) {  // reopening: hold the frame for the retry path
    push_pending(frame);
    return SendStatus::kQueued;
  }
  ++counters_.tx_errors;
  emit(HealthKind::kSendError, errno_code(err));
  return SendStatus::kError;
}

void SocketCanPort::push_pending(const can::Frame& frame) {
  if (pending_count_ == pending_.size()) {  // full: the oldest output is the least useful one
    pending_head_ = (pending_head_ + 1) % pending_.size();
    --pending_count_;
    ++counters_.tx_dropped;
  }
  pending_[(pending_head_ + pending_count_) % pending_.size()] = Pending{frame, 1};
  ++pending_count_;
}

void SocketCanPort::arm_retry() {
  if (retry_armed_ || closed_) return;
  retry_armed_ = true;
  retry_timer_.expires_after(options_.tx_retry_interval);
  retry_timer_.async_wait([this, alive = std::weak_ptr<bool>(alive_)](const boost::system::error_code& ec) {
    if (alive.expired()) return;
    retry_armed_ = false;
    if (!ec && !closed_) on_retry();
  });
}

void SocketCanPort::on_retry() {
  if (!socket_.is_open()) return;  // the reopen path re-arms the retry
  while (pending_count_ > 0) {
    Pending& head = pending_[pending_head_];
    int err = 0;
    const WriteResult r = write_frame(head.frame, err);
    if (r == WriteResult::kWouldBlock) {
      ++counters_.tx_retries;
      if (++head.attempts < options_.tx_max_attempts) {
        arm_retry();
        return;
      }
      ++counters_.tx_dropped;
    } else if (r == WriteResult::kOk) {
      ++counters_.tx_frames;
    } else {
      ++counters_.tx_errors;
      emit(HealthKind::kSendError, errno_code(err));
    }
    pending_head_ = (pending_head_ + 1) % pending_.size();
    --pending_count_;
  }
}

void SocketCanPort::close() {
  if (closed_) return;
  closed_ = true;
  counters_.tx_dropped += pending_count_;
  pending_count_ = 0;
  boost::system::error_code ignored;
  retry_timer_.cancel();
  link_timer_.cancel();
  reopen_timer_.cancel();
  socket_.close(ignored);
  alive_.reset();
}

std::string describe(const HealthEvent& event, std::string_view interface) {
  std::string text(interface);
  text += ": ";
  const auto with_ec = [&](const char* what) {
    text += what;
    if (event.ec) text += " (" + event.ec.message() + ")";
  };
  switch (event.kind) {
    case HealthKind::kErrorFrame: {
      // Error classes of linux/can/error.h; the details live in data[1] (controller) and data[2..3].
      struct ClassName {
        std::uint32_t bit;
        const char* name;
      };
      static constexpr ClassName kClasses[] = {{CAN_ERR_TX_TIMEOUT, "TX timeout"},
                                               {CAN_ERR_LOSTARB, "lost arbitration"},
                                               {CAN_ERR_CRTL, "controller problem"},
                                               {CAN_ERR_PROT, "protocol violation"},
                                               {CAN_ERR_TRX, "transceiver status"},
                                               {CAN_ERR_ACK, "no ACK on transmission"},
                                               {CAN_ERR_BUSOFF, "bus-off"},
                                               {CAN_ERR_BUSERROR, "bus error"},
                                               {CAN_ERR_RESTARTED, "controller restarted"}};
      text += "error frame:";
      bool any = false;
      for (const ClassName& c : kClasses) {
        if ((event.error_class & c.bit) != 0U) {
          text += any ? ", " : " ";
          text += c.name;
          any = true;
        }
      }
      if ((event.error_class & CAN_ERR_CRTL) != 0U) {
        const std::uint8_t ctrl = event.error_data[1];
        if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) text += " [error passive]";
        if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) text += " [error warning]";
        if ((ctrl & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0) text += " [buffer overflow]";
      }
      if (!any) text += " unspecified";
      break;
    }
    case HealthKind::kInterfaceDown:
      with_ec("interface down");
      break;
    case HealthKind::kInterfaceUp:
      text += "interface up";
      break;
    case HealthKind::kPortLost:
      with_ec("interface lost, reopening");
      break;
    case HealthKind::kReopened:
      text += "reopened";
      break;
    case HealthKind::kReopenFailed:
      with_ec("reopen failed, retrying");
      break;
    case HealthKind::kReceiveError:
      with_ec("receive error");
      break;
    case HealthKind::kSendError:
      with_ec("send error");
      break;
  }
  return text;
}

}  // namespace navgw::gw
