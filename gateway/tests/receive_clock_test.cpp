#include "navgw/gateway/receive_clock.hpp"

#include <gtest/gtest.h>

namespace navgw::gw {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

TEST(ReceiveClock, RemovesAWallClockStepFromTheNavigationTimeAndCountsIt) {
  ReceiveClock c;
  const std::int64_t epoch = 1'700'000'000 * kS;
  // GIVEN the wall clock and the monotonic clock running together for 10 s
  for (int i = 0; i <= 10; ++i)
    EXPECT_FALSE(c.observe(epoch + i * kS, 5 * kS + i * kS));
  EXPECT_EQ(c.to_navigation(epoch + 10 * kS), epoch + 10 * kS);
  // WHEN `date -s` sets the wall clock back by an hour
  EXPECT_TRUE(c.observe(epoch + 11 * kS - 3600 * kS, 16 * kS));
  // THEN a frame stamped by the stepped clock is on the unstepped time base, the offset says by how much
  EXPECT_EQ(c.to_navigation(epoch + 11 * kS - 3600 * kS), epoch + 11 * kS);
  EXPECT_EQ(c.wall_offset_ns(), -3600 * kS);
  EXPECT_EQ(c.steps(), 1U);
  EXPECT_EQ(c.last_step_ns(), -3600 * kS);
  // AND a forward step counts too
  EXPECT_TRUE(c.observe(epoch + 12 * kS + 120 * kS, 17 * kS));
  EXPECT_EQ(c.to_navigation(epoch + 12 * kS + 120 * kS), epoch + 12 * kS);
  EXPECT_EQ(c.steps(), 2U);
}

TEST(ReceiveClock, AFrameStampedBeforeAStepButReadAfterItKeepsItsTime) {
  const std::int64_t epoch = 1'700'000'000 * kS;
  const std::int64_t ms = 1'000'000;
  for (const std::int64_t step : {-3600 * kS, 3600 * kS, -100 * ms, 100 * ms}) {
    ReceiveClock c;
    EXPECT_FALSE(c.observe(epoch, 0));
    EXPECT_FALSE(c.observe(epoch + 10 * ms, 10 * ms));
    // WHEN the clock steps at 12 ms, a frame stamped at 11 ms is read at 16 ms
    EXPECT_TRUE(c.observe(epoch + 16 * ms + step, 16 * ms)) << step;
    EXPECT_EQ(c.to_navigation(epoch + 11 * ms), epoch + 11 * ms) << step;
    // AND one received at 14 ms, after the step
    EXPECT_EQ(c.to_navigation(epoch + 14 * ms + step), epoch + 14 * ms) << step;
    // AND the later frames, read in time or 30 ms late
    EXPECT_FALSE(c.observe(epoch + 60 * ms + step, 60 * ms));
    EXPECT_EQ(c.to_navigation(epoch + 59 * ms + step), epoch + 59 * ms) << step;
    EXPECT_EQ(c.to_navigation(epoch + 30 * ms + step), epoch + 30 * ms) << step;
  }
}

TEST(ReceiveClock, LeavesASlewAndReadingJitterInWithoutCallingThemSteps) {
  ReceiveClock c;
  // NTP slewing at 500 ppm (0.5 ms per second of the offset), observed every 10 ms, each reading of the two
  // clocks up to 30 us apart.
  std::int64_t rt = 0;
  std::int64_t mono = 0;
  for (int i = 0; i < 100'000; ++i) {
    EXPECT_FALSE(c.observe(rt + (i % 7) * 5'000, mono));
    mono += 10'000'000;
    rt += 10'005'000;
  }
  EXPECT_EQ(c.steps(), 0U);
  // THEN the navigation time is the receive stamp itself: a live run is its capture's replay
  EXPECT_EQ(c.to_navigation(rt), rt);
  EXPECT_EQ(c.wall_offset_ns(), 0);
}

}  // namespace
}  // namespace navgw::gw
