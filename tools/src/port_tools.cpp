#include "navgw/tools/port_tools.hpp"

#include <utility>  // before Asio (Boost 1.74 + C++20)

#include <fmt/format.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <csignal>
#include <ctime>
#include <functional>
#include <stdexcept>

#include "navgw/can/frame_text.hpp"
#include "navgw/gateway/socketcan_port.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {
namespace {

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// candump -L layout: "(seconds.micros) iface frame".
std::string log_line(const can::TimedFrame& f, std::string_view iface) {
  return fmt::format("({}.{:06d}) {} {}", f.t_ns / 1'000'000'000, (f.t_ns % 1'000'000'000) / 1000, iface,
                     can::format_frame_text(f.frame));
}

void print_counters(const CanPort& port, std::FILE* err) {
  const PortCounters& c = port.counters();
  fmt::print(err,
             "{}: rx {} frames, {} error frames, {} kernel drops, {} rx errors; tx {} frames, {} retries, "
             "{} dropped, {} errors\n",
             port.interface_name(), c.rx_frames, c.rx_error_frames, c.rx_kernel_drops, c.rx_errors,
             c.tx_frames, c.tx_retries, c.tx_dropped, c.tx_errors);
}

can::Frame parse_frame_arg(const std::string& text) {
  can::Frame f;
  const can::FrameTextResult r = can::parse_frame_text(text, f);
  if (!r.ok()) {
    throw InputError(fmt::format("frame '{}': {} at column {}", text, can::describe(r.error), r.column + 1));
  }
  return f;
}

// The demo's traffic: what a vehicle bus carries (classic 11-bit, J1939-style 29-bit, CAN FD) plus ids
// the receiver has not asked for, two of which share the low bits of wanted ids.
struct DemoStream {
  const char* label;
  can::Frame frame;
  bool wanted;
};

std::vector<DemoStream> demo_streams() {
  const auto make = [](std::uint32_t id, bool ext, can::FrameKind kind, std::uint8_t len) {
    can::Frame f;
    f.id = id;
    f.extended = ext;
    f.kind = kind;
    f.len = len;
    f.brs = kind == can::FrameKind::kFd;
    return f;
  };
  return {
      {"wheel speeds 0AA (classic, 8 B)", make(0x0AA, false, can::FrameKind::kClassic, 8), true},
      {"J1939 PGN 65265 18FEF100 (29-bit)", make(0x18FEF100, true, can::FrameKind::kClassic, 8), true},
      {"IMU 123 (CAN FD, 64 B, BRS)", make(0x123, false, can::FrameKind::kFd, 64), true},
      {"unrelated 7FF", make(0x7FF, false, can::FrameKind::kClassic, 8), false},
      {"000000AA (29-bit, same low bits as 0AA)", make(0x0AA, true, can::FrameKind::kClassic, 8), false},
      {"remote request 0AA", make(0x0AA, false, can::FrameKind::kRemote, 8), false},
  };
}

// What the demo's receiver saw.
struct DemoReception {
  std::vector<int> per_stream;     // frames received per stream
  std::vector<double> latency_us;  // kernel receive stamp - send time, per frame received
  int unexpected = 0;
};

// Sent and received per stream, the latency percentiles; true if every stream got what the filters let
// through and nothing else arrived.
bool print_demo_report(const std::vector<DemoStream>& streams, DemoReception& r, int cycles, std::FILE* out) {
  fmt::print(out, "\n  {:<42} {:>6} {:>9}\n", "stream", "sent", "received");
  bool ok = r.unexpected == 0;
  for (std::size_t k = 0; k < streams.size(); ++k) {
    const DemoStream& s = streams[k];
    ok = ok && r.per_stream[k] == (s.wanted ? cycles : 0);
    fmt::print(out, "  {:<42} {:>6} {:>9}{}\n", s.label, cycles, r.per_stream[k],
               s.wanted ? "" : "  (filtered in the kernel)");
  }
  std::vector<double>& latency_us = r.latency_us;
  std::sort(latency_us.begin(), latency_us.end());
  if (!latency_us.empty()) {
    const auto pct = [&](double p) {
      return latency_us[std::min(latency_us.size() - 1,
                                 static_cast<std::size_t>(p * static_cast<double>(latency_us.size())))];
    };
    fmt::print(
        out,
        "\n  send → kernel receive timestamp: p50 {:.1f} µs, p99 {:.1f} µs, max {:.1f} µs over {} frames\n",
        pct(0.5), pct(0.99), latency_us.back(), latency_us.size());
  }
  return ok;
}

}  // namespace

std::uint64_t listen_on_port(const ListenOptions& options, std::FILE* out, std::FILE* err) {
  boost::asio::io_context io;
  SocketCanOptions opt;
  opt.interface = options.interface;
  opt.filters = options.filters;
  opt.fd_frames = !options.classic_only;
  SocketCanPort port(io, opt);
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  boost::asio::steady_timer deadline(io);
  std::uint64_t received = 0;
  const auto stop = [&] {
    port.close();
    signals.cancel();
    deadline.cancel();
  };
  signals.async_wait([&](const boost::system::error_code& ec, int) {
    if (!ec) stop();
  });
  if (options.timeout_s > 0) {
    deadline.expires_after(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(options.timeout_s)));
    deadline.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) stop();
    });
  }
  port.start(
      [&](const can::TimedFrame& f) {
        fmt::print(out, "{}\n", log_line(f, options.interface));
        std::fflush(out);
        if (options.count > 0 && ++received == options.count) stop();
      },
      [&](const HealthEvent& e) { fmt::print(err, "{}\n", describe(e, options.interface)); });
  io.run();
  print_counters(port, err);
  return received;
}

PortCounters send_on_port(const std::string& interface, const std::vector<std::string>& frames,
                          double interval_ms, std::FILE* err) {
  std::vector<can::Frame> parsed;
  parsed.reserve(frames.size());
  for (const std::string& text : frames)
    parsed.push_back(parse_frame_arg(text));
  boost::asio::io_context io;
  SocketCanOptions opt;
  opt.interface = interface;
  opt.filters = std::vector<can::IdFilter>{};  // transmit only
  SocketCanPort port(io, opt);
  boost::asio::steady_timer timer(io);
  std::size_t next = 0;
  std::function<void()> send_next = [&] {
    while (next < parsed.size()) {
      if (port.send(parsed[next++]) == SendStatus::kError) {
        throw std::runtime_error(fmt::format("{}: cannot send '{}'", interface, frames[next - 1]));
      }
      if (interval_ms > 0 && next < parsed.size()) {
        timer.expires_after(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double, std::milli>(interval_ms)));
        timer.async_wait([&](const boost::system::error_code& ec) {
          if (!ec) send_next();
        });
        return;
      }
    }
    // Let queued retries finish (bounded by the port's retry budget), then stop.
    timer.expires_after(std::chrono::milliseconds(20));
    timer.async_wait([&](const boost::system::error_code&) {
      if (port.pending_tx() == 0) {
        port.close();
      } else {
        send_next();
      }
    });
  };
  send_next();
  io.run();
  print_counters(port, err);
  return port.counters();
}

PortDemoResult run_port_demo(const std::string& interface, int cycles, double rate_hz, int show,
                             std::FILE* out, std::FILE* err) {
  boost::asio::io_context io;
  std::vector<DemoStream> streams = demo_streams();
  SocketCanOptions rx_opt;
  rx_opt.interface = interface;
  rx_opt.filters = std::vector<can::IdFilter>{};
  for (const DemoStream& s : streams)
    if (s.wanted) rx_opt.filters->push_back({s.frame.id, s.frame.extended});
  SocketCanPort rx(io, rx_opt);
  SocketCanOptions tx_opt;
  tx_opt.interface = interface;
  tx_opt.filters = std::vector<can::IdFilter>{};
  SocketCanPort tx(io, tx_opt);

  fmt::print(out,
             "navgw port demo on {}: {} cycles at {} Hz of {} streams; the receiver filters {} ids in the "
             "kernel\n",
             interface, cycles, rate_hz, streams.size(), rx_opt.filters->size());
  std::vector<std::int64_t> sent_at(streams.size(), 0);  // per stream: CLOCK_REALTIME of its last send
  DemoReception reception{std::vector<int>(streams.size(), 0), {}, 0};
  int shown = 0;
  rx.start(
      [&](const can::TimedFrame& f) {
        const auto it = std::find_if(streams.begin(), streams.end(), [&](const DemoStream& s) {
          return s.frame.id == f.frame.id && s.frame.extended == f.frame.extended &&
                 s.frame.kind == f.frame.kind;
        });
        if (it == streams.end()) {
          ++reception.unexpected;
          return;
        }
        const auto k = static_cast<std::size_t>(it - streams.begin());
        ++reception.per_stream[k];
        if (!it->wanted) ++reception.unexpected;
        reception.latency_us.push_back(static_cast<double>(f.t_ns - sent_at[k]) / 1e3);
        if (shown++ < show) {
          fmt::print(out, "  {}   kernel rx stamp − send = {:7.1f} µs\n", log_line(f, interface),
                     reception.latency_us.back());
        }
      },
      [&](const HealthEvent& e) { fmt::print(out, "  health: {}\n", describe(e, interface)); });

  boost::asio::steady_timer timer(io);
  const auto period =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
  int cycle = 0;
  std::function<void()> tick = [&] {
    if (cycle == cycles) {
      timer.expires_after(std::chrono::milliseconds(100));  // let the last frames arrive
      timer.async_wait([&](const boost::system::error_code&) {
        rx.close();
        tx.close();
      });
      return;
    }
    for (std::size_t k = 0; k < streams.size(); ++k) {
      can::Frame& f = streams[k].frame;
      // Payload: cycle counter and a pattern, so every frame on the bus is distinct.
      for (std::size_t i = 0; i < f.len && f.kind != can::FrameKind::kRemote; ++i)
        f.data[i] = static_cast<std::uint8_t>(cycle + static_cast<int>(i) * 17);
      sent_at[k] = realtime_ns();
      tx.send(f);
    }
    ++cycle;
    timer.expires_at(timer.expiry() + period);
    timer.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) tick();
    });
  };
  timer.expires_after(std::chrono::milliseconds(1));
  timer.async_wait([&](const boost::system::error_code&) { tick(); });
  io.run();

  const bool ok = print_demo_report(streams, reception, cycles, out);
  print_counters(rx, err);
  print_counters(tx, err);
  const PortDemoResult result{ok && rx.counters().rx_kernel_drops == 0, reception.unexpected};
  if (result.passed) {
    fmt::print(out,
               "  all wanted frames arrived with kernel timestamps; no unwanted frame passed the filters\n");
  }
  return result;
}

}  // namespace navgw::gw
