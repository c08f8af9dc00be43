// The `navgw` command line: each capability registers its subcommands on the CLI11 app. A subcommand's
// callback does the work; failures throw CliError (message + exit code), which main() reports on stderr.
#pragma once

#include <stdexcept>
#include <string>

namespace CLI {
class App;
}

namespace navgw::gw {

class CliError : public std::runtime_error {
 public:
  explicit CliError(const std::string& message, int exit_code = 1)
      : std::runtime_error(message), exit_code_(exit_code) {}
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }

 private:
  int exit_code_;
};

// `navgw port`: SocketCAN port tools (listen, send, demo) — the port-level demonstration.
void add_port_commands(CLI::App& app);

}  // namespace navgw::gw
