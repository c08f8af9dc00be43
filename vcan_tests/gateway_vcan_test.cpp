// The gateway end to end against the real kernel: a simulated drive is played onto vcan0 by canplayer in
// real time, `navgw run` navigates from it and sends its frames on the same bus, candump records the bus.
// The capture is then checked against `navgw replay` of the same log (run in-process here) and against
// what was injected: sensor dropout, corrupted and short frames, the interface going down, a flood of
// foreign ids, a malformed configuration, a corrupt state file; and the demo, whose live view must not
// disturb the player it shows.
#include <gtest/gtest.h>

#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/codec.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/solution_decoder.hpp"
#include "navgw/gateway/state_file.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/replay.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"
#include "vcan_support.hpp"

namespace navgw::vcan {
namespace {

const std::string kSource = NAVGW_SOURCE_DIR;
const std::string kNavgw = NAVGW_BINARY;
const std::string kConfig = kSource + "/gateway/config/vehicle_sensors.toml";
const std::string kOutputDbc = kSource + "/dbc/nav_output.dbc";
const std::string kSensorDbc = kSource + "/dbc/vehicle_sensors.dbc";
constexpr std::uint32_t kWheelSpeeds = 0xB0;
constexpr std::uint32_t kImuRates = 0x170;
constexpr std::uint32_t kImuAccel = 0x171;
constexpr std::uint32_t kNavStatus = 0x600;
constexpr std::uint32_t kNavTime = 0x601;
constexpr std::uint32_t kNavLatitude = 0x602;  // 100 Hz

// Where the example configuration starts (Munich, facing east): 3 s parked, then 60 m, a left turn,
// 40 m, a stop. About 17 s of drive.
constexpr const char* kScenario = R"(name = "vcan test drive"
[start]
lat_deg = 48.137154
lon_deg = 11.576124
h_m = 567.0
heading_deg = 90.0
[[segment]]
type = "stop"
duration_s = 3
park = true
[[segment]]
type = "speed"
speed_kmh = 40
accel_mps2 = 2.0
[[segment]]
type = "straight"
distance_m = 60
[[segment]]
type = "turn"
direction = "left"
radius_m = 20
angle_deg = 90
[[segment]]
type = "straight"
distance_m = 40
[[segment]]
type = "speed"
speed_kmh = 0
accel_mps2 = 2.5
[[segment]]
type = "stop"
duration_s = 1
)";

// Output slots (100 per second) that a live-vs-replay comparison must cover, per second of drive: the rest
// is the start before the first wheel frame gives a position and slots skipped while the guest stalled
// (a User-Mode Linux guest on two shared cores stalls for tens of milliseconds, more under a flood).
constexpr double kComparedPerSecond = 60.0;

bool is_output(std::uint32_t id) {
  // dbc/nav_output.dbc: 0x600-0x610, the integrity frames 0x612, 0x613 and NAV_EVENTS 0x614
  return id >= 0x600 && id <= 0x614;
}

struct Record {
  std::int64_t t_ns = 0;
  std::string iface;
  can::Frame frame;
};

std::vector<Record> read_log(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  can::CandumpReader reader(in);
  std::vector<Record> out;
  can::CandumpRecord r;
  for (can::ReadResult res; (res = reader.next(r)) != can::ReadResult::kEnd;) {
    EXPECT_EQ(res, can::ReadResult::kRecord) << path << ":" << reader.last_error().line;
    if (res == can::ReadResult::kRecord) out.push_back({r.t_ns, std::string(r.iface), r.frame});
  }
  return out;
}

void write_log(const std::string& path, const std::vector<Record>& records) {
  std::ofstream out(path);
  can::CandumpWriter writer(out);
  for (const Record& r : records) {
    can::CandumpRecord c;
    c.t_ns = r.t_ns;
    c.time = can::CandumpTime::kSeconds;
    c.iface = r.iface;
    c.frame = r.frame;
    writer.write(c);
  }
  ASSERT_TRUE(out);
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

// The scenario simulated into scratch files: the log and the truth.
struct Drive {
  std::string log;
  std::string truth;
  std::vector<Record> records;
  double duration_s = 0.0;
};

Drive simulate() {
  Drive d;
  const std::string scenario = scratch("scenario.toml");
  std::ofstream(scenario) << kScenario;
  d.log = scratch("drive.log");
  d.truth = scratch("truth.csv");
  EXPECT_EQ(sh("'" + kNavgw + "' sim --scenario '" + scenario + "' --dbc '" + kSensorDbc + "' --out-log '" +
               d.log + "' --truth '" + d.truth + "' 2>" + scratch("sim.err")),
            0)
      << read_file(scratch("sim.err"));
  d.records = read_log(d.log);
  EXPECT_GT(d.records.size(), 1000U);
  if (!d.records.empty()) d.duration_s = seconds(d.records.back().t_ns - d.records.front().t_ns);
  return d;
}

// navgw's last counters line ("rx N frames (...); rejected: ...; kernel rx drops N; mode M"): the totals.
std::string last_counters_line(const std::string& log) {
  const std::size_t at = log.rfind("] rx ");
  if (at == std::string::npos) return "";
  return log.substr(at, log.find('\n', at) - at);
}

struct LiveRun {
  int status = -1;
  std::vector<Record> capture;
  std::string run_log;
};

// Plays `log` onto vcan0 (or onto vcan1 routed to vcan0 by the kernel's CAN gateway, so that vcan0 can go
// down without stopping the player) while navgw runs on vcan0 for the drive's length plus 3 s and candump
// records vcan0. `during` is a shell command run alongside the player.
// Replaces every occurrence of `from` in `text`; returns how many there were.
std::size_t replace_all(std::string& text, const std::string& from, const std::string& to) {
  std::size_t n = 0;
  for (std::size_t p = 0; (p = text.find(from, p)) != std::string::npos; p += to.size(), ++n)
    text.replace(p, from.size(), to);
  return n;
}

// The shipped configuration on dead reckoning, for the live-vs-replay comparisons: the guest's timing
// jitter (tens of ms under load) shifts each solution by jitter x speed, the kinematic bound their
// tolerances use, and that bounds dead reckoning; the Kalman filter also carries jitter-shifted odometer
// innovations into its calibration states (1 m against a 0.8 m bound at 20 ms), which those tolerances
// do not model. The filter runs live in the other tests.
std::string dead_reckoning_config() {
  std::string text = read_file(kConfig);
  EXPECT_EQ(replace_all(text, "mode = \"auto\"", "mode = \"dead_reckoning\""), 1U);
  EXPECT_GT(replace_all(text, "../../dbc/", kSource + "/dbc/"), 0U);
  const std::string config = scratch("dead_reckoning.toml");
  std::ofstream(config) << text;
  return config;
}

// play = false: the caller plays the drive itself (on vcan0, from 1 s into the run on).
LiveRun run_live(const std::string& log, double duration_s, const std::string& during = "",
                 bool through_cangw = false, const std::string& config = kConfig, bool play = true) {
  LiveRun r;
  const std::string capture = scratch("capture.log");
  r.run_log = scratch("navgw.log");
  const auto run_s = static_cast<int>(std::ceil(duration_s)) + 3;
  std::string script = "set -u\n";
  // Room for a capture of several seconds should the guest stall (candump -r is capped by rmem_max).
  script += "sysctl -q -w net.core.rmem_max=8388608 2>/dev/null\n";
  if (through_cangw) script += "cangw -A -s vcan1 -d vcan0 -e || exit 90\n";
  // -D: keep going while vcan0 is down; -d: report frames the capture itself lost (as DROPCOUNT lines).
  script += "candump -L -D -d -r 8388608 vcan0 > '" + capture + "' & dump=$!\n";
  script += "'" + kNavgw + "' run --config '" + config + "' --duration " + std::to_string(run_s) + " > '" +
            r.run_log + "' 2>&1 & gateway=$!\n";
  script += "sleep 1\n";
  if (!during.empty()) script += "( " + during + " ) &\n";
  if (play)
    script += "canplayer -I '" + log + "' " + (through_cangw ? "vcan1" : "vcan0") + "=can0 || exit 91\n";
  // candump may lag behind a loaded guest: stop it once the capture has stopped growing.
  script += "wait $gateway; rc=$?\n";
  script += "size=-1; for i in $(seq 50); do s=$(wc -c < '" + capture +
            "'); [ \"$s\" = \"$size\" ] && break; size=$s; sleep 0.2; done\n";
  script += "kill $dump\nwait $dump\nexit $rc\n";
  const std::string file = scratch("live.sh");
  std::ofstream(file) << script;
  r.status = sh("sh '" + file + "'");
  EXPECT_EQ(read_file(capture).find("DROPCOUNT"), std::string::npos)
      << "candump lost frames: the machine was too loaded to capture the bus";
  EXPECT_NE(last_counters_line(read_file(r.run_log)).find("kernel rx drops 0;"), std::string::npos)
      << "navgw's socket lost frames:\n"
      << read_file(r.run_log);
  r.capture = read_log(capture);
  // Everything navgw sent is in the capture (the tx total of its last counters line).
  const std::string totals = last_counters_line(read_file(r.run_log));
  const std::size_t tx = totals.find("tx ");
  EXPECT_NE(tx, std::string::npos) << totals;
  if (tx != std::string::npos) {
    const auto sent = std::stoull(totals.substr(tx + 3));  // "tx N sent"
    const auto captured = static_cast<std::size_t>(std::count_if(
        r.capture.begin(), r.capture.end(), [](const Record& x) { return is_output(x.frame.id); }));
    EXPECT_EQ(captured, sent) << "navgw's frames missing from the capture";
  }
  return r;
}

// Capture time minus log time of the drive's first frame, found in the capture by id and payload.
std::optional<std::int64_t> offset_ns(const Drive& drive, const std::vector<Record>& capture) {
  const can::Frame& first = drive.records.front().frame;
  for (const Record& c : capture) {
    if (c.frame.id == first.id && c.frame.len == first.len &&
        std::equal(first.data.begin(), first.data.begin() + first.len, c.frame.data.begin()))
      return c.t_ns - drive.records.front().t_ns;
  }
  return std::nullopt;
}

// The largest |capture time - offset - log time| over the played frames, matched in order (the kernel
// keeps their order): how far the player's timing strayed.
double playback_jitter_s(const std::vector<Record>& played, const std::vector<Record>& capture,
                         std::int64_t offset) {
  std::size_t k = 0;
  double jitter = 0.0;
  for (const Record& c : capture) {
    if (is_output(c.frame.id) || k >= played.size()) continue;
    EXPECT_EQ(c.frame.id, played[k].frame.id) << "played frame " << k;
    jitter = std::max(jitter, std::abs(seconds(c.t_ns - offset - played[k].t_ns)));
    ++k;
  }
  EXPECT_EQ(k, played.size()) << "played frames missing from the capture";
  return jitter;
}

std::vector<gw::Solution> decode_solutions(const std::vector<Record>& records, double minus_s = 0.0) {
  gw::SolutionDecoder decoder(gw::load_dbc_or_throw(kOutputDbc));
  std::vector<gw::Solution> out;
  const auto add = [&](std::optional<gw::Solution> s) {
    if (!s) return;
    s->t_s -= minus_s;
    out.push_back(*s);
  };
  for (const Record& r : records)
    if (is_output(r.frame.id)) add(decoder.feed(r.frame));
  add(decoder.finish());
  EXPECT_EQ(decoder.counters().rejected_e2e, 0U);
  return out;
}

std::vector<Record> replay(const std::string& log, const std::string& config_file = kConfig) {
  gw::Config config = gw::load_config(config_file);
  gw::ReplayOptions o;
  o.log = log;
  o.out_dir = scratch("replay");
  const gw::ReplayResult r = gw::run_replay(config, o);
  EXPECT_GT(r.output_frames, 0U);
  return read_log(o.out_dir.string() + "/nav.log");
}

// Decodes the frames of one output message and reads their signals by name.
class MessageReader {
 public:
  explicit MessageReader(const std::string& message)
      : codec_(gw::load_dbc_or_throw(kOutputDbc)), mc_(codec_.find(message)) {
    EXPECT_NE(mc_, nullptr) << message;
    if (mc_ != nullptr) values_.resize(mc_->signal_count());
  }
  // Decodes `frame` if it is a frame of the message.
  bool read(const can::Frame& frame) {
    if (mc_ == nullptr || frame.id != mc_->message().id()) return false;
    mc_->decode(frame, values_);
    return true;
  }
  [[nodiscard]] double operator[](std::string_view signal) const {
    for (std::size_t i = 0; mc_ != nullptr && i < mc_->message().signals().size(); ++i)
      if (mc_->message().signals()[i].name == signal) return values_[i].value;
    ADD_FAILURE() << "no signal " << signal;
    return std::numeric_limits<double>::quiet_NaN();
  }

 private:
  can::Codec codec_;
  const can::MessageCodec* mc_;
  std::vector<can::SignalValue> values_;
};

// The last value of a NAV_DIAGNOSTICS signal in the capture.
double last_diagnostic(const std::vector<Record>& capture, const std::string& signal) {
  MessageReader diagnostics("NAV_DIAGNOSTICS");
  double value = -1.0;
  for (const Record& r : capture)
    if (diagnostics.read(r.frame)) value = diagnostics[signal];
  return value;
}

// The output frames grouped into slots: NAV_STATUS (when due) and NAV_TIME open a slot.
struct Slot {
  std::int64_t time_ms = -1;  // SOLUTION_TIME
  std::vector<std::uint32_t> ids;
};

std::vector<Slot> slots(const std::vector<Record>& records) {
  MessageReader time("NAV_TIME");
  std::vector<Slot> out;
  for (const Record& r : records) {
    const std::uint32_t id = r.frame.id;
    if (!is_output(id)) continue;
    const bool opens = id == kNavStatus ||
                       (id == kNavTime &&
                        !(out.size() > 0 && out.back().ids.size() == 1 && out.back().ids[0] == kNavStatus));
    if (opens || out.empty()) out.emplace_back();
    out.back().ids.push_back(id);
    if (time.read(r.frame)) out.back().time_ms = std::llround(time["SOLUTION_TIME"] * 1000.0);
  }
  return out;
}

// Solution `s` against the replay's solutions interpolated to its time: horizontal metres and heading
// radians; nullopt outside the replay's span or without positions.
struct Difference {
  double horizontal_m = 0.0;
  double heading_rad = 0.0;
};
std::optional<Difference> against(const gw::Solution& s, const std::vector<gw::Solution>& replay) {
  if (!gw::has_position(s)) return std::nullopt;
  const auto it = std::lower_bound(replay.begin(), replay.end(), s.t_s,
                                   [](const gw::Solution& a, double t) { return a.t_s < t; });
  if (it == replay.begin() || it == replay.end()) return std::nullopt;
  const gw::Solution& a = *(it - 1);
  const gw::Solution& b = *it;
  if (!gw::has_position(a) || !gw::has_position(b)) return std::nullopt;
  const double w = (s.t_s - a.t_s) / (b.t_s - a.t_s);
  const double lat = a.lat_rad + w * (b.lat_rad - a.lat_rad);
  const double lon = a.lon_rad + w * (b.lon_rad - a.lon_rad);
  const nav::RadiiOfCurvature radii = nav::radii_of_curvature(lat);
  const double dn = (s.lat_rad - lat) * (radii.R_N_m + s.h_m);
  const double de = (s.lon_rad - lon) * (radii.R_E_m + s.h_m) * std::cos(lat);
  const double dpsi_ab = std::remainder(b.heading_rad - a.heading_rad, 2.0 * std::numbers::pi);
  const double psi = a.heading_rad + w * dpsi_ab;
  return Difference{std::hypot(dn, de),
                    std::abs(std::remainder(s.heading_rad - psi, 2.0 * std::numbers::pi))};
}

// Total variation and maximum of |speed| and |yaw rate| along the truth.
struct Motion {
  double speed_variation_mps = 0.0, max_speed_mps = 0.0;
  double rate_variation_radps = 0.0, max_rate_radps = 0.0;
};
Motion motion_of(const std::string& truth_csv) {
  const gw::TrajectoryLoad t = gw::load_trajectory_csv(truth_csv);
  EXPECT_TRUE(t.ok());
  Motion m;
  double last_speed = 0.0, last_rate = 0.0;
  for (std::size_t i = 1; i < t.points.size(); ++i) {
    const gw::TrajectoryPoint& p = t.points[i];
    const double speed = std::hypot(p.vn_mps, p.ve_mps);
    const double rate = std::remainder(p.yaw_rad - t.points[i - 1].yaw_rad, 2.0 * std::numbers::pi) /
                        (p.t_s - t.points[i - 1].t_s);
    if (i > 1) {
      m.speed_variation_mps += std::abs(speed - last_speed);
      m.rate_variation_radps += std::abs(rate - last_rate);
    }
    m.max_speed_mps = std::max(m.max_speed_mps, speed);
    m.max_rate_radps = std::max(m.max_rate_radps, std::abs(rate));
    last_speed = speed;
    last_rate = rate;
  }
  return m;
}

// GIVEN a simulated drive played onto vcan0 in real time, WHEN navgw runs on vcan0, THEN its frames agree
// with `navgw replay` of the same log: the same ids in the same order in every slot, and positions and
// headings within what the playback jitter J explains. Tolerance derivation: the dead reckoner integrates
// v dt between frame timestamps; moving every timestamp by at most J changes the integral by at most
// J (TV(v) + v_max) (summation by parts; TV the total variation of the speed), and the heading by
// J (TV(omega) + omega_max); plus one 10 ms output slot of motion for the different slot phases
// (live slots lie on the kernel clock's 10 ms grid, replay slots on the log's), plus the 1e-7 deg
// (1.1 cm) and 1e-4 rad quantization of the output frames.
TEST(GatewayVcan, LiveOutputAgreesWithReplayOfTheSameLog) {
  const Drive drive = simulate();
  const std::string config = dead_reckoning_config();
  const LiveRun live = run_live(drive.log, drive.duration_s, "", false, config);
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  const std::optional<std::int64_t> offset = offset_ns(drive, live.capture);
  ASSERT_TRUE(offset.has_value()) << "the played log's first frame is not in the capture";
  const double jitter_s = playback_jitter_s(drive.records, live.capture, *offset);
  const std::vector<Record> replayed = replay(drive.log, config);

  // Ids and frame order: every live slot has the id sequence of the replay slot of the same phase in the
  // second (which messages are due depends only on SOLUTION_TIME modulo their periods).
  std::map<std::int64_t, std::vector<std::uint32_t>> by_phase;
  for (const Slot& s : slots(replayed))
    if (s.time_ms >= 0) by_phase.emplace(s.time_ms % 1000, s.ids);
  ASSERT_EQ(by_phase.size(), 100U);
  // When the guest stalls, the scheduler sends only the latest slot of each message on catching up
  // (OutputScheduler): slots right after such a gap are not compared, and must stay rare.
  const std::vector<Slot> live_slots = slots(live.capture);
  std::size_t compared_slots = 0, catch_up = 0;
  for (std::size_t i = 2; i + 1 < live_slots.size(); ++i) {  // the first and last may be cut
    const Slot& s = live_slots[i];
    const Slot& before = live_slots[i - 1];
    if (s.time_ms < 0 || before.time_ms < 0 || s.time_ms - before.time_ms != 10) {
      ++catch_up;
      continue;
    }
    ASSERT_EQ(s.time_ms % 10, 0) << "slots lie on the 10 ms grid";
    EXPECT_EQ(s.ids, by_phase.at(s.time_ms % 1000)) << "slot at " << s.time_ms << " ms";
    ++compared_slots;
  }
  std::printf("%zu slots compared, %zu after a stall\n", compared_slots, catch_up);
  // Not a vacuous comparison: most of the drive's 100 slots per second are compared.
  EXPECT_GT(compared_slots, static_cast<std::size_t>(kComparedPerSecond * drive.duration_s));
  EXPECT_LT(catch_up, compared_slots / 10);

  // Values.
  const Motion m = motion_of(drive.truth);
  const double slot_s = 0.010;
  const double position_tolerance_m =
      jitter_s * (m.speed_variation_mps + m.max_speed_mps) + slot_s * m.max_speed_mps + 0.05;
  const double heading_tolerance_rad =
      jitter_s * (m.rate_variation_radps + m.max_rate_radps) + slot_s * m.max_rate_radps + 2e-4;
  const std::vector<gw::Solution> ref = decode_solutions(replayed);
  const std::vector<gw::Solution> got = decode_solutions(live.capture, seconds(*offset));
  double worst_m = 0.0, worst_rad = 0.0;
  std::size_t compared = 0;
  for (const gw::Solution& s : got) {
    const std::optional<Difference> d = against(s, ref);
    if (!d) continue;
    worst_m = std::max(worst_m, d->horizontal_m);
    worst_rad = std::max(worst_rad, d->heading_rad);
    ++compared;
  }
  std::printf(
      "playback jitter %.2f ms; live vs replay: %zu solutions, worst %.3f m (tolerance %.3f m), "
      "%.5f rad (tolerance %.5f rad)\n",
      jitter_s * 1e3, compared, worst_m, position_tolerance_m, worst_rad, heading_tolerance_rad);
  EXPECT_GT(compared, static_cast<std::size_t>(kComparedPerSecond * drive.duration_s));
  EXPECT_LE(worst_m, position_tolerance_m);
  EXPECT_LE(worst_rad, heading_tolerance_rad);
}

// GIVEN the wheel speeds stop 8 s into the drive, THEN NAV_STATUS reports WHEELS_TIMEOUT within two wheel
// cycles (2 x 20 ms) plus one status period (100 ms) plus the playback jitter, the filter coasting on.
TEST(GatewayVcan, WheelDropoutShowsInTheStatusFrame) {
  const Drive drive = simulate();
  std::vector<Record> cut;
  const std::int64_t stop_ns = drive.records.front().t_ns + 8'000'000'000;
  for (const Record& r : drive.records)
    if (r.frame.id != kWheelSpeeds || r.t_ns < stop_ns) cut.push_back(r);
  const std::string log = scratch("dropout.log");
  write_log(log, cut);
  const LiveRun live = run_live(log, drive.duration_s);
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  const std::optional<std::int64_t> offset = offset_ns(drive, live.capture);
  ASSERT_TRUE(offset.has_value());
  const double jitter_s = playback_jitter_s(cut, live.capture, *offset);

  // The last wheel frame the kernel delivered, and the longest gap between wheel frames before it: a
  // timeout before the dropout is correct only if the kernel itself saw more than two cycles of silence.
  std::int64_t last_wheels_ns = 0;
  double longest_gap_s = 0.0;
  for (const Record& r : live.capture) {
    if (r.frame.id != kWheelSpeeds) continue;
    if (last_wheels_ns != 0) longest_gap_s = std::max(longest_gap_s, seconds(r.t_ns - last_wheels_ns));
    last_wheels_ns = r.t_ns;
  }
  constexpr double kTwoWheelCycles_s = 2 * 0.020;
  MessageReader status("NAV_STATUS");
  std::optional<std::int64_t> flagged_ns;
  bool flagged_before = false;
  for (const Record& r : live.capture) {
    if (!status.read(r.frame)) continue;
    const bool timeout = status["WHEELS_TIMEOUT"] == 1.0;
    // Before the dropout, from the first wheel frame on (the wheels start timed out).
    if (r.t_ns < last_wheels_ns && r.t_ns > *offset + drive.records.front().t_ns + 2'000'000'000 && timeout)
      flagged_before = true;
    if (r.t_ns > last_wheels_ns && timeout && !flagged_ns) {
      flagged_ns = r.t_ns;
      // The filter coasts on the IMU (no absolute aiding: NAV_MODE coasting, 5) while its accuracy lasts.
      EXPECT_EQ(status["NAV_MODE"], 5.0) << "the filter coasting without wheels";
    }
  }
  ASSERT_TRUE(flagged_ns.has_value()) << "WHEELS_TIMEOUT never set";
  const double delay_s = seconds(*flagged_ns - last_wheels_ns);
  std::printf("wheel timeout flagged %.1f ms after the last wheel frame (jitter %.2f ms)\n", delay_s * 1e3,
              jitter_s * 1e3);
  EXPECT_LE(delay_s, kTwoWheelCycles_s + 0.100 + jitter_s + 0.010);
  if (flagged_before) {
    EXPECT_GT(longest_gap_s, kTwoWheelCycles_s) << "a wheel timeout while the wheel frames kept coming";
  }
}

// GIVEN frames with a corrupted CRC, repeated frames (same alive counter) and short frames (4 of 8 bytes,
// with a CRC valid over what was sent), THEN each is rejected and counted by reason in NAV_DIAGNOSTICS. A
// bad CRC leaves the counter reference where it was, so the next good frame of that message counts as a
// counter jump too (max_counter_step 1).
TEST(GatewayVcan, CorruptedRepeatedAndShortFramesAreRejectedAndCounted) {
  const Drive drive = simulate();
  const can::Codec sensors(gw::load_dbc_or_throw(kSensorDbc));
  const can::MessageCodec* wheels = sensors.find(kWheelSpeeds, false);
  ASSERT_NE(wheels, nullptr);
  const can::E2eFromDbc wheel_e2e = can::e2e_profile_from_dbc(wheels->message());
  ASSERT_TRUE(wheel_e2e.profile.has_value());
  const can::E2eCodec wheel_codec(*wheel_e2e.profile);
  std::vector<Record> played;
  std::size_t rates = 0, accels = 0, wheel_frames = 0;
  std::uint64_t bad_crc = 0, repeated = 0, short_frames = 0;
  for (const Record& r : drive.records) {
    Record x = r;
    if (r.frame.id == kImuRates && ++rates % 50 == 0) {
      x.frame.data[0] ^= 0x5AU;
      ++bad_crc;
    }
    played.push_back(x);
    if (r.frame.id == kImuAccel && ++accels % 70 == 0) {
      Record again = r;
      again.t_ns += 1'000'000;
      played.push_back(again);
      ++repeated;
    }
    if (r.frame.id == kWheelSpeeds && ++wheel_frames % 40 == 0) {
      played.back().frame.len = 4;
      wheel_codec.set_checksum(played.back().frame);
      ++short_frames;
    }
  }
  std::stable_sort(played.begin(), played.end(),
                   [](const Record& a, const Record& b) { return a.t_ns < b.t_ns; });
  const std::string log = scratch("corrupted.log");
  write_log(log, played);
  const LiveRun live = run_live(log, drive.duration_s);
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  EXPECT_EQ(last_diagnostic(live.capture, "REJECTED_CHECKSUM"), static_cast<double>(bad_crc));
  EXPECT_EQ(last_diagnostic(live.capture, "REJECTED_COUNTER"), static_cast<double>(bad_crc + repeated));
  EXPECT_EQ(last_diagnostic(live.capture, "REJECTED_LENGTH"), static_cast<double>(short_frames));
  EXPECT_GT(bad_crc, 10U);
  EXPECT_GT(repeated, 10U);
  EXPECT_GT(short_frames, 10U);
  // The log line says the same.
  const std::string line = "rejected: " + std::to_string(bad_crc) + " checksum, " +
                           std::to_string(bad_crc + repeated) + " counter, " + std::to_string(short_frames) +
                           " length";
  EXPECT_NE(last_counters_line(read_file(live.run_log)).find(line), std::string::npos)
      << line << "\n"
      << read_file(live.run_log);
}

// GIVEN vcan0 goes down for a second in the middle of the drive (the player sends on vcan1, routed to
// vcan0 by the kernel's CAN gateway, and so keeps going), THEN navgw keeps running, reports the link, and
// its output resumes after the link is back.
TEST(GatewayVcan, InterfaceDownAndUpRecoversAndResumes) {
  const Drive drive = simulate();
  const LiveRun live = run_live(drive.log, drive.duration_s,
                                "sleep 6; ip link set vcan0 down; sleep 1; ip link set vcan0 up", true);
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  const std::string log = read_file(live.run_log);
  EXPECT_NE(log.find("down"), std::string::npos) << log;
  // The capture has a gap (candump sees nothing while the link is down); output frames follow it.
  std::int64_t gap_end_ns = 0;
  for (std::size_t i = 1; i < live.capture.size(); ++i)
    if (live.capture[i].t_ns - live.capture[i - 1].t_ns > 500'000'000) gap_end_ns = live.capture[i].t_ns;
  ASSERT_GT(gap_end_ns, 0) << "no gap in the capture: the link never went down";
  std::size_t outputs_after = 0, inputs_after = 0;
  for (const Record& r : live.capture) {
    if (r.t_ns < gap_end_ns) continue;
    ++(is_output(r.frame.id) ? outputs_after : inputs_after);
  }
  EXPECT_GT(inputs_after, 1000U);
  // 100 Hz navigation for the rest of the drive (at least 5 s of it): 8+ frames per 10 ms slot.
  EXPECT_GT(outputs_after, 5U * 100U * 8U);
  const std::vector<gw::Solution> after = decode_solutions(
      std::vector<Record>(std::find_if(live.capture.begin(), live.capture.end(),
                                       [&](const Record& r) { return r.t_ns >= gap_end_ns; }),
                          live.capture.end()));
  ASSERT_FALSE(after.empty());
  EXPECT_TRUE(
      std::any_of(after.begin(), after.end(), [](const gw::Solution& s) { return gw::has_position(s); }));
}

// GIVEN a flood of ids navgw does not map (cangen, as fast as the bus takes them) during the drive, THEN
// the kernel filters keep them from navgw (no unknown ids counted, no kernel drops) and its output agrees
// with the replay as without the flood.
TEST(GatewayVcan, AFloodOfForeignIdsChangesNothing) {
  const Drive drive = simulate();
  // Dead reckoning (see dead_reckoning_config): what is tested is that the foreign ids change nothing.
  const std::string config = dead_reckoning_config();
  const LiveRun live = run_live(drive.log, drive.duration_s,
                                "timeout 12 cangen vcan0 -I 3F0 -L 8 -D i -g 0.2 || true", false, config);
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  std::size_t foreign = 0;
  for (const Record& r : live.capture)
    if (r.frame.id == 0x3F0) ++foreign;
  EXPECT_GT(foreign, 5000U) << "the flood did not happen";
  const std::string totals = last_counters_line(read_file(live.run_log));
  EXPECT_NE(totals.find("0 unknown id, 0 unmapped"), std::string::npos) << totals;
  std::vector<Record> without_flood;
  for (const Record& r : live.capture)
    if (r.frame.id != 0x3F0) without_flood.push_back(r);
  const std::optional<std::int64_t> offset = offset_ns(drive, without_flood);
  ASSERT_TRUE(offset.has_value());
  const double jitter_s = playback_jitter_s(drive.records, without_flood, *offset);
  const Motion m = motion_of(drive.truth);
  const double tolerance_m =
      jitter_s * (m.speed_variation_mps + m.max_speed_mps) + 0.010 * m.max_speed_mps + 0.05;
  const std::vector<gw::Solution> ref = decode_solutions(replay(drive.log, config));
  double worst_m = 0.0;
  std::size_t compared = 0;
  for (const gw::Solution& s : decode_solutions(without_flood, seconds(*offset))) {
    if (const std::optional<Difference> d = against(s, ref)) {
      worst_m = std::max(worst_m, d->horizontal_m);
      ++compared;
    }
  }
  std::printf("%zu foreign frames; jitter %.2f ms; worst %.3f m (tolerance %.3f m)\n", foreign,
              jitter_s * 1e3, worst_m, tolerance_m);
  EXPECT_GT(compared, static_cast<std::size_t>(kComparedPerSecond * drive.duration_s));
  EXPECT_LE(worst_m, tolerance_m);
}

// GIVEN navgw running on vcan0 (no sensor traffic: its output slots run on their timer), WHEN a second
// process (cansend) sends one frame on navgw's NAV_STATUS id, THEN NAV_EVENTS shows FOREIGN_FRAMES = 1 and
// FOREIGN_TRANSMITTER = 1 from its next frame on (10 Hz) for 3 s, then 0 with the count kept; before it,
// navgw's own frames — which the kernel loops back to every other socket of the host, candump included —
// never counted; and the log names the id and the interface when it appears and when it has gone quiet.
TEST(GatewayVcan, ASecondTransmitterOnAnOutputIdShowsInNavEventsAndTheLog) {
  const std::string capture = scratch("capture.log");
  const std::string run_log = scratch("navgw.log");
  const std::string foreign = "600#0011223344556677";
  std::string script = "set -u\n";
  script += "candump -L vcan0 > '" + capture + "' & dump=$!\n";
  script +=
      "'" + kNavgw + "' run --config '" + kConfig + "' --duration 8 > '" + run_log + "' 2>&1 & gateway=$!\n";
  script += "sleep 3\ncansend vcan0 " + foreign + " || exit 91\n";
  script += "wait $gateway; rc=$?\nsleep 0.5\nkill $dump\nwait $dump\nexit $rc\n";
  const std::string file = scratch("foreign.sh");
  std::ofstream(file) << script;
  ASSERT_EQ(sh("sh '" + file + "'"), 0) << read_file(run_log);
  const std::vector<Record> records = read_log(capture);

  // The foreign frame, as the kernel stamped it.
  const auto sent = std::find_if(records.begin(), records.end(), [](const Record& r) {
    return r.frame.id == kNavStatus && r.frame.len == 8 && r.frame.data[0] == 0x00 &&
           r.frame.data[1] == 0x11 && r.frame.data[7] == 0x77;
  });
  ASSERT_NE(sent, records.end()) << "the foreign frame is not in the capture";
  const std::int64_t foreign_ns = sent->t_ns;
  MessageReader events("NAV_EVENTS");
  std::size_t before = 0;
  std::optional<double> flagged_after_s, cleared_after_s;
  for (const Record& r : records) {
    if (!events.read(r.frame)) continue;
    const double frames = events["FOREIGN_FRAMES"];
    const double flag = events["FOREIGN_TRANSMITTER"];
    const double since_s = seconds(r.t_ns - foreign_ns);
    if (since_s < 0) {
      ++before;
      EXPECT_EQ(frames, 0.0) << "navgw counted its own frames, " << -since_s << " s before the foreign one";
      EXPECT_EQ(flag, 0.0);
      continue;
    }
    if (!flagged_after_s && flag == 1.0) flagged_after_s = since_s;
    // Counted exactly once, from the frame that first shows the flag on.
    EXPECT_EQ(frames, flagged_after_s ? 1.0 : 0.0) << since_s << " s after the foreign frame";
    if (flagged_after_s && !cleared_after_s && flag == 0.0) cleared_after_s = since_s;
  }
  EXPECT_GT(before, 10U) << "NAV_EVENTS did not run at 10 Hz before the foreign frame";
  ASSERT_TRUE(flagged_after_s.has_value()) << "FOREIGN_TRANSMITTER never set";
  ASSERT_TRUE(cleared_after_s.has_value()) << "FOREIGN_TRANSMITTER never cleared";
  std::printf("FOREIGN_TRANSMITTER set %.1f ms after the foreign frame, cleared after %.3f s\n",
              *flagged_after_s * 1e3, *cleared_after_s);
  // One NAV_EVENTS period (100 ms) plus the slot timer's 10 ms, with room for a stall of the guest.
  EXPECT_LE(*flagged_after_s, 0.5);
  EXPECT_GE(*cleared_after_s, 3.0);
  EXPECT_LE(*cleared_after_s, 3.5);
  const std::string log = read_file(run_log);
  EXPECT_NE(log.find("vcan0: another transmitter sends on navgw's output id 0x600 (NAV_STATUS)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("vcan0: the other transmitter on navgw's output ids has gone quiet: 1 frame(s)"),
            std::string::npos)
      << log;
}

constexpr std::int64_t kStatusPeriodNs = 100'000'000;  // NAV_STATUS's cycle (dbc/nav_output.dbc)

// The silences of one id on the bus: each (last frame before, first frame after) longer than `longer_than_s`.
std::vector<std::pair<std::int64_t, std::int64_t>> silences(const std::vector<Record>& capture,
                                                            std::uint32_t id, double longer_than_s) {
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  std::int64_t last_ns = -1;
  for (const Record& r : capture) {
    if (r.frame.id != id) continue;
    if (last_ns >= 0 && seconds(r.t_ns - last_ns) > longer_than_s) out.emplace_back(last_ns, r.t_ns);
    last_ns = r.t_ns;
  }
  return out;
}

// GIVEN the demo's live part (gateway/scripts/vcan_demo.sh, as `./setup.sh demo` runs it) on a 30 s urban
// drive, THEN watching does not disturb what is watched. Issue #14: a view that grepped the growing capture
// every 10 s stalled canplayer in the single-CPU guest for 0.3-0.6 s at each view, and the status frames
// reported the IMU and wheels timed out. What is asserted holds on a loaded host too:
// - no NAV_STATUS frame while the player plays (after the first 2 s: the sensors start timed out) reports
//   an IMU or wheel timeout while the player and navgw ran at their nominal rates: each such frame must
//   follow, within one status period (100 ms), a silence of the sensor on the bus longer than its timeout
//   (two cycles: IMU 2 x 10 ms, wheels 2 x 20 ms) or a silence of navgw's own 100 Hz NAV_LATITUDE longer
//   than two of its cycles (navgw itself did not run: a starved guest, not a wrong flag);
// - the view starts no process while the player plays (a fork in the guest costs the IMU its 20 ms; the
//   old view started five every 10 s): the demo runs with the commands it could start (tail, grep, awk,
//   ...) wrapped to note when they start, and none starts from the player's start to the drive's end. That
//   is a count, not a timing: a loaded host cannot change it;
// - the player did not stall at the views: at most one silence of the IMU longer than 250 ms (below the old
//   view's shortest stall, which came at both views of a 30 s drive, at 10 and 20 s; a loaded host may
//   stall the guest once). Shorter stalls, which a loaded host causes, are printed, not asserted.
TEST(GatewayVcan, TheDemoLiveViewDoesNotStallThePlayer) {
  const std::string dir = std::filesystem::absolute(scratch("demo")).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ASSERT_EQ(sh("'" + kNavgw + "' sim urban --duration 30 --dbc '" + kSensorDbc + "' --out-log '" + dir +
               "/drive.log' --truth '" + dir + "/truth.csv' > '" + dir + "/sim.out' 2>&1"),
            0)
      << read_file(dir + "/sim.out");
  // Every command the demo could start from PATH, wrapped: "<uptime s> <name>" in started.log, then the
  // command.
  const std::string bin = dir + "/bin";
  std::filesystem::create_directories(bin);
  for (const std::string_view name : {"awk", "canplayer", "candump", "cat", "cut", "date", "grep", "head",
                                      "sed", "sleep", "sort", "tail", "tr", "wc"}) {
    std::string real;
    for (const std::string_view path : {"/usr/bin/", "/bin/", "/usr/local/bin/"}) {
      const std::string candidate = std::string(path) + std::string(name);
      if (real.empty() && ::access(candidate.c_str(), X_OK) == 0) real = candidate;
    }
    if (real.empty()) continue;  // not installed: the demo cannot start it either
    std::ofstream(bin + "/" + std::string(name))
        << "#!/bin/sh\nread -r up rest < /proc/uptime\necho \"$up " << name << "\" >> '" << dir
        << "/started.log'\nexec " << real << " \"$@\"\n";
    std::filesystem::permissions(bin + "/" + std::string(name), std::filesystem::perms::owner_all);
  }
  const int status = sh("PATH='" + bin + "':\"$PATH\" sh '" + kSource + "/gateway/scripts/vcan_demo.sh' '" +
                        kNavgw + "' '" + dir + "' > '" + dir + "/demo.out' 2>&1");
  const std::string shown = read_file(dir + "/demo.out");
  std::printf("%s", shown.c_str());
  ASSERT_EQ(status, 0) << shown;
  // The player plays at most at the log's pace: from its start for at least the drive's length.
  const std::vector<Record> drive = read_log(dir + "/drive.log");
  ASSERT_FALSE(drive.empty());
  const double drive_s = seconds(drive.back().t_ns - drive.front().t_ns);
  std::vector<std::pair<double, std::string>> started;
  {
    std::istringstream in(read_file(dir + "/started.log"));
    double t = 0.0;
    for (std::string name; in >> t >> name;)
      started.emplace_back(t, name);
  }
  const auto player =
      std::find_if(started.begin(), started.end(), [](const auto& e) { return e.second == "canplayer"; });
  ASSERT_NE(player, started.end()) << "the demo did not start canplayer from PATH";
  std::size_t during_play = 0;
  for (const auto& [t, name] : started) {
    if (t <= player->first || t >= player->first + drive_s) continue;
    ++during_play;
    ADD_FAILURE() << "the demo started " << name << " " << t - player->first << " s into the play";
  }
  std::printf("%zu commands started by the demo, %zu of them while the player played its %.1f s\n",
              started.size(), during_play, drive_s);
  std::size_t views = 0;
  for (std::size_t p = 0; (p = shown.find("  t+", p)) != std::string::npos; ++p)
    ++views;
  EXPECT_GE(views, 2U) << "a view line every 10 s of the 30 s drive";
  EXPECT_EQ(shown.find("mode  "), std::string::npos) << "a view without a mode";

  const std::vector<Record> capture = read_log(dir + "/capture.log");
  std::int64_t first_played_ns = -1, last_played_ns = -1;
  for (const Record& r : capture) {
    if (is_output(r.frame.id)) continue;
    if (first_played_ns < 0) first_played_ns = r.t_ns;
    last_played_ns = r.t_ns;
  }
  ASSERT_GE(first_played_ns, 0) << "no played frame in the capture";
  EXPECT_GT(seconds(last_played_ns - first_played_ns), 28.0) << "the whole drive was played";

  // Silences longer than two cycles (dbc/vehicle_sensors.dbc, dbc/nav_output.dbc GenMsgCycleTime).
  const auto rates_out = silences(capture, kImuRates, 0.020);
  const auto accel_out = silences(capture, kImuAccel, 0.020);
  std::vector<std::pair<std::int64_t, std::int64_t>> imu_out = rates_out;
  imu_out.insert(imu_out.end(), accel_out.begin(), accel_out.end());
  const auto wheels_out = silences(capture, kWheelSpeeds, 0.040);
  const auto navgw_out = silences(capture, kNavLatitude, 0.020);
  const auto within_a_status_period = [](const std::vector<std::pair<std::int64_t, std::int64_t>>& gaps,
                                         std::int64_t t) {
    return std::any_of(gaps.begin(), gaps.end(),
                       [t](const auto& g) { return g.first < t && g.second + kStatusPeriodNs >= t; });
  };
  MessageReader nav_status("NAV_STATUS");
  std::size_t checked = 0, imu_timeouts = 0, wheel_timeouts = 0, invalid = 0, navgw_stalled = 0;
  for (const Record& r : capture) {
    if (!nav_status.read(r.frame)) continue;
    if (r.t_ns < first_played_ns + 2'000'000'000 || r.t_ns > last_played_ns) continue;
    ++checked;
    const bool imu = nav_status["IMU_TIMEOUT"] == 1.0;
    const bool wheels = nav_status["WHEELS_TIMEOUT"] == 1.0;
    imu_timeouts += imu ? 1U : 0U;
    wheel_timeouts += wheels ? 1U : 0U;
    invalid += nav_status["NAV_MODE"] == 4.0 ? 1U : 0U;  // NAV_MODE's VAL_ "invalid"
    if (!imu && !wheels) continue;
    if (within_a_status_period(navgw_out, r.t_ns)) {
      ++navgw_stalled;
      continue;
    }
    EXPECT_TRUE(!imu || within_a_status_period(imu_out, r.t_ns))
        << "IMU_TIMEOUT " << seconds(r.t_ns - first_played_ns)
        << " s into the drive, the IMU frames kept coming";
    EXPECT_TRUE(!wheels || within_a_status_period(wheels_out, r.t_ns))
        << "WHEELS_TIMEOUT " << seconds(r.t_ns - first_played_ns)
        << " s into the drive, the wheel frames kept "
        << "coming";
  }
  const auto stalls = silences(capture, kImuRates, 0.250);
  double longest_s = 0.0;
  for (const auto& [before, after] : silences(capture, kImuRates, 0.0))
    longest_s = std::max(longest_s, seconds(after - before));
  std::printf(
      "%zu NAV_STATUS frames while playing: %zu with IMU_TIMEOUT, %zu with WHEELS_TIMEOUT (%zu of them while "
      "navgw itself stalled), %zu with NAV_MODE invalid; IMU silences > 20 ms: %zu, > 250 ms: %zu, longest "
      "%.1f ms; navgw's silences > 20 ms: %zu\n",
      checked, imu_timeouts, wheel_timeouts, navgw_stalled, invalid, rates_out.size(), stalls.size(),
      longest_s * 1e3, navgw_out.size());
  for (const auto& [before, after] : stalls)
    std::printf("  the player stalled %.1f ms from %.1f s into the drive\n", seconds(after - before) * 1e3,
                seconds(before - first_played_ns));
  EXPECT_GT(checked, 100U) << "NAV_STATUS (10 Hz) while playing";
  EXPECT_LE(stalls.size(), 1U) << "the player stalled more than once";
}

// GIVEN a configuration with a misspelt key, THEN navgw run exits with status 2 before touching the bus and
// names the file, line and key path.
TEST(GatewayVcan, AMalformedConfigurationIsAClearErrorAndANonZeroExit) {
  std::string text = read_file(kConfig);
  const std::string key = "timeout_cycles = 2";
  const std::size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, key.size(), "timeout_cycle = 2");
  // Relative paths resolve against the configuration's directory: point the DBC paths at the sources.
  const std::string rel = "../../dbc/";
  for (std::size_t p; (p = text.find(rel)) != std::string::npos;)
    text.replace(p, rel.size(), kSource + "/dbc/");
  const std::string file = scratch("bad.toml");
  std::ofstream(file) << text;
  const std::string err = scratch("bad.err");
  const int status = sh("'" + kNavgw + "' run --config '" + file + "' --duration 2 > '" + err + "' 2>&1");
  EXPECT_EQ(status, 2) << read_file(err);
  EXPECT_NE(read_file(err).find("health.timeout_cycle"), std::string::npos) << read_file(err);
  EXPECT_NE(read_file(err).find("bad.toml:"), std::string::npos) << read_file(err);
}

// GIVEN [init] source = "stored" and a state file with latitude 95 (implausible), written every second,
// WHEN navgw runs on the drive THEN it warns naming the file and the reason, starts from the configured
// pose and runs to the end (status 0); while it runs the file becomes the current state (copied 8 s into
// the run, mid-drive), and after it the state of the end of the drive.
TEST(GatewayVcan, ACorruptStateFileDoesNotStopTheGatewayWhichRewritesItWhileRunning) {
  const Drive drive = simulate();
  std::string text = read_file(dead_reckoning_config());
  const std::string state = scratch("state.toml");
  const std::string during = scratch("state_during.toml");
  std::filesystem::remove(during);
  EXPECT_EQ(replace_all(text, "source = \"config\"", "source = \"stored\""), 1U);
  EXPECT_EQ(replace_all(text, "heading_deg = 90.0\n",
                        "heading_deg = 90.0\nstate_file = \"" + state + "\"\nstate_write_interval_s = 1\n"),
            1U);
  const std::string config = scratch("stored.toml");
  std::ofstream(config) << text;
  std::ofstream(state) << "latitude_deg = 95.0\nlongitude_deg = 11.5\nheight_m = 500\nheading_deg = 0\n"
                          "# end of the navgw state\n";
  const LiveRun live =
      run_live(drive.log, drive.duration_s, "sleep 8; cp '" + state + "' '" + during + "'", false, config);
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  EXPECT_NE(
      read_file(live.run_log)
          .find("state file not used: " + state + ": stored state: 'latitude_deg' = 95 is outside (-90, 90)"),
      std::string::npos)
      << read_file(live.run_log);
  for (const std::string& file : {during, state}) {
    std::optional<gw::StoredState> s;
    ASSERT_NO_THROW(s = gw::read_state(file)) << file;
    ASSERT_TRUE(s.has_value()) << file;
    // Munich, where the drive runs (within its 150 m)
    EXPECT_NEAR(s->latitude_deg, 48.137154, 0.002) << file;
    EXPECT_NEAR(s->longitude_deg, 11.576124, 0.003) << file;
  }
  EXPECT_NE(read_file(during), read_file(state)) << "the state of 8 s into the run is not the final one";
}

// Sends `records` (classic frames) onto vcan0 at the pace of their log times, timed on CLOCK_MONOTONIC
// (steady_clock) from `start` on: canplayer times its frames on the wall clock, which the test steps.
// Returns the number of frames the kernel did not take.
std::size_t play_on_monotonic(const std::vector<Record>& records,
                              std::chrono::steady_clock::time_point start) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex("vcan0"));
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    if (fd >= 0) ::close(fd);
    return records.size();
  }
  std::size_t failed = 0;
  for (const Record& r : records) {
    std::this_thread::sleep_until(start + std::chrono::nanoseconds(r.t_ns - records.front().t_ns));
    can_frame f{};
    f.can_id = r.frame.id | (r.frame.extended ? CAN_EFF_FLAG : 0U);
    f.len = r.frame.len;
    std::copy_n(r.frame.data.begin(), r.frame.len, f.data);
    if (r.frame.kind != can::FrameKind::kClassic || ::write(fd, &f, sizeof f) != sizeof f) ++failed;
  }
  ::close(fd);
  return failed;
}

// GIVEN a simulated drive played onto vcan0 in real time (on the monotonic clock) while navgw runs with the
// shipped configuration, WHEN (a) the guest's wall clock is stepped back by an hour with `date -s` while
// the frames flow (about 5 s into the drive, accelerating) and (b) the stream stops for 2 s at 9-11 s into
// the drive, at 11 m/s (the frames of those 2 s are never sent: the vehicle moved on 22 m while navgw got
// nothing), THEN navgw logs the step, NAV_EVENTS counts it (CLOCK_STEPS) and the gap (TIME_GAPS, with
// TIME_DISCONTINUITY set), and from the step on every solution is finite and either flagged invalid
// (POSITION_VALID = 0) or within its own 3 sigma of the truth: horizontal error <= 3 hypot(NORTH_ACCURACY,
// EAST_ACCURACY) + 5 cm (the accuracy model's resolution, as in tools/tests/replay_time_gap_test.cpp).
//
// Drive time of a solution: its SOLUTION_TIME, less the logged step once SOLUTION_TIME has jumped by it
// (navigation time, monotonic), less the offset of the played drive's first frame in the capture (the
// capture is on the wall clock too, so its frames after the step are moved back by the step as well).
// Both the player and navgw's navigation run on the monotonic clock, so this mapping holds across the step
// and the pause up to the playback jitter J measured from the capture. The truth is therefore compared over
// the window drive time +- (J + 2 output periods of 10 ms): a solution passes if its error to the truth at
// some time of that window is within the bound (at 11 m/s the window is a few decimetres, against the
// 22 m the pause moves the vehicle).
TEST(GatewayVcan, AWallClockStepAndATwoSecondPauseNeverGiveAConfidentWrongSolution) {
  const Drive drive = simulate();
  constexpr double kPauseFromS = 9.0;
  constexpr double kPauseS = 2.0;
  constexpr double kExpectedStepS = -3600.0;
  const std::int64_t t0 = drive.records.front().t_ns;
  std::vector<Record> played;
  for (const Record& r : drive.records) {
    const double t = seconds(r.t_ns - t0);
    if (t < kPauseFromS || t >= kPauseFromS + kPauseS) played.push_back(r);
  }
  // The player starts 1.5 s from here, navgw about 0.1 s and the step 1 + 5.5 s (run_live's script); the
  // step's drive time is about 5 s, checked below.
  std::size_t not_sent = 0;
  std::thread player([&] {
    not_sent = play_on_monotonic(played, std::chrono::steady_clock::now() + std::chrono::milliseconds(1500));
  });
  const LiveRun live = run_live("", drive.duration_s + 1.5, "sleep 5.5; date -s '1 hour ago' >/dev/null",
                                false, kConfig, false);
  player.join();
  ASSERT_EQ(live.status, 0) << read_file(live.run_log);
  EXPECT_EQ(not_sent, 0U);
  // The wall clock is set back once navgw has stopped, for what else runs in this guest.
  EXPECT_EQ(sh("date -s '1 hour' >/dev/null"), 0);

  // The step, as navgw measured and logged it.
  const std::string log = read_file(live.run_log);
  const std::string said = "the wall clock (CLOCK_REALTIME) stepped by ";
  const std::size_t at = log.find(said);
  ASSERT_NE(at, std::string::npos) << log;
  const double step_s = std::stod(log.substr(at + said.size()));
  EXPECT_NEAR(step_s, kExpectedStepS, 1.0);
  EXPECT_EQ(log.find(said, at + 1), std::string::npos) << "one step, logged once:\n" << log;
  const auto step_ns = static_cast<std::int64_t>(std::llround(step_s * 1e9));

  // The capture on the monotonic time base: its records after the step's jump moved back by the step.
  std::vector<Record> capture = live.capture;
  std::optional<std::size_t> jump;
  for (std::size_t i = 1; i < capture.size() && !jump; ++i)
    if (std::abs(seconds(capture[i].t_ns - capture[i - 1].t_ns) - step_s) < 10.0) jump = i;
  ASSERT_TRUE(jump.has_value()) << "the capture's time does not jump by the step";
  for (std::size_t i = *jump; i < capture.size(); ++i)
    capture[i].t_ns -= step_ns;
  const std::optional<std::int64_t> offset = offset_ns(drive, capture);
  ASSERT_TRUE(offset.has_value()) << "the played log's first frame is not in the capture";
  const double jitter_s = playback_jitter_s(played, capture, *offset);
  // The step came while the frames flowed, before the pause.
  const double step_drive_s = seconds(capture[*jump].t_ns - *offset - t0);
  EXPECT_GT(step_drive_s, 1.0);
  EXPECT_LT(step_drive_s, kPauseFromS);

  // NAV_EVENTS.
  MessageReader events("NAV_EVENTS");
  double clock_steps = 0.0, gaps = 0.0;
  bool discontinuity = false;
  for (const Record& r : capture) {
    if (!events.read(r.frame)) continue;
    clock_steps = std::max(clock_steps, events["CLOCK_STEPS"]);
    gaps = std::max(gaps, events["TIME_GAPS"]);
    if (seconds(r.t_ns - *offset - t0) > kPauseFromS && events["TIME_DISCONTINUITY"] == 1.0)
      discontinuity = true;
  }
  EXPECT_EQ(clock_steps, 1.0);
  EXPECT_GE(gaps, 1.0);
  EXPECT_TRUE(discontinuity) << "TIME_DISCONTINUITY never set after the pause";
  MessageReader status("NAV_STATUS");
  for (const Record& r : capture) {
    if (status.read(r.frame)) {
      EXPECT_EQ(status["NUMERICAL_FAULT"], 0.0);
    }
  }

  // The solutions against the truth.
  const gw::TruthComparison truth(gw::load_trajectory_csv(drive.truth).points);
  const double window_s = jitter_s + 2 * 0.010;
  constexpr double kResolutionM = 0.05;
  std::size_t after_step = 0, valid_before_pause = 0, valid_after_pause = 0, invalid = 0;
  double worst_ratio = 0.0, worst_t = 0.0, worst_error_m = 0.0, worst_sigma_m = 0.0;
  bool stepped = false;
  double previous_s = 0.0;
  for (gw::Solution s : decode_solutions(live.capture)) {
    EXPECT_TRUE(std::isfinite(s.lat_rad) && std::isfinite(s.lon_rad) && std::isfinite(s.h_m) &&
                std::isfinite(s.sigma_north_m) && std::isfinite(s.sigma_east_m) &&
                std::abs(s.lat_rad) <= std::numbers::pi / 2)
        << "at SOLUTION_TIME " << s.t_s;
    if (previous_s != 0.0 && std::abs(s.t_s - previous_s - step_s) < 10.0) stepped = true;
    previous_s = s.t_s;
    if (!stepped) continue;
    const double t = s.t_s - step_s - seconds(*offset);  // the log's (and the truth's) time
    if (t - window_s < truth.truth().front().t_s || t + window_s > truth.truth().back().t_s) continue;
    ++after_step;
    if ((s.valid & gw::kPositionValid) == 0) {
      ++invalid;
      continue;
    }
    ++(t - seconds(t0) < kPauseFromS ? valid_before_pause : valid_after_pause);
    const double bound_m = 3.0 * std::hypot(s.sigma_north_m, s.sigma_east_m) + kResolutionM;
    double error_m = std::numeric_limits<double>::infinity();
    for (int k = -10; k <= 10; ++k) {
      const gw::TrajectoryPoint p = truth.truth_at(t + window_s * k / 10.0);
      const nav::RadiiOfCurvature radii = nav::radii_of_curvature(p.lat_rad);
      error_m = std::min(error_m,
                         std::hypot((s.lat_rad - p.lat_rad) * (radii.R_N_m + p.h_m),
                                    (s.lon_rad - p.lon_rad) * (radii.R_E_m + p.h_m) * std::cos(p.lat_rad)));
    }
    if (error_m / bound_m > worst_ratio) {
      worst_ratio = error_m / bound_m;
      worst_t = t - seconds(t0);
      worst_error_m = error_m;
      worst_sigma_m = std::hypot(s.sigma_north_m, s.sigma_east_m);
    }
  }
  std::printf(
      "step %+.3f s at %.2f s into the drive; jitter %.2f ms; %zu solutions after the step: %zu valid "
      "before the pause, %zu after, %zu invalid; worst %.2f of 3 sigma at %.2f s (error %.2f m, sigma "
      "%.2f m)\n",
      step_s, step_drive_s, jitter_s * 1e3, after_step, valid_before_pause, valid_after_pause, invalid,
      worst_ratio, worst_t, worst_error_m, worst_sigma_m);
  // Not vacuous: the output ran at 100 Hz from the step to the end of the drive (60 of 100 slots per second
  // survive guest stalls, kComparedPerSecond), and the step itself left the solution valid.
  EXPECT_GT(static_cast<double>(after_step), kComparedPerSecond * (drive.duration_s - step_drive_s));
  EXPECT_GT(valid_before_pause, 100U) << "the clock step invalidated the solution";
  EXPECT_LE(worst_ratio, 1.0) << "a valid solution outside its 3 sigma at " << worst_t << " s";
}

}  // namespace
}  // namespace navgw::vcan
