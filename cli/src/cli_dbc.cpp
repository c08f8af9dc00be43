// `navgw dbc ...`: DBC files from the command line — decode candump logs, encode one frame, dump, lint.
// The work is in dbc_commands.cpp; this file parses arguments and chooses the streams.
#include <fmt/format.h>
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/can/file_input.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/tools/dbc_commands.hpp"

namespace navgw::gw {
namespace {

struct DecodeArgs {
  std::vector<std::string> inputs;  // *.dbc files, then at most one log ("-" = stdin)
  std::vector<std::string> dbcs;    // --dbc
  std::vector<std::string> buses;   // --bus BUS=FILE
  std::string format = "json";
  std::string checksum = "none";
  std::string j1939 = "auto";
  bool line_buffered = false;
  bool quiet = false;
};

bool has_dbc_extension(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".dbc";
}

// Regular files get full buffering; pipes, terminals and devices a flush per line, so that
// `candump -L can0 | navgw dbc decode x.dbc | jq` shows each frame as it arrives.
bool stdout_is_regular_file() {
  struct stat st {};
  return fstat(fileno(stdout), &st) == 0 && S_ISREG(st.st_mode);
}

void run_decode(const DecodeArgs& a) {
  std::vector<DbcSource> sources;
  std::string log = "-";
  bool have_log = false;
  for (const std::string& input : a.inputs) {
    if (has_dbc_extension(input)) {
      sources.push_back({input, "", load_dbc_or_throw(input)});
    } else if (!have_log) {
      log = input;
      have_log = true;
    } else {
      throw CliError(
          fmt::format("more than one log given ('{}' and '{}'); DBC files must end in .dbc or be "
                      "given with --dbc",
                      log, input));
    }
  }
  for (const std::string& dbc : a.dbcs)
    sources.push_back({dbc, "", load_dbc_or_throw(dbc)});
  for (const std::string& binding : a.buses) {
    auto [bus, path] = parse_bus_binding(binding);
    sources.push_back({path, bus, load_dbc_or_throw(path)});
  }
  DecodeOptions options;
  options.format = a.format == "text" ? DecodeFormat::kText : DecodeFormat::kJson;
  options.checksum = *can::parse_e2e_algorithm(a.checksum);  // CLI::IsMember checked the name
  // CLI::IsMember checked the word.
  options.j1939 =
      *std::ranges::find(can::kJ1939Lookups, a.j1939, [](can::J1939Lookup l) { return can::to_string(l); });
  FrameDecoder decoder(std::move(sources), options);
  for (const std::string& problem : decoder.e2e_problems()) {
    fmt::print(stderr, "navgw: warning: {} (decoded without E2E checks)\n", problem);
  }

  const bool flush_each_line = a.line_buffered || !stdout_is_regular_file();
  DecodeSummary summary;
  if (log == "-") {
    // The reader takes whole buffers from std::cin's stream buffer; unsynchronised, that buffer reads the
    // pipe in blocks instead of one character at a time.
    std::ios::sync_with_stdio(false);
    summary = decode_log(std::cin, "<stdin>", decoder, stdout, stderr, flush_each_line);
  } else {
    std::ifstream in;
    const std::string error = can::open_input(in, log);
    if (!error.empty()) throw CliError(fmt::format("{}: {}", log, error));
    summary = decode_log(in, log, decoder, stdout, stderr, flush_each_line);
  }
  if (!a.quiet) fmt::print(stderr, "navgw dbc decode: {}\n", format_summary(summary));
  // An input of which nothing decoded is a wrong file (or DBC), not an empty result: a script must see it.
  if (summary.decoded == 0)
    throw CliError(
        fmt::format("{}: no line was usable ({})", log == "-" ? "<stdin>" : log, format_summary(summary)));
}

}  // namespace

void add_dbc_commands(CLI::App& app) {
  CLI::App* dbc = app.add_subcommand("dbc", "DBC files: decode candump logs, encode frames, dump, lint");
  dbc->require_subcommand(1);

  auto decode_args = std::make_shared<DecodeArgs>();
  CLI::App* decode = dbc->add_subcommand(
      "decode",
      "Decode a candump log (-L format or candump's screen output) with DBC files: one JSON object (or text "
      "line) "
      "per frame whose id a DBC knows; unknown ids are skipped and counted in a summary on stderr.\n"
      "  navgw dbc decode car.dbc drive.log\n"
      "  candump -L can0 | navgw dbc decode car.dbc\n"
      "  navgw dbc decode --bus can0=powertrain.dbc --bus can1=radar.dbc drive.log");
  decode->add_option("inputs", decode_args->inputs,
                     "DBC files (names ending in .dbc), then the log; no log or '-' reads stdin");
  // One value per occurrence, so that "--bus can0=a.dbc drive.log" leaves the log a positional argument.
  decode
      ->add_option("--dbc", decode_args->dbcs,
                   "A DBC for every bus without its own (any file name; repeatable)")
      ->allow_extra_args(false);
  decode
      ->add_option(
          "--bus", decode_args->buses,
          "BUS=FILE: decode frames of interface BUS with FILE only (repeatable; several DBCs per bus "
          "are searched in order)")
      ->allow_extra_args(false);
  decode
      ->add_option("--format", decode_args->format,
                   "json (JSON Lines, default) or text (like cantools decode)")
      ->check(CLI::IsMember({"json", "text"}));
  decode
      ->add_option(
          "--checksum", decode_args->checksum,
          "E2E algorithm for messages with CHECKSUM/CRC and COUNTER/ALIVE signals and no NavgwE2EChecksum "
          "attribute: none (default), toyota, xor, crc8_sae_j1850, crc8h2f")
      ->check(CLI::IsMember(
          option_words(can::kE2eAlgorithms, [](can::E2eAlgorithmName a) { return can::to_string(a); })));
  decode
      ->add_option(
          "--j1939", decode_args->j1939,
          "J1939 PGN lookup: auto (messages the DBC marks J1939, default), all (every 29-bit message), off")
      ->check(CLI::IsMember(
          option_words(can::kJ1939Lookups, [](can::J1939Lookup l) { return can::to_string(l); })));
  decode->add_flag("--line-buffered", decode_args->line_buffered,
                   "Flush after every line even when stdout is a file (pipes and terminals always are)");
  decode->add_flag("--quiet", decode_args->quiet, "No summary on stderr");
  decode->callback([decode_args] { run_decode(*decode_args); });

  auto encode_dbc = std::make_shared<std::string>();
  auto encode_message = std::make_shared<std::string>();
  auto encode_values = std::make_shared<std::vector<std::string>>();
  auto saturate = std::make_shared<bool>(false);
  auto e2e = std::make_shared<EncodeE2e>();
  auto encode_checksum = std::make_shared<std::string>("none");
  CLI::App* encode = dbc->add_subcommand(
      "encode",
      "Encode one frame and print it in can-utils syntax (ID#HEX), ready for cansend:\n"
      "  navgw dbc encode car.dbc WHEEL_SPEEDS WHEEL_SPEED_FL=28.5 WHEEL_SPEED_FR=28.5\n"
      "Signals not given take their GenSigStartValue (or raw 0); VALUE may be a VAL_ label.\n"
      "An E2E-protected message (CRC/CHECKSUM and ALIVE/COUNTER signals) needs --e2e to be accepted by "
      "receivers; without it, encode warns on stderr and prints the fields as given:\n"
      "  for i in 0 1 2; do navgw dbc encode car.dbc IMU_RATES --e2e --counter $i; done");
  encode->add_option("dbc", *encode_dbc, "DBC file")->required();
  encode->add_option("message", *encode_message, "Message name, or id (0x1A0, 416)")->required();
  encode->add_option("values", *encode_values, "SIGNAL=VALUE ...");
  encode->add_flag("--saturate", *saturate,
                   "Clamp out-of-range values to the signal's range (with a warning) instead of failing");
  encode->add_flag("--e2e", e2e->protect,
                   "Fill the alive counter (--counter) and then the checksum, as navgw checks them when "
                   "decoding (overrides values given for them)");
  encode
      ->add_option("--counter", e2e->counter,
                   "With --e2e: the alive counter's value (default 0; one more per frame for a sequence)")
      ->needs("--e2e");
  encode
      ->add_option("--checksum", *encode_checksum,
                   "With --e2e: the algorithm of messages without a NavgwE2EChecksum attribute, as for "
                   "decode: none (default), toyota, xor, crc8_sae_j1850, crc8h2f")
      ->check(CLI::IsMember(
          option_words(can::kE2eAlgorithms, [](can::E2eAlgorithmName a) { return can::to_string(a); })));
  encode->callback([=] {
    const can::Codec codec(load_dbc_or_throw(*encode_dbc));
    std::vector<std::string> warnings;
    EncodeE2e protection = *e2e;
    protection.fallback = *can::parse_e2e_algorithm(*encode_checksum);  // CLI::IsMember checked the name
    const std::string frame = encode_frame(
        codec, *encode_message, *encode_values,
        *saturate ? can::RangePolicy::kSaturate : can::RangePolicy::kReject, warnings, protection);
    for (const std::string& w : warnings)
      fmt::print(stderr, "navgw: warning: {}\n", w);
    fmt::print("{}\n", frame);
  });

  auto dump_dbc = std::make_shared<std::string>();
  CLI::App* dump = dbc->add_subcommand("dump", "List the messages and signals of a DBC as tables");
  dump->add_option("dbc", *dump_dbc, "DBC file")->required();
  dump->callback([dump_dbc] { fmt::print("{}", dump_database(*load_dbc_or_throw(*dump_dbc))); });

  auto lint_files = std::make_shared<std::vector<std::string>>();
  auto werror = std::make_shared<bool>(false);
  CLI::App* lint = dbc->add_subcommand(
      "lint",
      "Check DBC files: every error and warning as file:line:column; exit status 1 if there are errors");
  lint->add_option("dbc", *lint_files, "DBC files")->required();
  lint->add_flag("--werror", *werror, "Treat warnings as errors");
  lint->callback([lint_files, werror] {
    std::size_t failing = 0;
    for (const std::string& file : *lint_files) {
      const LintReport report = lint_dbc(file);
      fmt::print("{}", report.text);
      if (report.errors > 0 || (*werror && report.warnings > 0)) ++failing;
    }
    if (failing > 0)
      throw CliError(fmt::format("{} of {} file(s) failed the lint", failing, lint_files->size()));
  });
}

}  // namespace navgw::gw
