// The gateway pipeline on frames encoded with dbc/vehicle_sensors.dbc: decoding, E2E rejection, timeouts,
// dead reckoning and the output frames, without any I/O.
#include "navgw/gateway/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>

#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/nav/earth.hpp"

namespace navgw::gw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Config test_config() {
  const std::string text = std::string(R"(
[navigation]
mode = "dead_reckoning"
heading = "gyro"
[init]
source = "config"
latitude_deg = 45.0
longitude_deg = 7.0
height_m = 250.0
heading_deg = 90.0
[vehicle]
wheelbase_m = 2.7
track_front_m = 1.6
track_rear_m = 1.6
[[bus]]
name = "vehicle"
interface = "vcan0"
log_interface = "can0"
dbc = ")") + NAVGW_SOURCE_DIR +
                           R"(/dbc/vehicle_sensors.dbc"
[inputs.wheels]
bus = "vehicle"
unit = "km/h"
front_left = "WHEEL_SPEEDS.WHEEL_SPEED_FL"
front_right = "WHEEL_SPEEDS.WHEEL_SPEED_FR"
rear_left = "WHEEL_SPEEDS.WHEEL_SPEED_RL"
rear_right = "WHEEL_SPEEDS.WHEEL_SPEED_RR"
[inputs.imu]
bus = "vehicle"
gyro_unit = "deg/s"
accel_unit = "m/s^2"
gyro_x = "IMU_RATES.RATE_X"
gyro_y = "IMU_RATES.RATE_Y"
gyro_z = "IMU_RATES.RATE_Z"
accel_x = "IMU_ACCEL.ACCEL_X"
accel_y = "IMU_ACCEL.ACCEL_Y"
accel_z = "IMU_ACCEL.ACCEL_Z"
[output]
bus = "vehicle"
dbc = ")" + NAVGW_SOURCE_DIR +
                           R"(/dbc/nav_output.dbc"
)";
  return parse_config(text, "/test/pipeline.toml");
}

// Encodes frames of the sensor DBC with valid E2E fields, the way an ECU would send them.
class SensorBus {
 public:
  SensorBus() {
    const can::DbcParseResult r = can::load_dbc(std::string(NAVGW_SOURCE_DIR) + "/dbc/vehicle_sensors.dbc");
    EXPECT_TRUE(r.ok());
    codec_ = std::make_unique<can::Codec>(r.database);
  }
  can::Frame frame(const std::string& message, const std::map<std::string, double>& values) {
    const can::MessageCodec* mc = codec_->find(message);
    EXPECT_NE(mc, nullptr) << message;
    std::vector<std::optional<double>> v(mc->signal_count());
    for (const auto& [name, value] : values)
      v[*mc->message().signal_index(name)] = value;
    can::Frame f;
    EXPECT_TRUE(mc->encode(v, f, can::RangePolicy::kReject).ok) << message;
    auto [it, inserted] = protectors_.try_emplace(message, *can::e2e_profile_from_dbc(mc->message()).profile);
    it->second.protect(f);
    return f;
  }

 private:
  std::unique_ptr<can::Codec> codec_;
  std::map<std::string, can::E2eProtector> protectors_;
};

struct Drive {
  Pipeline pipeline{test_config()};
  SensorBus bus;
  std::vector<std::pair<std::int64_t, can::Frame>> out;
  Pipeline::OutputSink sink = [this](std::int64_t t, const can::Frame& f) { out.emplace_back(t, f); };
  std::int64_t t_ns = 1'700'000'000'000'000'000;

  // One 10 ms cycle at constant speed and yaw rate: IMU every cycle, wheels every second cycle.
  void cycle(double speed_kmh, double yaw_rate_degps, int index) {
    t_ns += 10'000'000;
    pipeline.on_frame(
        0, {t_ns, bus.frame("IMU_RATES", {{"RATE_X", 0}, {"RATE_Y", 0}, {"RATE_Z", yaw_rate_degps}})}, sink);
    pipeline.on_frame(
        0, {t_ns + 100'000, bus.frame("IMU_ACCEL", {{"ACCEL_X", 0}, {"ACCEL_Y", 0}, {"ACCEL_Z", -9.806}})},
        sink);
    if (index % 2 == 0) {
      pipeline.on_frame(0,
                        {t_ns + 200'000, bus.frame("WHEEL_SPEEDS", {{"WHEEL_SPEED_FL", speed_kmh},
                                                                    {"WHEEL_SPEED_FR", speed_kmh},
                                                                    {"WHEEL_SPEED_RL", speed_kmh},
                                                                    {"WHEEL_SPEED_RR", speed_kmh}})},
                        sink);
    }
  }
};

TEST(Pipeline, ReceiveFiltersAreTheMappedIdsAndOutputsAreOwnIds) {
  const Pipeline p(test_config());
  const auto filters = p.receive_filters(0);
  ASSERT_TRUE(filters);
  EXPECT_EQ(filters->size(), 3U);  // WHEEL_SPEEDS, IMU_RATES, IMU_ACCEL
  for (const can::IdFilter& id : p.owned_ids()) {
    EXPECT_GE(id.id, 0x600U);
    EXPECT_LE(id.id, 0x614U);  // NAV_INTEGRITY 0x612, NAV_FILTER_REJECTS 0x613, NAV_EVENTS 0x614
    EXPECT_NE(id.id, 0x610U);  // NAV_SOLUTION_FD is off unless fd_single_frame
    EXPECT_NE(id.id, 0x611U);
  }
  // 0x600-0x60F, NAV_INTEGRITY, NAV_FILTER_REJECTS and NAV_EVENTS
  EXPECT_EQ(p.owned_ids().size(), 19U);
}

TEST(Pipeline, DeadReckonsEastAtTheWheelSpeedAndPublishesProtectedFrames) {
  // GIVEN a vehicle heading east (90 deg) at 36 km/h for 10 s
  Drive d;
  for (int i = 0; i < 1000; ++i)
    d.cycle(36.0, 0.0, i);
  // THEN it moved 100 m east (minus the frames before the E2E checks accepted the messages)
  const Solution& s = d.pipeline.solution();
  const nav::Vec3 ned =
      nav::ned_from_geodetic({s.lat_rad, s.lon_rad, s.h_m}, {45.0 * kDeg, 7.0 * kDeg, 250.0});
  EXPECT_NEAR(ned.y(), 100.0, 0.5);
  EXPECT_NEAR(ned.x(), 0.0, 0.05);
  EXPECT_NEAR(s.speed_mps, 10.0, 0.02);
  // A gyro that reads zero turns against the Earth: relative to north the body rotates at +omega_ie sin(L)
  // about down (the dead reckoner removes the Earth rate a real gyro would show), 5.2e-4 rad in 10 s.
  const double t_s = 10.0;
  EXPECT_NEAR(s.heading_rad, 90.0 * kDeg + nav::wgs84::kEarthRate_radps * std::sin(45.0 * kDeg) * t_s, 2e-5);
  EXPECT_EQ(s.mode, NavMode::kDeadReckoning);
  EXPECT_EQ(d.pipeline.counters().rejected_checksum, 0U);
  // AND every output frame carries an id we own, a valid CRC and counter
  const can::DbcParseResult r = can::load_dbc(std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc");
  ASSERT_TRUE(r.ok());
  std::map<std::uint32_t, can::E2eChecker> checkers;
  for (const can::Message& m : r.database->messages())
    checkers.try_emplace(m.id(), *can::e2e_profile_from_dbc(m).profile);
  std::map<std::uint32_t, int> per_id;
  for (const auto& [t, f] : d.out) {
    ASSERT_TRUE(checkers.count(f.id)) << std::hex << f.id;
    EXPECT_EQ(checkers.at(f.id).check(f).status, can::E2eStatus::kOk) << std::hex << f.id;
    ++per_id[f.id];
    EXPECT_EQ(t % 10'000'000, 0);  // every slot on the 10 ms grid of the sensor time axis
  }
  EXPECT_NEAR(per_id[0x602], 1000, 2);  // NAV_LATITUDE at 100 Hz
  EXPECT_NEAR(per_id[0x600], 100, 1);   // NAV_STATUS at 10 Hz
}

TEST(Pipeline, BadChecksumsAndCountersAreRejectedAndCounted) {
  Drive d;
  for (int i = 0; i < 10; ++i)
    d.cycle(20.0, 0.0, i);
  can::Frame bad = d.bus.frame("IMU_RATES", {{"RATE_X", 0}, {"RATE_Y", 0}, {"RATE_Z", 0}});
  bad.data[0] ^= 0x5A;  // corrupt the CRC
  d.pipeline.on_frame(0, {d.t_ns + 1'000'000, bad}, d.sink);
  EXPECT_EQ(d.pipeline.counters().rejected_checksum, 1U);
  const can::Frame repeat = d.bus.frame("IMU_ACCEL", {{"ACCEL_X", 0}, {"ACCEL_Y", 0}, {"ACCEL_Z", -9.8}});
  d.pipeline.on_frame(0, {d.t_ns + 2'000'000, repeat}, d.sink);
  d.pipeline.on_frame(0, {d.t_ns + 3'000'000, repeat}, d.sink);  // same alive counter twice
  EXPECT_EQ(d.pipeline.counters().rejected_counter, 1U);
}

TEST(Pipeline, ShortAndUnknownFramesAreCountedNotUsed) {
  Drive d;
  can::Frame s = d.bus.frame(
      "WHEEL_SPEEDS",
      {{"WHEEL_SPEED_FL", 1}, {"WHEEL_SPEED_FR", 1}, {"WHEEL_SPEED_RL", 1}, {"WHEEL_SPEED_RR", 1}});
  s.len = 5;  // truncated: the CRC covers the bytes actually sent, so it no longer matches
  d.pipeline.on_frame(0, {d.t_ns, s}, d.sink);
  EXPECT_EQ(d.pipeline.counters().rejected_checksum, 1U);
  EXPECT_EQ(d.pipeline.counters().accepted, 0U);
  s.len = 1;  // not even the alive counter fits
  d.pipeline.on_frame(0, {d.t_ns, s}, d.sink);
  EXPECT_EQ(d.pipeline.counters().rejected_length, 1U);
  can::Frame unknown;
  unknown.id = 0x7AB;
  unknown.len = 8;
  d.pipeline.on_frame(0, {d.t_ns + 1, unknown}, d.sink);
  EXPECT_EQ(d.pipeline.counters().unknown_id, 1U);
  can::Frame unmapped = d.bus.frame("BARO", {{"BARO_PRESSURE", 95000}, {"BARO_TEMPERATURE", 20}});
  d.pipeline.on_frame(0, {d.t_ns + 2, unmapped}, d.sink);
  EXPECT_EQ(d.pipeline.counters().unmapped, 1U);
}

TEST(Pipeline, WheelTimeoutShowsInTheStatusWithinTwoCycles) {
  Drive d;
  for (int i = 0; i < 200; ++i)
    d.cycle(20.0, 0.0, i);
  EXPECT_EQ(d.pipeline.solution().timed_out & kSensorWheels, 0);
  // WHEN the wheel frames stop (20 ms cycle) but the IMU goes on
  const std::int64_t last_wheels = d.t_ns;
  int cycles = 0;
  while ((d.pipeline.solution().timed_out & kSensorWheels) == 0 && cycles < 20) {
    d.cycle(20.0, 0.0, 1);  // odd index: no wheel frame
    ++cycles;
  }
  // THEN the timeout is flagged no later than two wheel cycles (40 ms) plus one output slot
  EXPECT_LE(d.t_ns - last_wheels, 40'000'000 + 10'000'000);
  EXPECT_NE(d.pipeline.solution().timed_out & kSensorWheels, 0);
  EXPECT_EQ(d.pipeline.solution().mode, NavMode::kInvalid);
  EXPECT_EQ(d.pipeline.solution().valid & kPositionValid, 0);
}

TEST(Pipeline, StandstillLearnsTheGyroBias) {
  Drive d;
  // A stationary vehicle whose z gyro reads 0.5 deg/s.
  for (int i = 0; i < 400; ++i)
    d.cycle(0.0, 0.5, i);
  EXPECT_NEAR(d.pipeline.solution().gyro_bias_z_radps, 0.5 * kDeg, 0.01 * kDeg);
  EXPECT_NE(d.pipeline.solution().events & kZaruActive, 0);
  const double heading_at_rest = d.pipeline.solution().heading_rad;
  // Driving on with the same offset, the heading holds (the bias is removed).
  for (int i = 0; i < 500; ++i)
    d.cycle(30.0, 0.5, i);
  EXPECT_NEAR(d.pipeline.solution().heading_rad, heading_at_rest, 0.05 * kDeg);
}

TEST(Pipeline, ConfigurationReferencingAMissingSignalFailsWithTheKey) {
  Config c = test_config();
  c.imu->gyro[2].signal = "RATE_W";
  try {
    Pipeline p(c);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("message IMU_RATES has no signal RATE_W"), std::string::npos)
        << e.what();
  }
}

// The one validity rule (fusion/validity.hpp) on the bus: with no sensor input at all nothing is valid, and
// every accuracy is sent as its "not available" value (all ones), never 0.
TEST(PipelineValidity, WithoutInputNothingIsValidAndAccuraciesAreNotAvailable) {
  Drive d;
  d.pipeline.advance(d.t_ns, d.sink);
  d.pipeline.advance(d.t_ns + 2'000'000'000, d.sink);
  const can::DbcParseResult r = can::load_dbc(std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc");
  ASSERT_TRUE(r.ok());
  const can::Codec codec(r.database);
  std::map<std::string, can::SignalValue> last;
  for (const auto& [t, f] : d.out) {
    const can::MessageCodec* mc = codec.find(f);
    ASSERT_NE(mc, nullptr);
    std::vector<can::SignalValue> values(mc->signal_count());
    mc->decode(f, values);
    for (std::size_t i = 0; i < values.size(); ++i)
      last[mc->message().name() + "." + mc->message().signals()[i].name] = values[i];
  }
  ASSERT_FALSE(last.empty());
  for (const char* bit :
       {"NAV_STATUS.POSITION_VALID", "NAV_STATUS.ALTITUDE_VALID", "NAV_STATUS.HEADING_VALID",
        "NAV_STATUS.VELOCITY_VALID", "NAV_STATUS.ATTITUDE_VALID"}) {
    ASSERT_TRUE(last.count(bit)) << bit;
    EXPECT_EQ(last[bit].raw, 0) << bit;
  }
  for (const char* sigma :
       {"NAV_LATITUDE.NORTH_ACCURACY", "NAV_LONGITUDE.EAST_ACCURACY", "NAV_ALTITUDE.ALTITUDE_ACCURACY",
        "NAV_ATTITUDE_ACCURACY.HEADING_ACCURACY", "NAV_VELOCITY_ACCURACY.VELOCITY_N_ACCURACY"}) {
    ASSERT_TRUE(last.count(sigma)) << sigma;
    EXPECT_EQ(last[sigma].raw, 0xFFFF) << sigma;
  }
}

// The time rule on the bus: the IMU and wheels go silent for 2 s while driving; the first sample after is
// a gap (not integrated), the solution is held through it with its accuracy grown, and the status says so.
TEST(PipelineTimeGap, ASilentSecondIsAGapTheSolutionIsHeldThroughAndTheStatusSays) {
  Drive d;
  for (int i = 0; i < 500; ++i)
    d.cycle(36.0, 0.0, i);
  const Solution before = d.pipeline.solution();
  EXPECT_EQ(before.time_faults.gaps, 0U);
  d.t_ns += 2'000'000'000;
  for (int i = 0; i < 5; ++i)
    d.cycle(36.0, 0.0, i);
  const Solution after = d.pipeline.solution();
  EXPECT_GE(after.time_faults.gaps, 2U);  // the IMU's and the wheels' steps
  EXPECT_EQ(after.time_faults.bridged, 1U);
  EXPECT_TRUE(after.time_discontinuity);
  // 10 m/s for 2 s not integrated: the position moved by the 5 cycles after it only (and the 10 ms before)
  const double moved_m = std::abs(after.distance_m - before.distance_m);
  EXPECT_LT(moved_m, 1.0);
  // ... and its accuracy covers the 20 m the vehicle may have gone: (|v| T + a T^2 / 2) / 3 = 9.3 m
  EXPECT_GT(std::hypot(after.sigma_north_m, after.sigma_east_m), 9.0);
}

// GIVEN a bus DBC that is binary content starting with a terminal escape sequence, THEN the start fails
// with the file, line and column of the first problem, and the message carries no byte of the file raw.
TEST(Pipeline, AnUnreadableDbcIsNamedWithoutEchoingItsContent) {
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  const std::string path = std::string(NAVGW_TEST_OUTPUT_DIR) + "/binary.dbc";
  std::string content = "\x1B[2J\x1B]0;pwned\x07";
  for (int i = 0; i < 4096; ++i)
    content.push_back(static_cast<char>((i * 37 + 11) & 0xFF));
  std::ofstream(path, std::ios::binary) << content;
  Config c = test_config();
  c.buses[0].dbc = {path};
  try {
    Pipeline p(c);
    FAIL() << "a binary DBC was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(
        what.find(path +
                  ":1:1: error: expected a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...), found byte 0x1B"),
        std::string::npos)
        << what;
    for (const char ch : what)
      ASSERT_TRUE(ch == '\n' || (ch >= 0x20 && ch < 0x7F))
          << "byte " << static_cast<int>(ch) << " in: " << what;
    EXPECT_LT(what.size(), 1000U) << what;
  }
}

}  // namespace
}  // namespace navgw::gw
