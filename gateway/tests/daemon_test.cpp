#include "navgw/gateway/daemon.hpp"

#include <gtest/gtest.h>

#include <string>

#include "navgw/can/dbc_parser.hpp"
#include "navgw/fusion/solution.hpp"
#include "navgw/gateway/pipeline.hpp"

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

TEST(ModeName, IsTheNavModeLabelOfTheOutputDbc) {
  // GIVEN the VAL_ table of NAV_STATUS's NAV_MODE in the shipped output contract
  const can::DbcParseResult dbc = can::load_dbc(std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc");
  ASSERT_TRUE(dbc.ok());
  const can::Message* status = dbc.database->find_message("NAV_STATUS");
  ASSERT_NE(status, nullptr);
  const std::optional<std::size_t> mode = status->signal_index("NAV_MODE");
  ASSERT_TRUE(mode);
  const std::vector<can::ValueDescription>& labels = status->signals()[*mode].value_descriptions;
  // THEN every mode has a label, and mode_name is that label
  ASSERT_EQ(labels.size(), kNavModeCount);
  for (const can::ValueDescription& label : labels)
    EXPECT_EQ(mode_name(static_cast<NavMode>(label.value)), label.label);
}

TEST(HealthLine, CountersInTheReplayConsolesWordsAndTheModeByName) {
  PipelineCounters c;
  c.frames = 120;
  c.accepted = 100;
  c.unknown_id = 7;
  c.unmapped = 13;
  c.rejected_checksum = 1;
  c.rejected_counter = 2;
  c.rejected_length = 3;
  c.rejected_range = 4;
  c.rejected_invalid = 5;
  c.timeouts = 6;
  EXPECT_EQ(describe_frame_use(c), "100 decoded, 7 unknown id, 13 unmapped");
  EXPECT_EQ(describe_rejections(c), "rejected: 1 checksum, 2 counter, 3 length, 4 range, 5 invalid");
  const PortTotals ports{8, 90, 9, 10};
  EXPECT_EQ(
      health_line(c, ports, NavMode::kInvalid),
      "rx 120 frames (100 decoded, 7 unknown id, 13 unmapped); rejected: 1 checksum, 2 counter, 3 length, "
      "4 range, 5 invalid; 6 sensor timeouts; tx 90 sent, 9 dropped, 10 failed; kernel rx drops 8; mode "
      "invalid");
  EXPECT_TRUE(health_line(c, ports, NavMode::kDeadReckoning).ends_with("; mode dead_reckoning"));
}

}  // namespace
}  // namespace navgw::gw
