// `navgw run --config FILE`: the live gateway (daemon.hpp).
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "navgw/cli/cli.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/daemon.hpp"

namespace navgw::gw {

void add_run_commands(CLI::App& app) {
  auto config_path = std::make_shared<std::string>();
  auto duration = std::make_shared<double>(0.0);
  CLI::App* run = app.add_subcommand("run", "Run the navigation gateway on live SocketCAN buses");
  run->add_option("--config", *config_path, "Configuration file (TOML)")->required();
  run->add_option("--duration", *duration, "Stop after this many seconds (default: run until SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  run->callback([=] {
    Config config;
    try {
      config = load_config(*config_path);
    } catch (const ConfigError& e) {
      throw CliError(e.what(), 2);
    }
    RunOptions options;
    if (*duration > 0) options.duration_s = *duration;
    int status = 0;
    try {
      status = run_daemon(std::move(config), options);
    } catch (const ConfigError& e) {  // found at start: an output id, an unwritable init.state_file
      throw CliError(e.what(), 2);
    }
    if (status != 0) throw CliError("the gateway stopped with errors", status);
  });
}

}  // namespace navgw::gw
