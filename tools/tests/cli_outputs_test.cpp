// The real binary's output files under faults: an output that is an input is refused, an error half-way
// or a failed argument check leaves the output as it was, `navgw replay` stopped by SIGTERM/SIGINT
// completes its files and says so, killed by SIGKILL leaves no truncated file under a final name, and a
// rerun never mixes its files with a previous run's.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "json_reader.hpp"
#include "navgw/can/candump.hpp"
#include "navgw/tools/replay_files.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "test_files.hpp"
#include "xml_reader.hpp"

namespace navgw::gw {
namespace {

const std::string kSource = NAVGW_SOURCE_DIR;

using test::names_in;
using test::slurp;
using test::test_dir;

// Starts navgw with `args`, its stdout and stderr into `console`, its stdin from `stdin_fd` if given.
pid_t start_navgw(const std::vector<std::string>& args, const std::filesystem::path& console,
                  int stdin_fd = -1) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (stdin_fd >= 0) ::dup2(stdin_fd, STDIN_FILENO);
  const int fd = ::open(console.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, STDOUT_FILENO);
  ::dup2(fd, STDERR_FILENO);
  std::vector<std::string> words{NAVGW_BINARY};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words)
    argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv(NAVGW_BINARY, argv.data());
  ::_exit(127);
}

// The wait status of `pid`.
int wait_for(pid_t pid) {
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  return status;
}

// Runs navgw to its end; its exit status (-1 if a signal ended it).
int run_navgw(const std::vector<std::string>& args, const std::filesystem::path& console) {
  const int status = wait_for(start_navgw(args, console));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A time-ordered candump log of `n` frames 10 ms apart from `t0_s` on `iface`.
std::string frames(int n, double t0_s, const std::string& iface) {
  std::string text;
  for (int i = 0; i < n; ++i) {
    char line[64];
    std::snprintf(line, sizeof line, "(%.6f) %s 123#%04X\n", t0_s + 0.01 * i, iface.c_str(), i & 0xFFFF);
    text += line;
  }
  return text;
}

TEST(AtomicOutputs, MergeIntoItsOwnInputIsRefusedAndTheInputKept) {
  const std::filesystem::path dir = test_dir("outputs_merge_self");
  std::ofstream(dir / "a.log") << frames(20000, 100.0, "can0");
  std::ofstream(dir / "b.log") << frames(20000, 100.005, "can1");
  const std::string a = slurp(dir / "a.log");
  std::filesystem::create_hard_link(dir / "a.log", dir / "a_link.log");
  // GIVEN the output named as the input, or as another name of the same file (a path through "sub/..",
  // a hard link)
  std::filesystem::create_directories(dir / "sub");
  for (const std::filesystem::path& out : {dir / "a.log", dir / "sub" / ".." / "a.log", dir / "a_link.log"}) {
    // WHEN merged THEN refused with a message naming both, exit status 1, the input untouched
    EXPECT_EQ(
        run_navgw({"log", "merge", (dir / "a.log").string(), (dir / "b.log").string(), "-o", out.string()},
                  dir / "console.txt"),
        1)
        << out;
    EXPECT_NE(slurp(dir / "console.txt").find("refusing to overwrite an input"), std::string::npos)
        << slurp(dir / "console.txt");
    EXPECT_EQ(slurp(dir / "a.log"), a) << out;
  }
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"a.log", "a_link.log", "b.log", "console.txt", "sub"}));
  // AND into a new file the merge is whole: 40,000 lines
  ASSERT_EQ(run_navgw({"log", "merge", (dir / "a.log").string(), (dir / "b.log").string(), "-o",
                       (dir / "merged.log").string()},
                      dir / "console.txt"),
            0)
      << slurp(dir / "console.txt");
  const std::string merged = slurp(dir / "merged.log");
  EXPECT_EQ(std::count(merged.begin(), merged.end(), '\n'), 40000);
}

TEST(AtomicOutputs, AFailedArgumentCheckOrAnErrorHalfWayLeavesTheOutputAsItWas) {
  const std::filesystem::path dir = test_dir("outputs_failed");
  std::ofstream(dir / "a.log") << frames(20000, 100.0, "can0");
  std::ofstream(dir / "out.log") << "the previous result\n";
  // GIVEN a rename of an input that is not there
  EXPECT_EQ(run_navgw({"log", "merge", (dir / "a.log").string(), "--rename", "bad:x=y", "-o",
                       (dir / "out.log").string()},
                      dir / "console.txt"),
            1);
  EXPECT_NE(slurp(dir / "console.txt").find("no input is named 'bad'"), std::string::npos)
      << slurp(dir / "console.txt");
  EXPECT_EQ(slurp(dir / "out.log"), "the previous result\n");
  // GIVEN an input that goes back in time after 10,000 lines (more than the output's buffers)
  std::ofstream(dir / "backwards.log") << frames(10000, 100.0, "can0") << frames(10, 50.0, "can0");
  EXPECT_EQ(run_navgw({"log", "merge", (dir / "backwards.log").string(), "-o", (dir / "out.log").string()},
                      dir / "console.txt"),
            1);
  EXPECT_NE(slurp(dir / "console.txt").find("backwards.log:10001: earlier than the line before"),
            std::string::npos)
      << slurp(dir / "console.txt");
  EXPECT_EQ(slurp(dir / "out.log"), "the previous result\n");
  // GIVEN an encode-csv whose CSV has a NaN in row 5,001, into a new file
  {
    std::ofstream csv(dir / "imu.csv");
    csv << "t,wx\n";
    for (int i = 0; i < 5000; ++i)
      csv << 100.0 + 0.01 * i << ",0.01\n";
    csv << "150.0,nan\n";
  }
  const std::string dbc = kSource + "/dbc/vehicle_sensors.dbc";
  EXPECT_EQ(
      run_navgw({"log", "encode-csv", "--dbc", dbc, "--message", "IMU_RATES", "--csv",
                 (dir / "imu.csv").string(), "--map", "RATE_X=deg(wx)", "-o", (dir / "imu.log").string()},
                dir / "console.txt"),
      1);
  EXPECT_NE(slurp(dir / "console.txt").find("imu.csv:5002"), std::string::npos) << slurp(dir / "console.txt");
  // THEN no partial file under the name, and nothing else left behind
  EXPECT_FALSE(std::filesystem::exists(dir / "imu.log"));
  EXPECT_EQ(names_in(dir),
            (std::vector<std::string>{"a.log", "backwards.log", "console.txt", "imu.csv", "out.log"}));
  // AND encode-csv refuses to write over its CSV, ins over its IMU file
  EXPECT_EQ(
      run_navgw({"log", "encode-csv", "--dbc", dbc, "--message", "IMU_RATES", "--csv",
                 (dir / "imu.csv").string(), "--map", "RATE_X=deg(wx)", "-o", (dir / "imu.csv").string()},
                dir / "console.txt"),
      1);
  EXPECT_NE(slurp(dir / "console.txt").find("refusing to overwrite an input"), std::string::npos);
  EXPECT_EQ(run_navgw({"ins", "--imu", (dir / "imu.csv").string(), "--init", "0,51,0,10,0,0,0,0,0,0", "--out",
                       (dir / "imu.csv").string()},
                      dir / "console.txt"),
            1);
  EXPECT_NE(slurp(dir / "console.txt").find("refusing to overwrite an input"), std::string::npos);
  const std::string csv = slurp(dir / "imu.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5002);
}

TEST(StateFileCli, AnUnwritableStatePathStopsNavgwRunAtStartNamingTheKey) {
  // GIVEN the shipped configuration with a state file in a directory that does not exist
  const std::filesystem::path dir = test_dir("run_state_unwritable");
  std::string text = slurp(kSource + "/gateway/config/vehicle_sensors.toml");
  for (std::size_t p; (p = text.find("../../dbc/")) != std::string::npos;)
    text.replace(p, std::string("../../dbc/").size(), kSource + "/dbc/");
  const std::string pose = "heading_deg = 90.0\n";
  const std::size_t at = text.find(pose);
  ASSERT_NE(at, std::string::npos);
  const std::filesystem::path state = dir / "missing" / "state.toml";
  text.insert(at + pose.size(), "state_file = \"" + state.string() + "\"\n");
  std::ofstream(dir / "config.toml") << text;
  // WHEN navgw run starts THEN it stops at once (before opening any bus) with status 2, naming the key
  EXPECT_EQ(
      run_navgw({"run", "--config", (dir / "config.toml").string(), "--duration", "5"}, dir / "console.txt"),
      2);
  EXPECT_NE(
      slurp(dir / "console.txt").find("init.state_file = \"" + state.string() + "\": cannot be written"),
      std::string::npos)
      << slurp(dir / "console.txt");
}

// ---------------------------------------------------------------------------------------------------------
// navgw replay under signals

// A simulated urban drive of `seconds` (its log and truth in `dir`), made once per test.
void simulate(const std::filesystem::path& dir, int seconds) {
  ASSERT_EQ(run_navgw({"sim", "urban", "--duration", std::to_string(seconds), "--seed", "5", "--dbc",
                       kSource + "/dbc/vehicle_sensors.dbc", "--out-log", (dir / "drive.log").string(),
                       "--truth", (dir / "truth.csv").string()},
                      dir / "sim.txt"),
            0)
      << slurp(dir / "sim.txt");
}

std::vector<std::string> replay_args(const std::filesystem::path& dir, const std::filesystem::path& out,
                                     bool truth, bool realtime) {
  std::vector<std::string> args{
      "replay", "--config",  kSource + "/gateway/config/vehicle_sensors.toml", (dir / "drive.log").string(),
      "--out",  out.string()};
  if (truth) args.insert(args.end(), {"--truth", (dir / "truth.csv").string()});
  if (realtime) args.emplace_back("--realtime");
  return args;
}

// Every file of a replay directory that exists is complete: nav.log lines all frames, the CSV loads, the
// GPX and SVG documents and the GeoJSON and summary.json documents parse to their end.
void expect_complete_where_present(const std::filesystem::path& out) {
  for (const std::string& name : names_in(out)) {
    const std::filesystem::path file = out / name;
    const std::string text = slurp(file);
    SCOPED_TRACE(name);
    if (name == "nav.log") {
      can::CandumpReader reader{std::string_view(text)};
      can::CandumpRecord r;
      while (reader.next(r) != can::ReadResult::kEnd) {
      }
      EXPECT_EQ(reader.stats().bad_lines, 0U);
      EXPECT_TRUE(text.empty() || text.back() == '\n');
    } else if (name == "trajectory.csv") {
      EXPECT_TRUE(load_trajectory_csv(file).ok());
      EXPECT_EQ(text.back(), '\n');
    } else if (name.ends_with(".json") || name.ends_with(".geojson")) {
      EXPECT_NO_THROW((void)test::parse_json(text));
    } else if (name.ends_with(".gpx") || name.ends_with(".svg")) {
      EXPECT_NO_THROW((void)test::parse_xml(text));
    } else {
      EXPECT_TRUE(name.starts_with(".") && name.ends_with(".tmp")) << "a file replay does not write";
    }
  }
}

TEST(ReplaySignals, SigtermOrSigintMidRunCompletesEveryFileAndExitsNonZero) {
  const std::filesystem::path dir = test_dir("replay_sigterm");
  simulate(dir, 60);
  for (const int signo : {SIGTERM, SIGINT}) {
    const std::filesystem::path out = dir / (signo == SIGTERM ? "term" : "int");
    // GIVEN a replay in real time of a 60 s drive, with a truth
    const pid_t pid = start_navgw(replay_args(dir, out, true, true), dir / "console.txt");
    // WHEN the signal arrives after 3 s
    std::this_thread::sleep_for(std::chrono::seconds(3));
    ASSERT_EQ(::kill(pid, signo), 0);
    const int status = wait_for(pid);
    // THEN navgw exits with 128 + the signal and says why
    ASSERT_TRUE(WIFEXITED(status)) << slurp(dir / "console.txt");
    EXPECT_EQ(WEXITSTATUS(status), 128 + signo) << slurp(dir / "console.txt");
    EXPECT_NE(slurp(dir / "console.txt").find("interrupted by signal"), std::string::npos)
        << slurp(dir / "console.txt");
    // AND every file is there and complete, the GPX and GeoJSON closed, nothing else left
    EXPECT_EQ(names_in(out),
              (std::vector<std::string>{"errors.svg", "nav.log", "summary.json", "trajectory.csv",
                                        "trajectory.geojson", "trajectory.gpx", "trajectory.svg"}));
    expect_complete_where_present(out);
    // AND summary.json records the interruption, with fewer frames than the log holds and solutions
    const test::Json summary = test::parse_json(slurp(out / "summary.json"));
    EXPECT_TRUE(summary["interrupted"].boolean);
    const std::string log = slurp(dir / "drive.log");
    EXPECT_LT(summary["frames"]["input"].number,
              static_cast<double>(std::count(log.begin(), log.end(), '\n')));
    EXPECT_GT(summary["solutions"]["count"].number, 0.0);
    EXPECT_GT(test::parse_xml(slurp(out / "trajectory.gpx")).find_all("trkpt").size(), 0U);
  }
}

TEST(ReplaySignals, ASignalEndsAReplayThatWaitsForStandardInput) {
  const std::filesystem::path dir = test_dir("replay_stdin_sigterm");
  simulate(dir, 20);
  std::string head;
  {
    std::ifstream log(dir / "drive.log");
    std::string line;
    for (int i = 0; i < 5000 && std::getline(log, line); ++i)
      head += line + "\n";
  }
  // GIVEN a replay of standard input from a producer that sent 5,000 frames and keeps the pipe open
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t pid = start_navgw({"replay", "--config", kSource + "/gateway/config/vehicle_sensors.toml", "-",
                                 "--out", (dir / "out").string()},
                                dir / "console.txt", pipe_fds[0]);
  ::close(pipe_fds[0]);
  const auto previous_sigpipe = std::signal(SIGPIPE, SIG_IGN);  // should navgw be gone already
  ASSERT_EQ(::write(pipe_fds[1], head.data(), head.size()), static_cast<ssize_t>(head.size()));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // WHEN SIGTERM arrives while it waits for more
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const int status = wait_for(pid);
  const double wait_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ::close(pipe_fds[1]);
  std::signal(SIGPIPE, previous_sigpipe);
  // THEN it ends at once (it polls the request every 50 ms), with 143 and complete files
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143) << slurp(dir / "console.txt");
  EXPECT_LT(wait_s, 2.0);
  expect_complete_where_present(dir / "out");
  const test::Json summary = test::parse_json(slurp(dir / "out" / "summary.json"));
  EXPECT_TRUE(summary["interrupted"].boolean);
  EXPECT_GT(summary["frames"]["input"].number, 0.0);
  EXPECT_LE(summary["frames"]["input"].number, 5000.0);
}

TEST(ReplaySignals, ARerunRemovesThePreviousRunsFilesAndSigkillLeavesNoTruncatedFile) {
  const std::filesystem::path dir = test_dir("replay_rerun");
  simulate(dir, 60);
  const std::filesystem::path out = dir / "out";
  // GIVEN a complete replay with a truth (it writes errors.svg)
  ASSERT_EQ(run_navgw(replay_args(dir, out, true, false), dir / "console.txt"), 0)
      << slurp(dir / "console.txt");
  ASSERT_TRUE(std::filesystem::exists(out / "errors.svg"));
  // WHEN it is rerun without a truth, in real time, and killed outright after 3 s
  const pid_t pid = start_navgw(replay_args(dir, out, false, true), dir / "console.txt");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  const int status = wait_for(pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  // THEN no file of the first run survives beside the second's, and no file under a final name is
  // truncated: the final names are absent (what is left are the killed run's temporaries)
  for (const std::string_view name : kReplayFileNames)
    EXPECT_FALSE(std::filesystem::exists(out / name)) << name;
  EXPECT_FALSE(std::filesystem::exists(out / "nav.log"));
  expect_complete_where_present(out);
  // AND a complete rerun without a truth leaves exactly its own files: no errors.svg, no temporaries
  ASSERT_EQ(run_navgw(replay_args(dir, out, false, false), dir / "console.txt"), 0)
      << slurp(dir / "console.txt");
  EXPECT_EQ(names_in(out),
            (std::vector<std::string>{"nav.log", "summary.json", "trajectory.csv", "trajectory.geojson",
                                      "trajectory.gpx", "trajectory.svg"}));
  expect_complete_where_present(out);
  EXPECT_FALSE(test::parse_json(slurp(out / "summary.json"))["interrupted"].boolean);
  // AND a rerun that fails on its truth file leaves the previous run's files as they were
  const std::string summary = slurp(out / "summary.json");
  std::ofstream(dir / "bad_truth.csv") << "t,lat_deg\n1,x\n";
  std::vector<std::string> bad_truth = replay_args(dir, out, false, false);
  bad_truth.insert(bad_truth.end(), {"--truth", (dir / "bad_truth.csv").string()});
  EXPECT_EQ(run_navgw(bad_truth, dir / "console.txt"), 1) << slurp(dir / "console.txt");
  EXPECT_NE(slurp(dir / "console.txt").find("bad_truth.csv"), std::string::npos)
      << slurp(dir / "console.txt");
  EXPECT_EQ(names_in(out),
            (std::vector<std::string>{"nav.log", "summary.json", "trajectory.csv", "trajectory.geojson",
                                      "trajectory.gpx", "trajectory.svg"}));
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  // AND a replay whose output directory holds its own log is refused before anything is removed
  std::filesystem::copy_file(dir / "drive.log", out / "nav.log",
                             std::filesystem::copy_options::overwrite_existing);
  const std::vector<std::string> before = names_in(out);
  std::vector<std::string> args = replay_args(dir, out, false, false);
  args[3] = (out / "nav.log").string();
  EXPECT_EQ(run_navgw(args, dir / "console.txt"), 1);
  EXPECT_NE(slurp(dir / "console.txt").find("nav.log is the input"), std::string::npos)
      << slurp(dir / "console.txt");
  EXPECT_EQ(names_in(out), before);
}

}  // namespace
}  // namespace navgw::gw
