// `navgw port ...`: the SocketCAN port from the command line — listen, send, and a self-checking demo
// that pushes a traffic mix through the kernel and verifies filters, FD, timestamps and counters. The work
// is in tools' port_tools.cpp; this file wires the options and maps the outcomes to exit statuses.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "navgw/can/id_filter.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/tools/port_tools.hpp"

namespace navgw::gw {
namespace {

struct ListenArgs {
  std::string interface;
  std::string filters;
  std::uint64_t count = 0;
  double timeout_s = 0;
  bool classic_only = false;
};

void run_listen(const ListenArgs& a) {
  ListenOptions o;
  o.interface = a.interface;
  if (!a.filters.empty()) o.filters = can::parse_id_list(a.filters, "filter");
  o.count = a.count;
  o.timeout_s = a.timeout_s;
  o.classic_only = a.classic_only;
  const std::uint64_t received = listen_on_port(o, stdout, stderr);
  if (a.count > 0 && received < a.count) {
    throw CliError(
        fmt::format("{}: received {} of {} frames before the timeout", a.interface, received, a.count), 2);
  }
}

void run_send(const std::string& interface, const std::vector<std::string>& frames, double interval_ms) {
  if (send_on_port(interface, frames, interval_ms, stderr).tx_dropped > 0)
    throw CliError(fmt::format("{}: frames were dropped", interface), 2);
}

void run_demo(const std::string& interface, int cycles, double rate_hz, int show) {
  const PortDemoResult r = run_port_demo(interface, cycles, rate_hz, show, stdout, stderr);
  if (!r.passed) {
    throw CliError(fmt::format("{}: the demo's traffic did not arrive as filtered ({} unexpected frames)",
                               interface, r.unexpected),
                   2);
  }
}

}  // namespace

void add_port_commands(CLI::App& app) {
  CLI::App* port = app.add_subcommand("port", "SocketCAN port tools: listen, send, demo");
  port->require_subcommand(1);

  auto listen_args = std::make_shared<ListenArgs>();
  CLI::App* listen = port->add_subcommand("listen", "Print received frames as candump -L lines");
  listen->add_option("interface", listen_args->interface, "CAN interface, e.g. can0 or vcan0")->required();
  listen->add_option("--filter", listen_args->filters,
                     "Comma-separated ids to receive (hex; 'x' suffix = 29-bit)");
  listen->add_option("--count", listen_args->count, "Stop after this many frames (exit 2 if not reached)");
  listen->add_option("--timeout", listen_args->timeout_s, "Stop after this many seconds")
      ->check(CLI::NonNegativeNumber);
  listen->add_flag("--classic-only", listen_args->classic_only, "Do not enable CAN FD reception");
  listen->callback([listen_args] { run_listen(*listen_args); });

  auto send_iface = std::make_shared<std::string>();
  auto send_frames = std::make_shared<std::vector<std::string>>();
  auto send_interval = std::make_shared<double>(0.0);
  CLI::App* send =
      port->add_subcommand("send", "Send frames given in can-utils syntax (123#DEAD, 123##1..., 123#R)");
  send->add_option("interface", *send_iface, "CAN interface")->required();
  send->add_option("frames", *send_frames, "Frames to send")->required();
  send->add_option("--interval-ms", *send_interval, "Pause between frames")->check(CLI::NonNegativeNumber);
  send->callback([=] { run_send(*send_iface, *send_frames, *send_interval); });

  auto demo_iface = std::make_shared<std::string>("vcan0");
  auto demo_cycles = std::make_shared<int>(100);
  auto demo_rate = std::make_shared<double>(50.0);
  auto demo_show = std::make_shared<int>(12);
  CLI::App* demo =
      port->add_subcommand("demo", "Push a vehicle-like traffic mix through the kernel and check it");
  demo->add_option("--interface", *demo_iface, "Interface (vcan0 by default)");
  demo->add_option("--cycles", *demo_cycles, "Transmission cycles")->check(CLI::PositiveNumber);
  demo->add_option("--rate", *demo_rate, "Cycles per second")->check(CLI::PositiveNumber);
  demo->add_option("--show", *demo_show, "Received frames to print")->check(CLI::NonNegativeNumber);
  demo->callback([=] { run_demo(*demo_iface, *demo_cycles, *demo_rate, *demo_show); });
}

}  // namespace navgw::gw
