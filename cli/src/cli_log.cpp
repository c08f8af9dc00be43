// `navgw log ...`: candump log tools — encode CSV columns as frames of a DBC message, merge logs in time
// order, evaluate a capture of the navigation output. The work is in log_tools.cpp and evaluate.cpp; this
// file parses arguments and chooses the streams.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/can/file_input.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/gateway/atomic_file.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/evaluate.hpp"
#include "navgw/tools/log_tools.hpp"

namespace navgw::gw {
namespace {

struct EncodeArgs {
  std::string dbc;
  std::string message;
  std::string csv;
  std::string time_column = "t";
  std::vector<std::string> maps;
  std::string interface = "can0";
  std::string time_offset = "0";
  bool e2e = false;
  std::string checksum = "none";
  bool saturate = false;
  std::string out;
};

struct EvaluateArgs {
  std::string dbc;  // empty: the shipped dbc/nav_output.dbc
  std::string capture;
  std::string interface;
  std::string truth;
  std::string align_to;
  std::string time_offset = "0";
  std::string out = "navgw-evaluate";
};

struct MergeArgs {
  std::vector<std::string> inputs;
  std::vector<std::string> renames;
  std::string out;
  int subsecond_digits = 6;
};

// The output stream: the file `path` as an AtomicFile (in place only once close() succeeds: an error
// half-way leaves the file as it was), or stdout for "" and "-". An output that is one of `inputs` is
// refused before anything is written.
class Output {
 public:
  Output(const std::string& path, const std::vector<std::string>& inputs) {
    if (path.empty() || path == "-") return;
    const std::vector<std::filesystem::path> output{path};
    std::vector<std::filesystem::path> in;
    for (const std::string& input : inputs)
      if (input != "-") in.emplace_back(input);  // standard input is no file to overwrite
    refuse_overwriting_inputs(output, in);       // std::invalid_argument: main() reports it, exit status 1
    file_.emplace(path);
  }
  std::ostream& stream() { return file_ ? file_->stream() : std::cout; }
  void close() {
    if (file_) {
      file_->commit();
      return;
    }
    if (!std::cout.flush()) throw CliError("stdout: write error");
  }

 private:
  std::optional<AtomicFile> file_;
};

void run_encode(const EncodeArgs& a) {
  EncodeCsvOptions o;
  o.message = a.message;
  o.time_column = a.time_column;
  for (const std::string& m : a.maps)
    o.mappings.push_back(parse_signal_mapping(m));
  o.interface = a.interface;
  const std::optional<std::int64_t> offset_ns = parse_seconds_ns(a.time_offset);
  if (!offset_ns) throw CliError(fmt::format("--time-offset '{}': not a number of seconds", a.time_offset));
  o.time_offset_ns = *offset_ns;
  o.e2e = a.e2e;
  o.checksum_fallback = *can::parse_e2e_algorithm(a.checksum);  // CLI::IsMember checked the name
  o.saturate = a.saturate;
  o.csv_name = a.csv;

  const can::Codec codec(load_dbc_or_throw(a.dbc));
  std::ifstream file;
  if (a.csv != "-") {
    const std::string error = can::open_input(file, a.csv);
    if (!error.empty()) throw CliError(fmt::format("{}: {}", a.csv, error));
  }
  Output out(a.out, {a.csv, a.dbc});
  const EncodeCsvStats stats = encode_csv(codec, o, a.csv == "-" ? std::cin : file, out.stream());
  out.close();
  if (stats.saturated > 0)
    fmt::print(stderr, "navgw: warning: {} value(s) clamped to their signal's range\n", stats.saturated);
  fmt::print(stderr, "navgw: {} frame(s) of {} on {}\n", stats.rows, a.message, a.interface);
}

void run_merge(const MergeArgs& a) {
  std::vector<InterfaceRename> renames;
  for (const std::string& r : a.renames)
    renames.push_back(parse_interface_rename(r));
  std::vector<std::ifstream> files(a.inputs.size());
  std::vector<MergeInput> inputs;
  for (std::size_t i = 0; i < a.inputs.size(); ++i) {
    if (a.inputs[i] == "-") {
      inputs.push_back({a.inputs[i], &std::cin});
      continue;
    }
    const std::string error = can::open_input(files[i], a.inputs[i]);
    if (!error.empty()) throw CliError(fmt::format("{}: {}", a.inputs[i], error));
    inputs.push_back({a.inputs[i], &files[i]});
  }
  check_merge_arguments(inputs, renames, a.subsecond_digits);  // before the output exists
  Output out(a.out, a.inputs);
  const MergeStats stats = merge_logs(inputs, renames, out.stream(), a.subsecond_digits);
  out.close();
  for (const std::string& r : stats.unused_renames)
    fmt::print(stderr, "navgw: warning: --rename {}: the interface does not occur\n", r);
  fmt::print(stderr, "navgw: merged {} frame(s) from {} log(s)\n", stats.frames, inputs.size());
}

void run_evaluate(const EvaluateArgs& a) {
  EvaluateOptions o;
  o.dbc = a.dbc.empty() ? shipped_data_file("dbc/nav_output.dbc").string() : a.dbc;
  o.capture = a.capture;
  if (!a.interface.empty()) o.interface = a.interface;
  if (!a.truth.empty()) o.truth = a.truth;
  if (!a.align_to.empty()) o.align_to = a.align_to;
  const std::optional<std::int64_t> offset_ns = parse_seconds_ns(a.time_offset);
  if (!offset_ns) throw CliError(fmt::format("--time-offset '{}': not a number of seconds", a.time_offset));
  o.time_offset_s = static_cast<double>(*offset_ns) * 1e-9;
  o.out_dir = a.out;
  const EvaluateResult r = evaluate_nav_log(o);  // its errors reach main() as they are (exit status 1)
  const SolutionDecoderCounters& c = r.decoder;
  fmt::print(
      "{} frames of the capture: {} navigation frames used, {} other ids, {} failed their CRC or alive "
      "counter, {} short, {} bad log lines\n",
      r.capture_records, c.used, c.other_id, c.rejected_e2e, c.short_frames, r.bad_log_lines);
  fmt::print("{} solutions ({} epochs without SOLUTION_TIME); time offset {:.6f} s{}\n", c.epochs,
             c.epochs_without_time, r.time_offset_s, a.align_to.empty() ? "" : " (measured)");
  if (r.truth) fmt::print("{}\n", describe(*r.truth));
  for (const auto& f : r.files)
    fmt::print("wrote {}\n", f.string());
}

}  // namespace

void add_log_commands(CLI::App& app) {
  CLI::App* log = app.add_subcommand(
      "log", "candump log tools: CSV columns to CAN frames, time-ordered merge, output evaluation");
  log->require_subcommand(1);

  auto e = std::make_shared<EncodeArgs>();
  CLI::App* encode = log->add_subcommand(
      "encode-csv",
      "Encode each row of a CSV file (header row, then numbers) as one frame of a DBC message, written as "
      "candump -L lines. Each --map SIGNAL=EXPRESSION computes a signal from the row's columns: + - * / and "
      "parentheses, numbers, pi, sin cos tan asin acos atan atan2(y,x) sqrt abs deg(x) rad(x), and "
      "ddt(column) "
      "(central-difference time derivative). Signals not mapped take their GenSigStartValue or 0.\n"
      "  navgw log encode-csv --dbc dbc/vehicle_sensors.dbc --message IMU_RATES --csv imu.csv \\\n"
      "      --map RATE_X='deg(wx)' --map RATE_Y='deg(wy)' --map RATE_Z='deg(wz)' --interface can2 --e2e\n"
      "  ... --message GNSS_VELOCITY --map GNSS_VEL_N='speed_mps*cos(rad(bearing_deg))' "
      "--map GNSS_VEL_D='-ddt(alt_m)'");
  encode->add_option("--dbc", e->dbc, "DBC file")->required();
  encode->add_option("--message", e->message, "DBC message name")->required();
  encode->add_option("--csv", e->csv, "CSV file ('-' reads stdin)")->required();
  encode->add_option("--time-column", e->time_column, "Column of the frame times in seconds (default t)");
  encode->add_option("--map", e->maps, "SIGNAL=EXPRESSION (repeatable)")->required()->allow_extra_args(false);
  encode->add_option("--interface", e->interface, "Interface name written in the log (default can0)");
  encode->add_option("--time-offset", e->time_offset, "Seconds added to every time (default 0)");
  encode->add_flag(
      "--e2e", e->e2e,
      "Fill in the alive counter (0, 1, ...) and checksum as the DBC describes them (e2e_dbc rule: "
      "CRC/CHECKSUM and ALIVE/COUNTER signals, NavgwE2EChecksum/NavgwE2EDataId attributes)");
  encode
      ->add_option(
          "--checksum", e->checksum,
          "With --e2e, the algorithm for a message without NavgwE2EChecksum: none (default), toyota, "
          "xor, crc8_sae_j1850, crc8h2f")
      ->check(CLI::IsMember(
          option_words(can::kE2eAlgorithms, [](can::E2eAlgorithmName a) { return can::to_string(a); })));
  encode->add_flag("--saturate", e->saturate,
                   "Clamp values outside a signal's range (counted, with a warning) instead of failing");
  encode->add_option("--out,-o", e->out, "Output file (default stdout)");
  encode->callback([e] { run_encode(*e); });

  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = log->add_subcommand(
      "merge",
      "Merge candump logs into one time-ordered candump -L stream in constant memory; equal times keep the "
      "order of the inputs. Each input must be time-ordered.\n"
      "  navgw log merge can.log phone.log --rename phone.log:can0=can2 --out merged.log");
  merge->add_option("inputs", m->inputs, "candump logs ('-' reads stdin)")->required();
  merge
      ->add_option(
          "--rename", m->renames,
          "[INPUT:]FROM=TO: rename interface FROM to TO in INPUT (as given) or in every input (repeatable)")
      ->allow_extra_args(false);
  merge->add_option("--out,-o", m->out, "Output file (default stdout)");
  merge
      ->add_option("--subsecond-digits", m->subsecond_digits,
                   "Digits after the seconds' point (default 6, up to 9)")
      ->check(CLI::Range(0, 9));
  merge->callback([m] { run_merge(*m); });

  auto v = std::make_shared<EvaluateArgs>();
  CLI::App* evaluate = log->add_subcommand(
      "evaluate",
      "Decode a capture of navgw's output frames (candump -L of the bus, or a replay's nav.log) back into "
      "solutions and write trajectory.csv/.gpx/.geojson, summary.json and plots; with --truth, the errors "
      "against it. --align-to the log that was played (canplayer) puts the solutions on its time base.\n"
      "  candump -L vcan0 > capture.log & canplayer -I drive.log vcan0=can0 ...\n"
      "  navgw log evaluate capture.log --interface vcan0 --align-to drive.log --truth truth.csv --out eval");
  evaluate->add_option("capture", v->capture, "candump -L log of the bus")->required();
  evaluate->add_option("--dbc", v->dbc,
                       "the output contract (default: the build tree's or the installation's "
                       "dbc/nav_output.dbc, found from the executable)");
  evaluate->add_option("--interface", v->interface, "only frames of this interface (default: all)");
  evaluate->add_option("--truth", v->truth, "reference trajectory CSV (Groves layout)");
  evaluate->add_option("--align-to", v->align_to,
                       "the log played onto the bus: measures the capture-to-log time offset");
  evaluate->add_option("--time-offset", v->time_offset,
                       "seconds subtracted from solution times (default 0; ignored with --align-to)");
  evaluate->add_option("--out", v->out, "output directory (default navgw-evaluate)");
  evaluate->callback([v] { run_evaluate(*v); });
}

}  // namespace navgw::gw
