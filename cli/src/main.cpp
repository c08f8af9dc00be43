// navgw: thin entry point; every subcommand is wired in the cli library (cli/src/cli_*.cpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "navgw/cli/cli.hpp"
#include "navgw/tools/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"navgw: CAN-bus navigation gateway for land vehicles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "navgw 0.1.0");
  navgw::gw::add_run_commands(app);
  navgw::gw::add_replay_commands(app);
  navgw::gw::add_port_commands(app);
  navgw::gw::add_dbc_commands(app);
  navgw::gw::add_log_commands(app);
  navgw::gw::add_log_latency_command(app);
  navgw::gw::add_ins_commands(app);
  navgw::gw::add_sim_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const navgw::gw::CliError& e) {
    std::fprintf(stderr, "navgw: error: %s\n", e.what());
    return e.exit_code();
  } catch (const navgw::gw::InputError& e) {  // a tool's input or argument problem
    std::fprintf(stderr, "navgw: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navgw: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
