#include "navgw/gateway/daemon.hpp"

#include <gtest/gtest.h>

namespace navgw::gw {
namespace {

using std::chrono::microseconds;

TEST(Watchdog, AConfiguredIntervalWinsOverSystemds) {
  EXPECT_EQ(watchdog_interval(2.5, 0), microseconds(2'500'000));
  EXPECT_EQ(watchdog_interval(2.5, 10'000'000), microseconds(2'500'000));
}

TEST(Watchdog, WithoutAConfiguredIntervalHalfOfSystemdsPeriod) {
  // GIVEN WatchdogSec=5 (WATCHDOG_USEC=5000000) THEN every 2.5 s
  EXPECT_EQ(watchdog_interval(0.0, 5'000'000), microseconds(2'500'000));
  // AND no notifications when systemd asks for none
  EXPECT_EQ(watchdog_interval(0.0, 0), std::nullopt);
}

TEST(Watchdog, NeitherAZeroNorAnOverflowingPeriod) {
  EXPECT_EQ(watchdog_interval(1e-9, 0), microseconds(1));
  EXPECT_EQ(watchdog_interval(0.0, 1), microseconds(1));
  EXPECT_EQ(watchdog_interval(1e300, 0), microseconds(1'000'000'000'000'000));
}

}  // namespace
}  // namespace navgw::gw
