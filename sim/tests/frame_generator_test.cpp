#include "navgw/sim/frame_generator.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "navgw/can/dbc_parser.hpp"
#include "navgw/sim/scenarios.hpp"

namespace navgw::nav {
namespace {

const std::string kSensorDbc = std::string(NAVGW_SOURCE_DIR) + "/dbc/vehicle_sensors.dbc";
constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;

std::shared_ptr<const can::Database> load(const std::string& path) {
  const can::DbcParseResult r = can::load_dbc(path);
  EXPECT_TRUE(r.ok()) << path;
  return r.database;
}

// Everything the generator hands out, in order.
struct Recorder final : FrameSink {
  struct Value {
    double t_s;
    std::string message;
    std::string signal;
    double value;
  };
  std::vector<can::TimedFrame> frames;
  std::vector<double> truth_t_s;
  std::vector<Value> values;

  void frame(std::int64_t t_ns, const can::Frame& f) override { frames.push_back({t_ns, f}); }
  void truth(double t_s, const VehicleTruth&) override { truth_t_s.push_back(t_s); }
  void value(double t_s, std::string_view message, std::string_view signal, double v) override {
    values.push_back({t_s, std::string(message), std::string(signal), v});
  }
};

FrameGeneratorConfig ten_seconds_of_urban() {
  FrameGeneratorConfig c;
  c.sensors = default_simulator_config(ImuGrade::kIndustrial);
  c.sensors.max_duration_s = 10.0;
  c.start_ns = kStart_ns;
  c.truth_period_ns = 100'000'000;
  c.gnss = true;
  return c;
}

Recorder run(const FrameGenerator& generator, const FrameGeneratorConfig& config,
             FrameGeneratorSummary* summary = nullptr) {
  const TrajectoryBuildResult urban = SegmentTrajectory::build(*builtin_scenario("urban"));
  TrajectorySampler truth(*urban.trajectory);
  Recorder out;
  const FrameGeneratorSummary s = generator.run(truth, config, out);
  if (summary != nullptr) *summary = s;
  return out;
}

// The stamps of the frames with `id`.
std::vector<std::int64_t> stamps(const Recorder& r, std::uint32_t id) {
  std::vector<std::int64_t> out;
  for (const can::TimedFrame& f : r.frames)
    if (f.frame.id == id) out.push_back(f.t_ns);
  return out;
}

TEST(FrameGenerator, FramesComeInTimeOrderAtExactCyclesWithTruthAndValuesOnTheLogTimeBase) {
  // GIVEN the bus contract and 10 s of the urban drive with GNSS and truth at 10 Hz
  const FrameGenerator generator(load(kSensorDbc), "vehicle_sensors.dbc");
  FrameGeneratorSummary summary;
  // WHEN it runs
  const Recorder r = run(generator, ten_seconds_of_urban(), &summary);
  // THEN the frames are in time order, after the start
  ASSERT_FALSE(r.frames.empty());
  EXPECT_EQ(summary.frames, r.frames.size());
  EXPECT_FALSE(summary.no_truth_at_s.has_value());
  EXPECT_DOUBLE_EQ(summary.simulated_s, 10.0);
  EXPECT_GT(r.frames.front().t_ns, kStart_ns);
  for (std::size_t i = 1; i < r.frames.size(); ++i)
    ASSERT_LE(r.frames[i - 1].t_ns, r.frames[i].t_ns) << i;
  // AND each message repeats at exactly its GenMsgCycleTime (a constant latency after its instant)
  const std::shared_ptr<const can::Database> dbc = load(kSensorDbc);
  for (const char* name : {"IMU_RATES", "WHEEL_SPEEDS", "GNSS_POSITION", "GEAR"}) {
    const can::Message* m = dbc->find_message(name);
    ASSERT_NE(m, nullptr) << name;
    const std::vector<std::int64_t> t = stamps(r, m->id());
    ASSERT_GE(t.size(), 10U) << name;
    for (std::size_t i = 1; i < t.size(); ++i)
      ASSERT_EQ(t[i] - t[i - 1], *m->cycle_time_ms() * 1'000'000) << name << " frame " << i;
  }
  // AND truth rows come at the truth period on the log's time base, values with every frame
  ASSERT_EQ(r.truth_t_s.size(), 101U);
  EXPECT_DOUBLE_EQ(r.truth_t_s.front(), 1.7e9);
  EXPECT_NEAR(r.truth_t_s.back() - r.truth_t_s.front(), 10.0, 1e-6);
  std::map<std::string, std::size_t> gnss_values;
  for (const Recorder::Value& v : r.values)
    if (v.message == "GNSS_POSITION") ++gnss_values[v.signal];
  EXPECT_EQ(gnss_values["GNSS_LATITUDE"], stamps(r, dbc->find_message("GNSS_POSITION")->id()).size());
}

TEST(FrameGenerator, EveryRunStartsAfreshAndASensorLatencyDelaysOnlyItsFrames) {
  const FrameGenerator generator(load(kSensorDbc), "vehicle_sensors.dbc");
  const FrameGeneratorConfig config = ten_seconds_of_urban();
  const Recorder first = run(generator, config);
  // GIVEN a second run of the same drive, THEN it repeats the first frame for frame (counters and CRCs)
  const Recorder again = run(generator, config);
  ASSERT_EQ(first.frames.size(), again.frames.size());
  for (std::size_t i = 0; i < first.frames.size(); ++i) {
    ASSERT_EQ(first.frames[i].t_ns, again.frames[i].t_ns) << i;
    ASSERT_EQ(first.frames[i].frame.id, again.frames[i].frame.id) << i;
    ASSERT_EQ(first.frames[i].frame.data, again.frames[i].frame.data) << i;
  }
  // GIVEN 25 ms of barometer latency, THEN the BARO frames move by exactly that, the others not at all
  FrameGeneratorConfig late = config;
  late.sensor_latency_s[stream_index(SimStream::kBaro)] = 0.025;
  const Recorder delayed = run(generator, late);
  const std::shared_ptr<const can::Database> dbc = load(kSensorDbc);
  const std::uint32_t baro = dbc->find_message("BARO")->id();
  const std::uint32_t imu = dbc->find_message("IMU_RATES")->id();
  const std::vector<std::int64_t> baro_before = stamps(first, baro);
  const std::vector<std::int64_t> baro_after = stamps(delayed, baro);
  ASSERT_EQ(baro_before.size(), baro_after.size());
  for (std::size_t i = 0; i < baro_before.size(); ++i)
    EXPECT_EQ(baro_after[i] - baro_before[i], 25'000'000) << i;
  EXPECT_EQ(stamps(first, imu), stamps(delayed, imu));
}

TEST(FrameGenerator, ABusContractWithoutTheSensorMessagesIsRejectedByName) {
  // GIVEN the output contract, which has none of the sensor messages, THEN binding fails naming the DBC
  EXPECT_THAT(
      [] { FrameGenerator g(load(std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc"), "nav_output.dbc"); },
      testing::ThrowsMessage<FrameGeneratorError>(testing::StrEq("nav_output.dbc: no message WHEEL_SPEEDS")));
}

}  // namespace
}  // namespace navgw::nav
