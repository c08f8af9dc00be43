#include "navgw/gateway/daemon.hpp"

#include <utility>  // before Asio (Boost 1.74 + C++20)

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <exception>
#include <functional>
#include <future>
#include <memory>
#include <numbers>
#include <vector>

#include "navgw/gateway/output_link.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/gateway/receive_clock.hpp"
#include "navgw/gateway/socketcan_port.hpp"
#include "navgw/gateway/state_file.hpp"

namespace navgw::gw {
namespace {

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string counters_line(const Pipeline& p, const std::vector<std::unique_ptr<SocketCanPort>>& ports) {
  PortTotals totals;
  for (const auto& port : ports) {
    totals.rx_kernel_drops += port->counters().rx_kernel_drops;
    totals.tx_sent += port->counters().tx_frames;
    totals.tx_dropped += port->counters().tx_dropped;
    totals.tx_failed += port->counters().tx_errors;
  }
  return health_line(p.counters(), totals, p.solution().mode);
}

// The solution as navgw publishes it, for a person watching the log (the demo's live view reads it):
// position in degrees, heading in degrees clockwise from north, signed speed, odometer, 1-sigma north.
std::string solution_line(const Solution& s) {
  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  return fmt::format(
      "solution: lat {:.7f} deg, lon {:.7f} deg, heading {:.1f} deg, speed {:.2f} m/s, odometer {:.1f} m, "
      "1-sigma north {:.2f} m",
      s.lat_rad * kDegPerRad, s.lon_rad * kDegPerRad, s.heading_rad * kDegPerRad, s.speed_mps, s.distance_m,
      s.sigma_north_m);
}

}  // namespace

std::string health_line(const PipelineCounters& counters, const PortTotals& ports, NavMode mode) {
  return fmt::format(
      "rx {} frames ({}); {}; {} sensor timeouts; tx {} sent, {} dropped, {} failed; kernel rx drops {}; "
      "mode {}",
      counters.frames, describe_frame_use(counters), describe_rejections(counters), counters.timeouts,
      ports.tx_sent, ports.tx_dropped, ports.tx_failed, ports.rx_kernel_drops, mode_name(mode));
}

std::optional<std::chrono::microseconds> watchdog_interval(double configured_s,
                                                           std::uint64_t systemd_usec) noexcept {
  if (!(configured_s > 0.0) && systemd_usec == 0) return std::nullopt;
  const double us = configured_s > 0.0 ? configured_s * 1e6 : static_cast<double>(systemd_usec / 2);
  // At most 1e15 us (32 years), so that the timer's expiry in nanoseconds cannot overflow.
  return std::chrono::microseconds(std::llround(std::clamp(us, 1.0, 1e15)));
}

int run_daemon(Config config, const RunOptions& options) {
  for (const std::string& w : apply_stored_state(config))
    spdlog::warn("{}", w);
  // An unwritable state path is a configuration error, found now rather than at the first write.
  if (config.init.state_file) check_state_file_writable(*config.init.state_file);
  Pipeline pipeline(config);
  for (const std::string& w : pipeline.warnings())
    spdlog::warn("{}", w);

  boost::asio::io_context io;
  std::vector<std::unique_ptr<SocketCanPort>> ports;
  for (std::size_t b = 0; b < pipeline.bus_count(); ++b) {
    SocketCanOptions o;
    o.interface = pipeline.bus(b).interface;
    o.filters = pipeline.receive_filters(b);
    // The output bus also receives navgw's own output ids: only another transmitter's frames arrive there
    // (receive_own stays off), and OutputLink reports them.
    if (b == pipeline.output_bus() && o.filters) {
      const std::vector<can::IdFilter> owned = pipeline.owned_ids();
      o.filters->insert(o.filters->end(), owned.begin(), owned.end());
    }
    o.fd_frames = pipeline.bus(b).fd;
    o.receive_buffer_bytes = pipeline.bus(b).receive_buffer_bytes;
    ports.push_back(std::make_unique<SocketCanPort>(io, o));
  }
  // Frames and slots on the step-free navigation time base (receive_clock.hpp).
  ReceiveClock clock;
  const auto navigation_now = [&] {
    const std::int64_t realtime = clock_ns(CLOCK_REALTIME);
    if (clock.observe(realtime, clock_ns(CLOCK_MONOTONIC))) {
      spdlog::warn(
          "the wall clock (CLOCK_REALTIME) stepped by {:+.3f} s (step {}): SOLUTION_TIME follows it, the "
          "navigation time does not jump",
          static_cast<double>(clock.last_step_ns()) * 1e-9, clock.steps());
      pipeline.set_wall_clock(clock.steps(), static_cast<double>(clock.wall_offset_ns()) * 1e-9);
    }
    return clock.to_navigation(realtime);
  };
  SocketCanPort& out_port = *ports[pipeline.output_bus()];
  OutputLink link(
      out_port, pipeline.output_message_counts(),
      [] {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::steady_clock::now().time_since_epoch())
            .count();
      },
      [](const LinkLogLine& line) {
        if (line.warning) {
          spdlog::warn("{}", line.text);
        } else {
          spdlog::info("{}", line.text);
        }
      });
  const Pipeline::OutputSink sink = [&](std::int64_t, const can::Frame& frame) { link.send(frame); };
  for (std::size_t b = 0; b < ports.size(); ++b) {
    const std::string iface = ports[b]->interface_name();
    CanPort::FrameHandler on_frame = [&pipeline, &sink, &clock, &navigation_now,
                                      b](const can::TimedFrame& f) {
      (void)navigation_now();
      pipeline.on_frame(b, can::TimedFrame{clock.to_navigation(f.t_ns), f.frame}, sink);
    };
    CanPort::HealthHandler on_health = [iface](const HealthEvent& e) {
      if (e.kind == HealthKind::kInterfaceUp || e.kind == HealthKind::kReopened) {
        spdlog::info("{}", describe(e, iface));
      } else {
        spdlog::warn("{}", describe(e, iface));
      }
    };
    if (b == pipeline.output_bus()) {
      link.start(std::move(on_frame), std::move(on_health));
    } else {
      ports[b]->start(std::move(on_frame), std::move(on_health));
    }
  }

  // Set by stop(). A timer that expired before stop() cancelled it still runs its handler with success:
  // the periodic handlers check this so that they do not re-arm, else io.run() would never return.
  bool stopping = false;

  // One line per gap the solution was held through (the time rule, nav/sample_interval.hpp).
  std::uint32_t bridged = 0;
  const auto report_time_faults = [&] {
    const TimeFaults& f = pipeline.solution().time_faults;
    if (f.bridged == bridged) return;
    bridged = f.bridged;
    spdlog::warn(
        "time gap of {:.3f} s in the sensor samples: not integrated, the solution held through it with "
        "its accuracy grown ({} gaps, {} held, {} samples out of order so far)",
        f.last_gap_s, f.gaps, f.bridged, f.out_of_order);
  };
  // Output slots are due on the receive clock; the steady timer only measures the wait until the next.
  boost::asio::steady_timer slot_timer(io);
  std::function<void()> schedule = [&] {
    const std::int64_t now = navigation_now();
    std::int64_t next = pipeline.next_output_ns();
    if (next == std::numeric_limits<std::int64_t>::max() || next < now) next = now + 1'000'000;
    slot_timer.expires_after(std::chrono::nanoseconds(next - now));
    slot_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec || stopping) return;
      link.poll();
      pipeline.set_link_diagnostics(link.diagnostics());
      pipeline.advance(navigation_now(), sink);
      report_time_faults();
      schedule();
    });
  };
  pipeline.advance(navigation_now(), sink);
  schedule();

  boost::asio::steady_timer log_timer(io);
  std::function<void()> log_tick = [&] {
    log_timer.expires_after(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(config.health.log_interval_s)));
    log_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec || stopping) return;
      const std::string line = counters_line(pipeline, ports);
      spdlog::info("{}", line);
      sd_notifyf(0, "STATUS=%s", line.c_str());
      spdlog::info("{}", solution_line(pipeline.solution()));
      log_tick();
    });
  };
  log_tick();

  // systemd: readiness once every port is open, and the watchdog notifications (watchdog_interval()).
  std::uint64_t systemd_usec = 0;
  if (sd_watchdog_enabled(0, &systemd_usec) <= 0) systemd_usec = 0;
  const std::optional<std::chrono::microseconds> watchdog =
      watchdog_interval(config.health.watchdog_interval_s, systemd_usec);
  if (watchdog && systemd_usec > 0 && static_cast<std::uint64_t>(watchdog->count()) >= systemd_usec) {
    spdlog::warn(
        "health.watchdog_interval_s = {} s is not shorter than systemd's watchdog period ({} s): "
        "systemd will restart the service",
        config.health.watchdog_interval_s, static_cast<double>(systemd_usec) / 1e6);
  }
  boost::asio::steady_timer watchdog_timer(io);
  std::function<void()> watchdog_tick = [&] {
    watchdog_timer.expires_after(*watchdog);
    watchdog_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec || stopping) return;
      sd_notify(0, "WATCHDOG=1");
      watchdog_tick();
    });
  };
  if (watchdog) watchdog_tick();

  // The state file, periodically and at shutdown, from storable solutions only (state_file.hpp): a crash,
  // a watchdog abort or a power loss loses at most one interval. A write (two fsyncs: 12 ms median, up to
  // 135 ms on a loaded ext4, measured) runs on a thread of its own, one at a time, so that it never holds
  // up the 10 ms output slots; a periodic write still running at the next tick makes that tick skip. A
  // failed write is logged once, and its recovery, and the gateway goes on: the previous file stays whole.
  std::future<void> state_write;
  bool state_write_failing = false;
  const auto collect_state_write = [&] {
    if (!state_write.valid()) return;
    try {
      state_write.get();
      if (state_write_failing) spdlog::info("{}: state file written again", config.init.state_file->string());
      state_write_failing = false;
    } catch (const std::exception& e) {
      if (!state_write_failing) spdlog::warn("state file not written: {}", e.what());
      state_write_failing = true;
    }
  };
  const auto store_state = [&] {
    if (state_write.valid() && state_write.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return;
    collect_state_write();
    if (!config.init.state_file || !storable(pipeline.solution())) return;
    state_write = std::async(std::launch::async, [file = *config.init.state_file, s = pipeline.solution()] {
      write_state(file, s);
    });
  };
  boost::asio::steady_timer state_timer(io);
  std::function<void()> state_tick = [&] {
    state_timer.expires_after(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(config.init.state_write_interval_s)));
    state_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec || stopping) return;
      store_state();
      state_tick();
    });
  };
  if (config.init.state_file) state_tick();
  sd_notify(0, "READY=1");
  spdlog::info("navgw running on {} bus(es); output on {}", ports.size(), out_port.interface_name());

  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  boost::asio::steady_timer stop_timer(io);
  const auto stop = [&] {
    if (stopping) return;
    stopping = true;
    sd_notify(0, "STOPPING=1");
    slot_timer.cancel();
    log_timer.cancel();
    watchdog_timer.cancel();
    state_timer.cancel();
    stop_timer.cancel();
    signals.cancel();
    for (auto& p : ports)
      p->close();
  };
  signals.async_wait([&](const boost::system::error_code& ec, int signo) {
    if (ec) return;
    spdlog::info("signal {}: shutting down", signo);
    stop();
  });
  if (options.duration_s) {
    stop_timer.expires_after(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(*options.duration_s)));
    stop_timer.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) stop();
    });
  }
  io.run();
  spdlog::info("{}", counters_line(pipeline, ports));
  spdlog::info("{}", solution_line(pipeline.solution()));
  // The last write waits for the one before it, and is waited for.
  if (state_write.valid()) state_write.wait();
  store_state();
  if (state_write.valid()) state_write.wait();
  collect_state_write();
  return 0;
}

}  // namespace navgw::gw
