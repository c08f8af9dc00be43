// `navgw sim` end to end: the real binary writes a candump log, a truth CSV and the encoded values; the log
// is decoded here through can_protocol with the bus contract and checked against them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/codec.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

const std::string kDbc = std::string(NAVGW_SOURCE_DIR) + "/dbc/vehicle_sensors.dbc";

std::string out_path(const std::string& name) {
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  return std::string(NAVGW_TEST_OUTPUT_DIR) + "/" + name;
}

int run_binary(const std::string& args, const std::string& stderr_path) {
  const std::string command = std::string("'") + NAVGW_BINARY + "' " + args + " 2>'" + stderr_path + "'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// CRC-8 SAE J1850 bit by bit (poly 0x1D, init 0xFF, xorout 0xFF), independent of can_protocol's tables.
std::uint8_t crc8_j1850_reference(const std::vector<std::uint8_t>& bytes) {
  std::uint8_t reg = 0xFF;
  for (std::uint8_t b : bytes) {
    reg ^= b;
    for (int i = 0; i < 8; ++i) {
      const unsigned r = reg;
      reg = static_cast<std::uint8_t>((r & 0x80U) != 0U ? (r << 1U) ^ 0x1DU : r << 1U);
    }
  }
  return static_cast<std::uint8_t>(reg ^ 0xFFU);
}

struct SignalRow {
  double t_s;
  std::string signal;
  double value;
};

// The --signals file grouped by message, rows in file order.
std::map<std::string, std::vector<SignalRow>> read_signals(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,message,signal,value");
  std::map<std::string, std::vector<SignalRow>> out;
  while (std::getline(in, line)) {
    std::array<std::string, 4> f;
    std::stringstream ss(line);
    for (std::string& field : f)
      std::getline(ss, field, ',');
    out[f[1]].push_back({std::stod(f[0]), f[2], std::stod(f[3])});
  }
  return out;
}

struct MessageLog {
  std::vector<std::int64_t> t_ns;
  std::vector<can::Frame> frames;
};

std::map<std::uint32_t, MessageLog> read_log(const std::string& path, std::string& iface) {
  std::ifstream in(path);
  can::CandumpReader reader(in);
  can::CandumpRecord r;
  std::map<std::uint32_t, MessageLog> out;
  std::int64_t previous = 0;
  while (reader.next(r) == can::ReadResult::kRecord) {
    EXPECT_GE(r.t_ns, previous) << "log not time-ordered at line " << r.line;
    previous = r.t_ns;
    iface = std::string(r.iface);
    out[r.frame.id].t_ns.push_back(r.t_ns);
    out[r.frame.id].frames.push_back(r.frame);
  }
  EXPECT_EQ(reader.stats().bad_lines, 0U);
  return out;
}

TEST(SimCli, CrcIsTheSaeJ1850CheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc8_j1850_reference(std::vector<std::uint8_t>(check.begin(), check.end())), 0x4B);
}

// GIVEN the parking scenario with GNSS, WHEN simulated, THEN every frame of the log decodes to the value
// the simulator encoded (within half a quantization step), carries a valid alive counter and CRC, and
// comes at exactly its GenMsgCycleTime.
TEST(SimCli, LogDecodesToTheSensorValuesWithValidE2eAndExactCycles) {
  const std::string log = out_path("parking.log");
  const std::string signals = out_path("parking_signals.csv");
  const std::string truth = out_path("parking_truth.csv");
  const std::string err = out_path("parking.err");
  ASSERT_EQ(run_binary("sim parking --seed 5 --gnss --dbc '" + kDbc +
                           "' --interface vcan3 --start-time 1600000000.5 "
                           "--out-log '" +
                           log + "' --signals '" + signals + "' --truth '" + truth + "'",
                       err),
            0)
      << read_file(err);
  EXPECT_NE(read_file(err).find("seed 5"), std::string::npos) << read_file(err);

  const can::DbcParseResult dbc = can::load_dbc(kDbc);
  ASSERT_TRUE(dbc.ok());
  const can::Codec codec(dbc.database);
  std::string iface;
  const std::map<std::uint32_t, MessageLog> frames = read_log(log, iface);
  EXPECT_EQ(iface, "vcan3");
  const std::map<std::string, std::vector<SignalRow>> encoded = read_signals(signals);
  ASSERT_EQ(frames.size(), 12U);  // every message of the contract, GNSS included

  std::vector<can::SignalValue> values(codec.max_signal_count());
  std::size_t checked_values = 0;
  for (const auto& [id, m] : frames) {
    const can::MessageCodec* mc = codec.find(id, false);
    ASSERT_NE(mc, nullptr) << id;
    const can::Message& msg = mc->message();
    SCOPED_TRACE(msg.name());
    // Cycle time: every interval is exactly GenMsgCycleTime; the first frame lies within 3 ms of the start.
    const std::int64_t cycle_ns = *msg.cycle_time_ms() * 1'000'000;
    EXPECT_GE(m.t_ns.front(), 1'600'000'000'500'000'000);
    EXPECT_LT(m.t_ns.front(), 1'600'000'000'500'000'000 + cycle_ns + 3'000'000);
    for (std::size_t i = 1; i < m.t_ns.size(); ++i)
      ASSERT_EQ(m.t_ns[i] - m.t_ns[i - 1], cycle_ns) << "frame " << i;

    // E2E: the library's checker, and an independent CRC and counter check.
    const can::E2eFromDbc e2e = can::e2e_profile_from_dbc(msg);
    ASSERT_TRUE(e2e.error.empty());
    const bool protected_message = msg.name() != "GNSS_POSITION";
    ASSERT_EQ(e2e.profile.has_value(), protected_message);
    const can::Signal* crc = msg.find_signal("CRC");
    const can::Signal* alive = msg.find_signal("ALIVE");
    const can::Attribute* data_id = msg.find_attribute("NavgwE2EDataId");
    std::optional<can::E2eChecker> checker;
    if (protected_message) {
      checker.emplace(*e2e.profile);
      ASSERT_NE(crc, nullptr);
      ASSERT_NE(alive, nullptr);
      ASSERT_NE(data_id, nullptr);
    }

    const std::vector<SignalRow>& rows = encoded.at(msg.name());
    const std::size_t per_frame = rows.size() / m.frames.size();
    ASSERT_EQ(rows.size(), per_frame * m.frames.size());
    for (std::size_t i = 0; i < m.frames.size(); ++i) {
      const can::Frame& f = m.frames[i];
      ASSERT_EQ(f.len, msg.length());
      mc->decode(f, values);
      if (protected_message) {
        EXPECT_TRUE(checker->check(f).frame_ok()) << "frame " << i;
        EXPECT_EQ(values[*msg.signal_index("ALIVE")].raw, static_cast<std::int64_t>(i % 16)) << "frame " << i;
        const auto id16 = static_cast<std::uint16_t>(std::get<std::int64_t>(data_id->value));
        std::vector<std::uint8_t> input{static_cast<std::uint8_t>(id16 & 0xFFU),
                                        static_cast<std::uint8_t>(id16 >> 8U)};
        const std::size_t crc_byte = crc->start_bit / 8U;
        for (std::size_t b = 0; b < f.len; ++b)
          if (b != crc_byte) input.push_back(f.data[b]);
        ASSERT_EQ(f.data[crc_byte], crc8_j1850_reference(input)) << "frame " << i;
      }
      for (std::size_t k = 0; k < per_frame; ++k) {
        const SignalRow& row = rows[i * per_frame + k];
        const can::Signal& s = *msg.find_signal(row.signal);
        const can::SignalValue& v = values[*msg.signal_index(row.signal)];
        ASSERT_TRUE(v.valid());
        // Within half a step of the scaling, or of float32 for the IEEE signal.
        const double tolerance =
            (s.is_float() ? std::abs(row.value) * 0x1p-24 : 0.5 * s.factor) + 1e-12 * std::abs(row.value);
        ASSERT_NEAR(v.value, row.value, tolerance) << row.signal << " at t = " << row.t_s;
        ++checked_values;
      }
      // The frame's stamp is its sample time plus the message's constant bus latency (under 3 ms).
      const double latency_s = static_cast<double>(m.t_ns[i]) * 1e-9 - rows[i * per_frame].t_s;
      ASSERT_GT(latency_s, 0.0);
      ASSERT_LT(latency_s, 0.003);
    }
  }
  EXPECT_GT(checked_values, 100000U);

  // The truth: 100 Hz from the scenario start (Berlin, parked, heading north) in the Groves layout, on the
  // log's time base.
  const TrajectoryLoad t = load_trajectory_csv(truth);
  ASSERT_TRUE(t.ok()) << t.error->to_string(truth);
  EXPECT_NEAR(t.points.front().t_s, 1600000000.5, 1e-6);
  EXPECT_NEAR(t.points.front().lat_rad * nav::kRadToDeg, 52.520008, 1e-12);
  EXPECT_NEAR(t.points.front().lon_rad * nav::kRadToDeg, 13.404954, 1e-12);
  EXPECT_NEAR(t.points[1].t_s - t.points[0].t_s, 0.01, 1e-6);
  // The wheels agree with the truth: rear-wheel mean speed (km/h) vs truth speed at the same instant.
  const std::vector<SignalRow>& wheels = encoded.at("WHEEL_SPEEDS");
  for (std::size_t i = 0; i + 3 < wheels.size(); i += 4) {
    const std::size_t row =
        static_cast<std::size_t>(std::llround((wheels[i].t_s - t.points.front().t_s) / 0.01));
    if (row >= t.points.size()) break;
    const TrajectoryPoint& p = t.points[row];
    const double speed_kmh = std::hypot(p.vn_mps, p.ve_mps, p.vd_mps) * 3.6;
    // 1.5 % radius sigma: within 6 % (4 sigma) plus the 0.02 m/s noise.
    ASSERT_NEAR(0.5 * (wheels[i + 2].value + wheels[i + 3].value), speed_kmh, 0.06 * speed_kmh + 0.5)
        << "t = " << wheels[i].t_s;
  }
}

TEST(SimCli, SameSeedSameLogOtherSeedOtherLog) {
  const std::string a = out_path("seed_a.log");
  const std::string b = out_path("seed_b.log");
  const std::string c = out_path("seed_c.log");
  const std::string err = out_path("seed.err");
  const std::string common = "sim figure8 --duration 30 --dbc '" + kDbc + "' --out-log ";
  ASSERT_EQ(run_binary(common + "'" + a + "' --seed 99", err), 0) << read_file(err);
  ASSERT_EQ(run_binary(common + "'" + b + "' --seed 99", err), 0) << read_file(err);
  ASSERT_EQ(run_binary(common + "'" + c + "' --seed 100", err), 0) << read_file(err);
  const std::string la = read_file(a);
  EXPECT_GT(la.size(), 100000U);
  EXPECT_EQ(la, read_file(b));
  EXPECT_NE(la, read_file(c));
}

TEST(SimCli, EscGradeSendsOnlyTheEscCluster) {
  const std::string log = out_path("esc.log");
  const std::string err = out_path("esc.err");
  ASSERT_EQ(
      run_binary("sim parking --grade esc --duration 20 --dbc '" + kDbc + "' --out-log '" + log + "'", err),
      0)
      << read_file(err);
  std::string iface;
  const std::map<std::uint32_t, MessageLog> frames = read_log(log, iface);
  EXPECT_EQ(frames.count(0x170), 0U);  // IMU_RATES
  EXPECT_EQ(frames.count(0x171), 0U);  // IMU_ACCEL
  ASSERT_EQ(frames.count(0x174), 1U);  // ESC_KINEMATICS, 10 ms
  EXPECT_EQ(frames.at(0x174).frames.size(), 2000U);
  EXPECT_EQ(frames.count(0x1E0), 0U);  // no GNSS without --gnss
}

TEST(SimCli, ScenarioFileRunsAndItsErrorsNameFileLineAndKey) {
  const std::string file = out_path("drive.toml");
  std::ofstream(file) << R"(name = "test drive"
[start]
lat_deg = 0.0
lon_deg = 30.0
h_m = 100
heading_deg = 90

[[segment]]
type = "speed"
speed_kmh = 36
accel_mps2 = 2.0

[[segment]]
type = "straight"
distance_m = 475

[[segment]]
type = "speed"
speed_mps = 0
accel_mps2 = 4.0

[[segment]]
type = "stop"
duration_s = 2
park = true

[sensors]
grade = "tactical"
[sensors.wheels]
radius_error_percent = [1, 1, 1, 1]
)";
  const std::string truth = out_path("drive_truth.csv");
  const std::string err = out_path("drive.err");
  ASSERT_EQ(run_binary("sim --scenario '" + file + "' --dbc '" + kDbc + "' --truth '" + truth + "'", err), 0)
      << read_file(err);
  EXPECT_NE(read_file(err).find("test drive"), std::string::npos) << read_file(err);
  EXPECT_NE(read_file(err).find("tactical"), std::string::npos) << read_file(err);
  const TrajectoryLoad t = load_trajectory_csv(truth);
  ASSERT_TRUE(t.ok());
  // 25 m accelerating + 475 m + 12.5 m braking = 512.5 m due east along the equator: 5 + 47.5 + 2.5 + 2 s.
  EXPECT_NEAR(t.points.back().t_s, 1700000000.0 + 57.0, 1e-6);  // on the default --start-time
  EXPECT_NEAR((t.points.back().lon_rad - 30.0 * nav::kDegToRad) * (nav::wgs84::kSemiMajorAxis_m + 100.0),
              512.5, 1e-6);

  struct Bad {
    const char* toml;
    const char* expected;
  };
  const std::vector<Bad> cases{
      {"[start]\nlat_deg = 1\nlon_deg = 2\n[[segment]]\ntype = \"stop\"\nduration_s = 3\nparc = true\n",
       ":7: segment[0].parc: unknown key"},
      {"[start]\nlat_deg = 1\nlon_deg = 2\n[[segment]]\ntype = \"loop\"\n",
       "segment[0].type: expected one of"},
      {"[start]\nlat_deg = 1\n", "start: missing required key 'lon_deg'"},
      {"[start]\nlat_deg = 1\nlon_deg = 2\n[[segment]]\ntype = \"turn\"\ndirection = \"left\"\nradius_m = "
       "10\n"
       "angle_deg = 90\n",
       ":4: segment: turn: needs a non-zero speed"},
      {"[start]\nlat_deg = \"north\"\n", ":2: start.lat_deg: expected a finite number"},
      {"[start]\nlat_deg = 1\nlon_deg = 2\n[sensors]\ngrade = \"toy\"\n", "sensors.grade: expected one of"},
      {"[start\n", "bad.toml:1:"},
  };
  for (const Bad& c : cases) {
    const std::string bad = out_path("bad.toml");
    std::ofstream(bad) << c.toml;
    EXPECT_EQ(run_binary("sim --scenario '" + bad + "' --dbc '" + kDbc + "'", err), 1) << c.toml;
    EXPECT_NE(read_file(err).find(c.expected), std::string::npos) << c.expected << "\n" << read_file(err);
  }
}

// GIVEN the same stop scenario with GNSS switched on by `gnss = true`, by a [sensors.gnss] table, and with
// 50 ms of wheel-speed latency, THEN each has the GNSS frames, and the late wheels' frames are the prompt
// ones 50 ms later with the same content.
TEST(SimCli, ScenarioSensorLatencyAndGnssSwitch) {
  const std::string base =
      "name = \"parked\"\n[start]\nlat_deg = 48\nlon_deg = 11\n[[segment]]\n"
      "type = \"stop\"\nduration_s = 3\n";
  const std::string err = out_path("latency.err");
  const auto simulate = [&](const std::string& name, const std::string& sensors) {
    const std::string file = out_path(name + ".toml");
    std::ofstream(file) << base << sensors;
    const std::string log = out_path(name + ".log");
    EXPECT_EQ(run_binary(
                  "sim --scenario '" + file + "' --seed 2 --dbc '" + kDbc + "' --out-log '" + log + "'", err),
              0)
        << read_file(err);
    std::string iface;
    return read_log(log, iface);
  };
  const auto prompt = simulate("prompt", "[sensors]\ngnss = true\n");
  const auto table = simulate("gnss_table", "[sensors.gnss]\nhorizontal_sigma_m = 3\n");
  const auto late = simulate("late", "[sensors]\ngnss = true\n[sensors.latency_ms]\nwheels = 50\n");
  constexpr std::uint32_t kGnssPosition = 0x1E0, kWheelSpeeds = 0x0B0, kImuRates = 0x170;
  EXPECT_EQ(prompt.count(kGnssPosition), 1U);
  EXPECT_EQ(table.count(kGnssPosition), 1U);
  ASSERT_EQ(late.at(kWheelSpeeds).t_ns.size(), prompt.at(kWheelSpeeds).t_ns.size());
  for (std::size_t i = 0; i < late.at(kWheelSpeeds).t_ns.size(); ++i) {
    EXPECT_EQ(late.at(kWheelSpeeds).t_ns[i] - prompt.at(kWheelSpeeds).t_ns[i], 50'000'000) << i;
    EXPECT_EQ(late.at(kWheelSpeeds).frames[i].data, prompt.at(kWheelSpeeds).frames[i].data) << i;
  }
  EXPECT_EQ(late.at(kImuRates).t_ns, prompt.at(kImuRates).t_ns);
  // AND a latency beyond a second is refused at its key
  std::ofstream(out_path("bad_latency.toml")) << base << "[sensors.latency_ms]\nbaro = 1500\n";
  EXPECT_EQ(run_binary("sim --scenario '" + out_path("bad_latency.toml") + "' --dbc '" + kDbc + "'", err), 1);
  EXPECT_NE(read_file(err).find("sensors.latency_ms.baro: expected 0..1000 ms"), std::string::npos)
      << read_file(err);
}

TEST(SimCli, GrovesProfileDrivesTheSimulatorAndItsGridIsEnforced) {
  const std::string profile = std::string(NAVGW_TESTDATA) + "/groves_profiles/Profile_1.csv";
  const std::string truth = out_path("profile_truth.csv");
  const std::string log = out_path("profile.log");
  const std::string err = out_path("profile.err");
  ASSERT_EQ(run_binary("sim --profile '" + profile + "' --dbc '" + kDbc + "' --truth '" + truth +
                           "' --out-log '" + log + "'",
                       err),
            0)
      << read_file(err);
  // The truth written is the profile itself (the sensor time base lies on its 10 ms grid).
  const TrajectoryLoad in = load_trajectory_csv(profile);
  const TrajectoryLoad out = load_trajectory_csv(truth);
  ASSERT_TRUE(in.ok());
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(in.points.size(), out.points.size());
  for (std::size_t i = 0; i < in.points.size(); i += 97) {
    EXPECT_NEAR(out.points[i].lat_rad, in.points[i].lat_rad, 1e-12);
    EXPECT_NEAR(out.points[i].ve_mps, in.points[i].ve_mps, 1e-12);
  }
  EXPECT_EQ(run_binary("sim --profile '" + profile + "' --imu-rate 400 --dbc '" + kDbc + "'", err), 1);
  EXPECT_NE(read_file(err).find("multiple of the profile's time step"), std::string::npos) << read_file(err);
}

// GIVEN the same seed with the matched and the mismatched error profile and with a true-grade factor,
// THEN the IMU and wheel frames differ while the other sensors' (their own random streams, models
// untouched) are the same frames; a grade without a mismatched profile is refused naming the option or the
// scenario key.
TEST(SimCli, ErrorProfilesChangeOnlyTheImuAndWheels) {
  const std::string err = out_path("errors.err");
  const auto simulate = [&](const std::string& name, const std::string& options) {
    const std::string log = out_path(name + ".log");
    EXPECT_EQ(run_binary("sim urban --grade consumer --duration 40 --seed 8 --dbc '" + kDbc +
                             "' --out-log '" + log + "' " + options,
                         err),
              0)
        << read_file(err);
    std::string iface;
    std::map<std::uint32_t, std::vector<std::array<std::uint8_t, can::kFdMaxLen>>> payloads;
    for (const auto& [id, m] : read_log(log, iface))
      for (const can::Frame& f : m.frames)
        payloads[id].push_back(f.data);
    return payloads;
  };
  const auto matched = simulate("matched", "");
  EXPECT_NE(read_file(err).find("matched errors, seed 8"), std::string::npos) << read_file(err);
  const auto explicit_matched = simulate("explicit_matched", "--errors matched");
  const auto mismatched = simulate("mismatched", "--errors mismatched");
  EXPECT_NE(read_file(err).find("mismatched errors"), std::string::npos) << read_file(err);
  const auto twice = simulate("twice", "--true-grade-factor 2");
  EXPECT_NE(read_file(err).find("x2 of the grade"), std::string::npos) << read_file(err);
  constexpr std::uint32_t kWheelSpeeds = 0x0B0, kImuRates = 0x170, kImuAccel = 0x171, kBaro = 0x1A0,
                          kMagnetometer = 0x1B0, kSteering = 0x1C4;
  for (std::uint32_t id : {kWheelSpeeds, kImuRates, kImuAccel, kBaro, kMagnetometer, kSteering})
    EXPECT_EQ(explicit_matched.at(id), matched.at(id)) << id;
  for (std::uint32_t id : {kImuRates, kImuAccel, kWheelSpeeds})
    EXPECT_NE(mismatched.at(id), matched.at(id)) << id;
  for (std::uint32_t id : {kBaro, kMagnetometer, kSteering}) {
    EXPECT_EQ(mismatched.at(id), matched.at(id)) << id;
    EXPECT_EQ(twice.at(id), matched.at(id)) << id;
  }
  EXPECT_NE(twice.at(kImuRates), matched.at(kImuRates));
  EXPECT_EQ(twice.at(kWheelSpeeds), matched.at(kWheelSpeeds));

  EXPECT_EQ(run_binary("sim urban --grade tactical --errors mismatched --dbc '" + kDbc + "'", err), 1);
  EXPECT_NE(read_file(err).find("--errors mismatched: the profile is defined for the consumer and industrial "
                                "grades, not tactical"),
            std::string::npos)
      << read_file(err);
  const std::string file = out_path("tactical_mismatched.toml");
  std::ofstream(file) << "[start]\nlat_deg = 1\nlon_deg = 2\n[[segment]]\ntype = \"stop\"\nduration_s = 3\n"
                         "[sensors]\ngrade = \"tactical\"\nerrors = \"mismatched\"\n";
  EXPECT_EQ(run_binary("sim --scenario '" + file + "' --dbc '" + kDbc + "'", err), 1);
  EXPECT_NE(read_file(err).find("sensors.errors: \"mismatched\" is defined for the consumer and industrial"),
            std::string::npos)
      << read_file(err);
  std::ofstream(file) << "[start]\nlat_deg = 1\nlon_deg = 2\n[[segment]]\ntype = \"stop\"\nduration_s = 3\n"
                         "[sensors]\ntrue_grade_factor = 0\n";
  EXPECT_EQ(run_binary("sim --scenario '" + file + "' --dbc '" + kDbc + "'", err), 1);
  EXPECT_NE(read_file(err).find("sensors.true_grade_factor: must be positive"), std::string::npos)
      << read_file(err);
}

TEST(SimCli, UnknownScenarioListsTheBuiltins) {
  const std::string err = out_path("unknown.err");
  EXPECT_EQ(run_binary("sim moon --dbc '" + kDbc + "'", err), 1);
  EXPECT_NE(read_file(err).find("urban, highway, parking, figure8"), std::string::npos) << read_file(err);
}

}  // namespace
}  // namespace navgw::gw
