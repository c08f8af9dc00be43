// The `navgw` command line: each capability registers its subcommands on the CLI11 app. A subcommand's
// callback wires the options to the libraries (tools/, sim/, gateway/), which never see this header: they
// throw InputError (tools' input_error.hpp) or other std::exception types, which main() reports on stderr
// as "navgw: error: <message>" with exit status 1. CliError is the CLI's own error, for a status other
// than 1 (2: a configuration error, a check that failed, too few frames).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
}

namespace navgw::gw {

// The words of an enum's values, in the order of `values`, for an option's CLI::IsMember check: the names
// come from the library's own name function, so the CLI accepts exactly what the configuration does.
template <class Values, class NameOf>
[[nodiscard]] std::vector<std::string> option_words(const Values& values, NameOf name_of) {
  std::vector<std::string> words;
  for (const auto& v : values)
    words.emplace_back(name_of(v));
  return words;
}

class CliError : public std::runtime_error {
 public:
  explicit CliError(const std::string& message, int exit_code = 1)
      : std::runtime_error(message), exit_code_(exit_code) {}
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }

 private:
  int exit_code_;
};

// The build tree an executable was built in: the directory CMake put it in and the source tree it was
// built from, both known at build time.
struct BuildTree {
  std::filesystem::path binary_dir;
  std::filesystem::path source_dir;
};

// Where a data file navgw ships (`relative`, e.g. "dbc/nav_output.dbc") can be, in the order looked at,
// for the executable `exe`: the source tree when `exe` is the build tree's own binary (in
// `build.binary_dir`), then the installation beside it (<prefix>/bin/navgw -> <prefix>/share/navgw/, the
// layout `cmake --install` writes). Paths are lexically normal; `exe` and `build.binary_dir` are compared
// as given, so the caller passes canonical paths.
[[nodiscard]] std::vector<std::filesystem::path> data_file_candidates(const std::filesystem::path& exe,
                                                                      std::string_view relative,
                                                                      const BuildTree& build);

// The first existing data_file_candidates() of the running executable (/proc/self/exe) and the build that
// made it, so that the defaults of --dbc options depend neither on the working directory nor on where the
// build tree lies. CliError listing every place looked at when there is none.
[[nodiscard]] std::filesystem::path shipped_data_file(std::string_view relative);

// `navgw port`: SocketCAN port tools (listen, send, demo) — the port-level demonstration.
void add_port_commands(CLI::App& app);

// `navgw dbc`: DBC tools (decode candump logs, encode a frame, dump, lint); see dbc_commands.hpp.
void add_dbc_commands(CLI::App& app);

// `navgw log`: candump log tools (encode-csv, merge); see log_tools.hpp.
void add_log_commands(CLI::App& app);

// `navgw log latency`: input-to-output latency from a bus capture; see latency.hpp. Adds to the `log`
// subcommand: call after add_log_commands().
void add_log_latency_command(CLI::App& app);

// `navgw ins`: offline strapdown INS, IMU.csv + initial state -> NAV.csv; see ins_offline.hpp.
void add_ins_commands(CLI::App& app);

// `navgw run`: the live gateway daemon; see daemon.hpp.
void add_run_commands(CLI::App& app);

// `navgw sim`: the vehicle simulator, scenario -> truth CSV + sensor frames as a candump -L log; see
// cli_sim.cpp.
void add_sim_commands(CLI::App& app);

// `navgw replay`: the gateway pipeline on a candump log; see replay.hpp.
void add_replay_commands(CLI::App& app);

}  // namespace navgw::gw
