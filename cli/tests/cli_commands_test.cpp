// The real binary's commands where their words and files meet: `navgw dbc encode --e2e` frames through
// `navgw replay`, the replay console against summary.json, and the default DBCs found from the executable
// whatever the working directory, and the README's examples as a new user copies them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "navgw/cli/cli.hpp"

namespace navgw::gw {
namespace {

const std::string kSource = NAVGW_SOURCE_DIR;
const std::string kSensorsDbc = kSource + "/dbc/vehicle_sensors.dbc";
const std::string kSensorsConfig = kSource + "/gateway/config/vehicle_sensors.toml";

// A fresh directory of the test's own in the build tree.
std::string test_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Runs `sh -c command`; the exit status, -1 if it did not exit.
int run_shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string navgw() {
  return std::string("'") + NAVGW_BINARY + "'";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The number before `words` in `text` ("3 unknown id" -> 3), -1 if absent.
long long count_before(const std::string& text, const std::string& words) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("(\\d+) " + words))) return -1;
  return std::stoll(m[1].str());
}

// The integer value of `"key": N` in a JSON text, -1 if absent.
long long json_integer(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": *(\\d+)"))) return -1;
  return std::stoll(m[1].str());
}

// 20 BARO frames (40 ms cycle) from `navgw dbc encode`, alive counter 0..15, 0..3 with --e2e, as a
// candump -L log; stderr of the last encode goes to `dir`/encode.err.
std::string encoded_baro_log(const std::string& dir, bool e2e) {
  const std::string log = dir + "/baro.log";
  std::ofstream out(log);
  for (int i = 0; i < 20; ++i) {
    const std::string frame_file = dir + "/frame.txt";
    const std::string options = e2e ? " --e2e --counter " + std::to_string(i % 16) : "";
    const int status =
        run_shell(navgw() + " dbc encode '" + kSensorsDbc + "' BARO BARO_PRESSURE=95000 BARO_TEMPERATURE=20" +
                  options + " > '" + frame_file + "' 2> '" + dir + "/encode.err'");
    EXPECT_EQ(status, 0) << read_file(dir + "/encode.err");
    std::string frame = read_file(frame_file);
    while (!frame.empty() && frame.back() == '\n')
      frame.pop_back();
    out << "(" << 1700000000 + i / 25 << "." << std::to_string(1000000 + (i % 25) * 40000).substr(1)
        << ") can0 " << frame << "\n";
  }
  return log;
}

// The console of `navgw replay` on `log`, which must exit with `status` (1: no frame was usable).
std::string replay_console(const std::string& dir, const std::string& log, int status = 0) {
  const std::string console = dir + "/replay.out";
  EXPECT_EQ(run_shell(navgw() + " replay --config '" + kSensorsConfig + "' '" + log + "' --out '" + dir +
                      "/replay' > '" + console + "' 2>&1"),
            status)
      << read_file(console);
  return read_file(console);
}

TEST(EncodeCli, E2eFramesPassTheGatewaysChecks) {
  // GIVEN BARO frames encoded with --e2e and an alive counter one higher each frame (wrapping at 16)
  const std::string dir = test_dir("encode_e2e");
  const std::string log = encoded_baro_log(dir, true);
  // WHEN the gateway replays them with the shipped configuration
  const std::string console = replay_console(dir, log);
  // THEN no frame fails the checksum or the counter check, and all but the first are decoded (the validity
  // hysteresis trusts a message from its second good frame on)
  EXPECT_EQ(count_before(console, "checksum"), 0) << console;
  EXPECT_EQ(count_before(console, "counter"), 0) << console;
  EXPECT_EQ(count_before(console, "decoded"), 19) << console;
  EXPECT_EQ(count_before(console, "invalid"), 1) << console;
}

TEST(EncodeCli, WithoutE2eAProtectedMessageWarnsAndIsRejected) {
  const std::string dir = test_dir("encode_plain");
  const std::string log = encoded_baro_log(dir, false);
  EXPECT_NE(read_file(dir + "/encode.err").find("BARO is E2E protected"), std::string::npos)
      << read_file(dir + "/encode.err");
  // Every frame fails its checksum: nothing was usable, which the replay reports with exit status 1.
  const std::string console = replay_console(dir, log, 1);
  EXPECT_EQ(count_before(console, "checksum"), 20) << console;
  EXPECT_EQ(count_before(console, "decoded"), 0) << console;
  EXPECT_NE(console.find(log + ": no line was usable"), std::string::npos) << console;
}

TEST(EncodeCli, CounterBeyondTheAliveRangeIsAnError) {
  const std::string dir = test_dir("encode_counter");
  EXPECT_EQ(run_shell(navgw() + " dbc encode '" + kSensorsDbc +
                      "' BARO BARO_PRESSURE=95000 --e2e --counter 16 > /dev/null 2> '" + dir + "/err'"),
            1);
  EXPECT_NE(read_file(dir + "/err").find("--counter 16: BARO's alive counter counts 0..15"),
            std::string::npos)
      << read_file(dir + "/err");
}

TEST(ReplayCli, ConsoleAndSummaryJsonCountTheUnusedFramesAlike) {
  // GIVEN a log with 3 BARO frames (2 used: the first only makes the message valid), 1 id of no DBC, 3
  // GNSS_POSITION frames (in the DBC, not mapped) and 1 frame on an interface the configuration does not read
  const std::string dir = test_dir("replay_words");
  const std::string log = dir + "/mixed.log";
  {
    const std::string baro = read_file(encoded_baro_log(test_dir("replay_words_baro"), true));
    std::ofstream out(log);
    std::size_t end = 0;
    for (int frame = 0; frame < 3; ++frame)
      end = baro.find('\n', end) + 1;
    out << baro.substr(0, end);
    out << "(1700000001.000000) can0 7FF#00\n";
    for (int i = 0; i < 3; ++i)
      out << "(1700000001.10000" << i << ") can0 1E0#0000000000000000\n";
    out << "(1700000001.200000) can9 1A0#0000000000000000\n";
  }
  // WHEN it is replayed
  const std::string console = replay_console(dir, log);
  const std::string summary = read_file(dir + "/replay/summary.json");
  // THEN the console and summary.json give each count the same name and number
  EXPECT_EQ(count_before(console, "decoded"), 2) << console;
  EXPECT_EQ(count_before(console, "unknown id"), 1) << console;
  EXPECT_EQ(count_before(console, "unmapped"), 3) << console;
  EXPECT_EQ(count_before(console, "on other interfaces"), 1) << console;
  const std::pair<std::string, std::string> words_and_keys[] = {{"decoded", "decoded"},
                                                                {"unknown id", "unknown_id"},
                                                                {"unmapped", "unmapped"},
                                                                {"on other interfaces", "other_interface"},
                                                                {"bad log lines", "bad_log_lines"},
                                                                {"checksum", "checksum"},
                                                                {"counter", "counter"},
                                                                {"length", "length"},
                                                                {"range", "range"},
                                                                {"invalid", "invalid"},
                                                                {"sensor timeouts", "sensor_timeouts"}};
  for (const auto& [words, key] : words_and_keys) {
    EXPECT_NE(count_before(console, words), -1) << words << " in " << console;
    EXPECT_EQ(count_before(console, words), json_integer(summary, key)) << key << " in " << summary;
  }
}

// Bounded input (issue #16 item 5): what the binary says and returns for inputs that used to hang, crash or
// pass as empty.
TEST(BoundedInputCli, DevZeroAsADbcEndsQuicklyWithAnError) {
  const std::string dir = test_dir("bounded_dev_zero");
  // `navgw dbc lint /dev/zero` grew memory without bound.
  EXPECT_EQ(run_shell(navgw() + " dbc lint /dev/zero > '" + dir + "/lint.err' 2>&1"), 1);
  EXPECT_NE(
      read_file(dir + "/lint.err").find("/dev/zero: error: cannot read the file: is longer than the limit"),
      std::string::npos)
      << read_file(dir + "/lint.err");
  // dbc = "/dev/zero" in a configuration: the replay stops at the start with the configuration's exit status.
  std::string config = read_file(kSensorsConfig);
  config.replace(config.find("../../dbc/vehicle_sensors.dbc"),
                 std::string("../../dbc/vehicle_sensors.dbc").size(), "/dev/zero");
  config.replace(config.find("../../dbc/nav_output.dbc"), std::string("../../dbc/nav_output.dbc").size(),
                 kSource + "/dbc/nav_output.dbc");
  std::ofstream(dir + "/zero.toml") << config;
  std::ofstream(dir + "/empty.log") << "";
  EXPECT_EQ(run_shell(navgw() + " replay --config '" + dir + "/zero.toml' '" + dir + "/empty.log' --out '" +
                      dir + "/replay' > '" + dir + "/replay.err' 2>&1"),
            2)
      << read_file(dir + "/replay.err");
  EXPECT_NE(
      read_file(dir + "/replay.err").find("/dev/zero: error: cannot read the file: is longer than the limit"),
      std::string::npos)
      << read_file(dir + "/replay.err");
}

TEST(BoundedInputCli, ADirectoryAsAnInputFileIsAnErrorNamingIt) {
  const std::string dir = test_dir("bounded_directory");
  const auto fails_naming = [&](const std::string& args, int status, const std::string& expected) {
    const std::string err = dir + "/err";
    EXPECT_EQ(run_shell(navgw() + " " + args + " > '" + err + "' 2>&1"), status) << args << "\n"
                                                                                 << read_file(err);
    EXPECT_NE(read_file(err).find(expected), std::string::npos) << args << "\n" << read_file(err);
  };
  const std::string directory = dir + ": is a directory";
  fails_naming("replay --config '" + dir + "' '" + dir + "'", 2, directory);
  fails_naming("replay --config '" + kSensorsConfig + "' '" + dir + "' --out '" + dir + "/out'", 1,
               directory);
  fails_naming("dbc decode '" + kSensorsDbc + "' '" + dir + "'", 1, directory);
  fails_naming("dbc lint '" + dir + "'", 1, dir + ": error: cannot read the file: is a directory");
  fails_naming("log merge '" + dir + "' -o '" + dir + "/merged.log'", 1, directory);
}

TEST(BoundedInputCli, AReplayOrDecodeWithNoUsableLineExitsNonZero) {
  // GIVEN a log of lines that are no frames, and one of frames no DBC knows
  const std::string dir = test_dir("bounded_unusable");
  std::ofstream(dir + "/garbage.log") << "hello\nworld\n";
  std::ofstream(dir + "/unknown.log") << "(1700000000.000000) can0 7FF#00\n(1700000000.010000) can0 7FF#00\n";
  for (const std::string name : {"garbage", "unknown"}) {
    const std::string log = dir + "/" + name + ".log";
    // WHEN each is replayed and decoded, THEN both exit 1 and say so
    EXPECT_EQ(run_shell(navgw() + " replay --config '" + kSensorsConfig + "' '" + log + "' --out '" + dir +
                        "/replay' > '" + dir + "/replay.out' 2>&1"),
              1);
    EXPECT_NE(read_file(dir + "/replay.out").find(log + ": no line was usable"), std::string::npos)
        << read_file(dir + "/replay.out");
    EXPECT_EQ(run_shell(navgw() + " dbc decode '" + kSensorsDbc + "' '" + log + "' > '" + dir +
                        "/decode.out' 2>&1"),
              1);
    EXPECT_NE(read_file(dir + "/decode.out").find(log + ": no line was usable"), std::string::npos)
        << read_file(dir + "/decode.out");
  }
}

TEST(DataFiles, TheBuildTreesBinaryUsesTheSourceTreeAnyOtherItsInstallation) {
  // GIVEN a build tree outside the source tree
  const BuildTree build{"/tmp/navgw-build/cli", "/src/navgw"};
  // THEN its own binary takes the source tree's file, then an installation beside it
  EXPECT_EQ(data_file_candidates("/tmp/navgw-build/cli/navgw", "dbc/nav_output.dbc", build),
            (std::vector<std::filesystem::path>{"/src/navgw/dbc/nav_output.dbc",
                                                "/tmp/navgw-build/share/navgw/dbc/nav_output.dbc"}));
  // AND an installed binary only its installation, even where the source tree still exists
  EXPECT_EQ(data_file_candidates("/opt/navgw/bin/navgw", "dbc/nav_output.dbc", build),
            (std::vector<std::filesystem::path>{"/opt/navgw/share/navgw/dbc/nav_output.dbc"}));
}

TEST(DataFiles, AnInstalledBinaryFindsItsDbcInShareAndSaysWhereItLookedWithout) {
  // GIVEN the binary installed as <prefix>/bin/navgw, first without <prefix>/share/navgw/dbc/
  const std::filesystem::path prefix = test_dir("installed");
  std::filesystem::create_directories(prefix / "bin");
  std::filesystem::copy_file(NAVGW_BINARY, prefix / "bin/navgw");
  const std::string installed = "'" + (prefix / "bin/navgw").string() + "'";
  const std::string dir = prefix.string();
  ASSERT_EQ(run_shell(navgw() + " sim urban --duration 2 --dbc '" + kSensorsDbc + "' --out-log '" + dir +
                      "/drive.log' > '" + dir + "/sim.out' 2>&1"),
            0)
      << read_file(dir + "/sim.out");
  ASSERT_EQ(run_shell(navgw() + " replay --config '" + kSensorsConfig + "' '" + dir + "/drive.log' --out '" +
                      dir + "/replay' > '" + dir + "/replay.out' 2>&1"),
            0)
      << read_file(dir + "/replay.out");
  const std::string evaluate =
      " log evaluate '" + dir + "/replay/nav.log' --out '" + dir + "/eval' > '" + dir + "/eval.out' 2>&1";
  // WHEN it evaluates with the default --dbc
  // THEN it fails naming the installed place, not the source tree its build came from
  EXPECT_EQ(run_shell(installed + evaluate), 1);
  const std::string missing = read_file(dir + "/eval.out");
  EXPECT_NE(missing.find("cannot find the default dbc/nav_output.dbc"), std::string::npos) << missing;
  EXPECT_NE(missing.find((prefix / "share/navgw/dbc/nav_output.dbc").string()), std::string::npos) << missing;
  EXPECT_EQ(missing.find(kSource + "/dbc/"), std::string::npos) << missing;
  // AND with the DBC installed in <prefix>/share/navgw/dbc/ it finds it there
  std::filesystem::create_directories(prefix / "share/navgw/dbc");
  std::filesystem::copy_file(kSource + "/dbc/nav_output.dbc", prefix / "share/navgw/dbc/nav_output.dbc");
  EXPECT_EQ(run_shell(installed + evaluate), 0) << read_file(dir + "/eval.out");
}

TEST(DataFiles, SimAndEvaluateFindTheirDefaultDbcFromAnyWorkingDirectory) {
  // GIVEN a working directory without dbc/
  const std::string dir = test_dir("elsewhere");
  // WHEN sim and log evaluate run there with their default --dbc
  const std::string cd = "cd '" + dir + "' && ";
  EXPECT_EQ(run_shell(cd + navgw() + " sim urban --duration 2 --out-log drive.log > sim.out 2>&1"), 0)
      << read_file(dir + "/sim.out");
  const std::string replay =
      cd + navgw() + " replay --config '" + kSensorsConfig + "' drive.log --out replay > replay.out 2>&1";
  ASSERT_EQ(run_shell(replay), 0) << read_file(dir + "/replay.out");
  // THEN both find the shipped DBCs
  EXPECT_EQ(run_shell(cd + navgw() + " log evaluate replay/nav.log --out eval > eval.out 2>&1"), 0)
      << read_file(dir + "/eval.out");
}

TEST(SimCliDuration, LongerThanTheScenarioIsAnErrorNamingItsLength) {
  const std::string dir = test_dir("sim_duration");
  EXPECT_EQ(run_shell(navgw() + " sim urban --duration 3600 > /dev/null 2> '" + dir + "/err'"), 1);
  EXPECT_NE(read_file(dir + "/err").find("--duration 3600: scenario urban is only 617.6 s long"),
            std::string::npos)
      << read_file(dir + "/err");
}

struct ReadmeCommand {
  std::string section;  // the "## " heading it is under
  std::string text;
};

// The commands of the README's fenced blocks, continuation lines joined, comments removed.
std::vector<ReadmeCommand> readme_commands(const std::string& readme) {
  std::vector<ReadmeCommand> commands;
  std::istringstream in(readme);
  bool fenced = false;
  std::string command;
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (!fenced && line.starts_with("## ")) section = line.substr(3);
    if (line.starts_with("```")) {
      fenced = !fenced;
      continue;
    }
    if (!fenced) continue;
    if (const std::size_t hash = line.find(" #"); hash != std::string::npos) line.erase(hash);
    const bool continued = !line.empty() && line.back() == '\\';
    command += continued ? line.substr(0, line.size() - 1) : line;
    if (!continued) commands.push_back({section, std::exchange(command, "")});
  }
  return commands;
}

// Issue #14: the examples wrote drive.log, truth.csv and out/ into the repository root and called navgw
// from PATH without saying so. The deployment guide is the exception: there navgw is the installed
// package's /usr/bin/navgw, on PATH, and its files are the user's.
TEST(ReadmeExamples, RunTheBuildTreesBinaryAndWriteIntoBuild) {
  std::size_t navgw_commands = 0;
  std::size_t installed_commands = 0;
  for (const auto& [section, command] : readme_commands(read_file(kSource + "/README.md"))) {
    std::istringstream words(command);
    std::vector<std::string> w{std::istream_iterator<std::string>(words),
                               std::istream_iterator<std::string>()};
    if (!w.empty() && w[0] == "sudo") w.erase(w.begin());
    if (w.empty() || !w[0].ends_with("navgw")) continue;
    if (section.starts_with("Deployment")) {
      ++installed_commands;
      EXPECT_EQ(w[0], "navgw") << "the installed binary in: " << command;
      continue;
    }
    ++navgw_commands;
    // THEN each runs the build tree's binary, as the command reference says
    EXPECT_EQ(w[0], "build/release/cli/navgw") << command;
    // AND every file it writes lies under build/ (sim's --truth is an output, replay's an input)
    const bool sim = w.size() > 1 && w[1] == "sim";
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
      const std::string& option = w[i];
      const bool output = option == "--out" || option == "--out-log" || option == "-o" ||
                          option == "--signals" || option == ">" || (sim && option == "--truth");
      if (output) {
        EXPECT_TRUE(w[i + 1].starts_with("build/")) << option << " " << w[i + 1] << " in: " << command;
      }
    }
  }
  EXPECT_GE(navgw_commands, 5U) << "the README's examples were not found";
  EXPECT_GE(installed_commands, 1U) << "the deployment guide's commands were not found";
}

}  // namespace
}  // namespace navgw::gw
