// `navgw replay --config FILE LOG [--out DIR] [--truth TRUTH.csv [--score-from S]] [--realtime]`
// (replay.hpp).
// SIGINT and SIGTERM stop the replay at the next frame: its files are completed and summary.json says
// "interrupted": true; the exit status is then the shell's 128 + signal (130, 143), as if the signal had
// ended the process, so that scripts see an incomplete run.
#include <unistd.h>

#include <atomic>
#include <csignal>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <memory>

#include "navgw/cli/cli.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/gateway/state_file.hpp"
#include "navgw/tools/replay.hpp"

namespace navgw::gw {
namespace {

// Written by the signal handler, read by the replay loop: lock-free atomics are async-signal-safe.
std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

extern "C" void request_stop(int signo) {
  g_stop_signal.store(signo);
  g_stop.store(true);
}

// SIGINT/SIGTERM -> request_stop() while it lives, the previous dispositions restored after. SA_RESTART:
// the replay polls the flag (also while it waits for standard input), no system call needs cutting short.
class StopOnSignals {
 public:
  StopOnSignals() {
    struct sigaction sa {};
    sa.sa_handler = request_stop;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &previous_int_);
    sigaction(SIGTERM, &sa, &previous_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace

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
  auto score_from = std::make_shared<double>(-1.0);
  replay
      ->add_option("--score-from", *score_from,
                   "With --truth: also score from this many seconds after the truth's first row: final "
                   "error over the distance driven since, max heading error while moving, largest "
                   "position step at rest (console and summary.json truth.score)")
      ->check(CLI::NonNegativeNumber);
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
    if (*score_from >= 0.0) {
      if (truth->empty()) throw CliError("--score-from needs --truth");
      o.score_from_s = *score_from;
    }
    o.progress = isatty(STDERR_FILENO) == 1 && o.log != "-";
    ReplayResult r;
    {
      const StopOnSignals stop_on_signals;
      o.stop = &g_stop;
      try {
        r = run_replay(config, o);
      } catch (const ConfigError& e) {
        throw CliError(e.what(), 2);
      }
    }
    for (const std::string& m : r.bad_line_messages)
      fmt::print(stderr, "{}\n", m);
    const PipelineCounters& c = r.counters;
    fmt::print(
        "replayed {} frames in {:.2f} s ({:.2f} M frames/s): {}, {} on other interfaces, {} bad log lines\n",
        r.log_records, r.wall_s, static_cast<double>(r.log_records) / r.wall_s / 1e6, describe_frame_use(c),
        r.other_interface, r.bad_log_lines);
    fmt::print("{}; {} sensor timeouts\n", describe_rejections(c), c.timeouts);
    fmt::print(
        "time: {} gaps not integrated ({} the solution was held through), {} samples not after their "
        "sensor's previous one dropped\n",
        r.time_faults.gaps, r.time_faults.bridged, r.time_faults.out_of_order);
    fmt::print("{} output frames\n", r.output_frames);
    if (r.truth) fmt::print("{}\n", describe(*r.truth));
    for (const auto& f : r.files)
      fmt::print("wrote {}\n", f.string());
    if (r.interrupted) {
      const int signo = g_stop_signal.load();
      throw CliError(
          fmt::format("interrupted by signal {} ({}) after {} frames: the files are complete up to "
                      "there, summary.json says \"interrupted\": true",
                      signo, signo == SIGINT ? "SIGINT" : "SIGTERM", r.log_records),
          128 + signo);
    }
    // No frame the configuration uses: the wrong log, interface or DBC, not a navigation result.
    if (c.accepted == 0) {
      throw CliError(fmt::format(
          "{}: no line was usable ({} frames: {}, {} on other interfaces, {} bad log lines)", o.log.string(),
          r.log_records, describe_frame_use(c), r.other_interface, r.bad_log_lines));
    }
  });
}

}  // namespace navgw::gw
