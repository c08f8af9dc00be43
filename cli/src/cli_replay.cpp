// `navgw replay --config FILE LOG [--out DIR] [--truth TRUTH.csv] [--realtime]` (replay.hpp).
#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <memory>

#include "navgw/cli/cli.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/gateway/state_file.hpp"
#include "navgw/tools/replay.hpp"

namespace navgw::gw {

void add_replay_commands(CLI::App& app) {
  auto config_path = std::make_shared<std::string>();
  auto options = std::make_shared<ReplayOptions>();
  auto out = std::make_shared<std::string>("navgw-replay");
  auto truth = std::make_shared<std::string>();
  auto log = std::make_shared<std::string>();
  CLI::App* replay = app.add_subcommand("replay", "Run the gateway pipeline on a candump -L log");
  replay->add_option("--config", *config_path, "Configuration file (TOML)")->required();
  replay->add_option("log", *log, "candump log (-L format; '-' reads standard input)")->required();
  replay->add_option("--out", *out, "Output directory (default: navgw-replay)");
  replay->add_option("--truth", *truth, "Reference trajectory CSV (Groves layout) to compare against");
  replay->add_flag("--realtime", options->realtime, "Replay at the pace of the log's timestamps");
  replay->callback([=] {
    Config config;
    try {
      config = load_config(*config_path);
      for (const std::string& w : apply_stored_state(config))
        fmt::print(stderr, "navgw: warning: {}\n", w);
    } catch (const ConfigError& e) {
      throw CliError(e.what(), 2);
    }
    ReplayOptions o = *options;
    o.log = *log;
    o.out_dir = *out;
    if (!truth->empty()) o.truth = *truth;
    o.progress = isatty(STDERR_FILENO) == 1 && o.log != "-";
    ReplayResult r;
    try {
      r = run_replay(config, o);
    } catch (const ConfigError& e) {
      throw CliError(e.what(), 2);
    }
    for (const std::string& m : r.bad_line_messages)
      fmt::print(stderr, "{}\n", m);
    const PipelineCounters& c = r.counters;
    fmt::print(
        "replayed {} frames in {:.2f} s ({:.2f} M frames/s): {}, {} on other interfaces, {} bad log lines\n",
        r.log_records, r.wall_s, static_cast<double>(r.log_records) / r.wall_s / 1e6, describe_frame_use(c),
        r.other_interface, r.bad_log_lines);
    fmt::print("{}; {} sensor timeouts\n", describe_rejections(c), c.timeouts);
    fmt::print("{} output frames\n", r.output_frames);
    if (r.truth) fmt::print("{}\n", describe(*r.truth));
    for (const auto& f : r.files)
      fmt::print("wrote {}\n", f.string());
    // No frame the configuration uses: the wrong log, interface or DBC, not a navigation result.
    if (c.accepted == 0) {
      throw CliError(fmt::format(
          "{}: no line was usable ({} frames: {}, {} on other interfaces, {} bad log lines)", o.log.string(),
          r.log_records, describe_frame_use(c), r.other_interface, r.bad_log_lines));
    }
  });
}

}  // namespace navgw::gw
