#include "navgw/tools/latency.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace navgw::gw {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kUs = 1'000;

TEST(OutputLatency, TheTriggerIsTheFrameThatPassedTheSlotAndInterleavedInputsDoNotSplitTheBurst) {
  // GIVEN 10 ms slots, input frames every 300 us, and a burst of three output frames after the frame
  // that passed the 20 ms slot, with an input frame between its second and third frame
  OutputLatency l(10 * kMs);
  l.add_input(19'700 * kUs);
  l.add_input(20'000 * kUs + 100 * kUs);  // passes the slot at 20 ms
  l.add_output(20'000 * kUs + 160 * kUs);
  l.add_output(20'000 * kUs + 170 * kUs);
  l.add_input(20'000 * kUs + 175 * kUs);
  l.add_output(20'000 * kUs + 180 * kUs);
  // THEN it is one frame-triggered burst of three frames, 60 us after its trigger
  ASSERT_EQ(l.bursts().size(), 1U);
  const LatencyBurst& b = l.bursts()[0];
  EXPECT_EQ(b.slot_ns, 20 * kMs);
  EXPECT_EQ(b.frames, 3U);
  ASSERT_TRUE(b.trigger_ns);
  EXPECT_EQ(*b.trigger_ns, 20'100 * kUs);
  EXPECT_TRUE(b.frame_triggered());
  EXPECT_EQ(b.latency_ns(), 60 * kUs);
}

TEST(OutputLatency, InputsQueuedBehindTheTriggerDoNotHideItsLatency) {
  // GIVEN three input frames of the 20 ms slot before its outputs (the gateway fell behind)
  OutputLatency l(10 * kMs);
  l.add_input(20'100 * kUs);
  l.add_input(20'200 * kUs);
  l.add_input(20'300 * kUs);
  l.add_output(20'350 * kUs);
  // THEN the latency is counted from the first, which passed the slot
  ASSERT_EQ(l.bursts().size(), 1U);
  EXPECT_EQ(l.bursts()[0].latency_ns(), 250 * kUs);
}

TEST(OutputLatency, ABurstWithoutAFrameInItsSlotIsTimerTriggeredAndMeasuredFromTheSlot) {
  // GIVEN the last input frame before the 30 ms slot, and outputs 250 us after the slot (the live loop's
  // timer, no frame passed the slot)
  OutputLatency l(10 * kMs);
  l.add_input(29'900 * kUs);
  l.add_output(30'250 * kUs);
  // THEN the burst is the timer's, measured from the slot start
  ASSERT_EQ(l.bursts().size(), 1U);
  EXPECT_FALSE(l.bursts()[0].frame_triggered());
  EXPECT_EQ(l.bursts()[0].latency_ns(), 250 * kUs);
}

TEST(OutputLatency, EachSlotIsABurstAndOutputsBeforeAnyInputAreNotMeasured) {
  OutputLatency l(10 * kMs);
  l.add_output(5 * kMs);  // before any input
  l.add_input(10 * kMs + 10 * kUs);
  l.add_output(10 * kMs + 50 * kUs);
  l.add_input(20 * kMs + 10 * kUs);
  l.add_output(20 * kMs + 30 * kUs);
  l.add_output(20 * kMs + 40 * kUs);
  ASSERT_EQ(l.bursts().size(), 3U);
  const LatencyReport r = latency_report(l.bursts());
  EXPECT_EQ(r.before_input, 1U);
  EXPECT_EQ(r.frame_triggered.count, 2U);
  EXPECT_EQ(r.frame_triggered.min_ns, 20 * kUs);
  EXPECT_EQ(r.frame_triggered.max_ns, 40 * kUs);
  EXPECT_EQ(r.timer_triggered.count, 0U);
}

TEST(OutputLatency, NegativeTimesFallIntoTheSlotBelow) {
  OutputLatency l(10 * kMs);
  l.add_input(-1 * kMs);
  l.add_output(-500 * kUs);
  ASSERT_EQ(l.bursts().size(), 1U);
  EXPECT_EQ(l.bursts()[0].slot_ns, -10 * kMs);
  EXPECT_TRUE(l.bursts()[0].frame_triggered());
}

TEST(OutputLatency, RejectsANonPositivePeriod) {
  EXPECT_THROW(OutputLatency(0), std::invalid_argument);
}

TEST(LatencyStats, NearestRankPercentiles) {
  std::vector<std::int64_t> samples;
  for (std::int64_t i = 100; i >= 1; --i)
    samples.push_back(i);  // 1..100, unsorted
  const LatencyStats s = latency_stats(samples);
  EXPECT_EQ(s.count, 100U);
  EXPECT_EQ(s.min_ns, 1);
  EXPECT_EQ(s.p50_ns, 50);
  EXPECT_EQ(s.p90_ns, 90);
  EXPECT_EQ(s.p99_ns, 99);
  EXPECT_EQ(s.max_ns, 100);
  EXPECT_DOUBLE_EQ(s.mean_ns, 50.5);
  const LatencyStats one = latency_stats({7});
  EXPECT_EQ(one.p50_ns, 7);
  EXPECT_EQ(one.p99_ns, 7);
  EXPECT_EQ(latency_stats({}).count, 0U);
}

// ---------------------------------------------------------------------------------------------------------
// The real binary

TEST(NavgwLogLatencyCli, ReportsTheBurstsOfACapture) {
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / "log_latency";
  std::filesystem::create_directories(dir);
  {
    // Sensor frames (170, 171) and navigation frames (600 NAV_STATUS, 602 NAV_LATITUDE) on vcan0; a frame
    // of vcan1 that --interface leaves out.
    std::ofstream cap(dir / "capture.log");
    cap << "(100.009900) vcan0 170#0000000000000000\n"
           "(100.010100) vcan0 171#0000000000000000\n"
           "(100.010180) vcan0 600#0000000000000000\n"
           "(100.010190) vcan0 602#0000000000000000\n"
           "(100.010195) vcan1 170#0000000000000000\n"
           "(100.020300) vcan0 602#0000000000000000\n";
  }
  const std::string out = (dir / "stdout.txt").string();
  const std::string command = std::string("'") + NAVGW_BINARY + "' log latency --dbc '" + NAVGW_SOURCE_DIR +
                              "/dbc/nav_output.dbc' --interface vcan0 '" + (dir / "capture.log").string() +
                              "' >'" + out + "' 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(out);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
  EXPECT_NE(text.find("2 input frames, 3 output frames in 2 bursts (slots of 10 ms)"), std::string::npos)
      << text;
  EXPECT_NE(
      text.find("frame-triggered 1 bursts, first input frame of the slot -> first output frame: min 80.0 us"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("timer-triggered 1 bursts, slot start -> first output frame: min 300.0 us"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace navgw::gw
