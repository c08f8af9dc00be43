#include "navgw/can/timing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <fstream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"

namespace navgw::can {
namespace {

constexpr std::int64_t kMs = 1'000'000;
const std::string kTestData = NAVGW_TESTDATA;

TEST(CycleEstimator, MedianIgnoresLostFramesAndBursts) {
  CycleEstimator e;
  EXPECT_EQ(e.median_ns(), 0);
  for (int i = 0; i < 10; ++i)
    e.add_interval(10 * kMs);
  e.add_interval(100 * kMs);  // nine frames lost
  e.add_interval(1 * kMs);    // a burst
  e.add_interval(0);          // a repeated timestamp: ignored
  e.add_interval(-5 * kMs);   // out of order: ignored
  EXPECT_EQ(e.count(), 12U);
  EXPECT_EQ(e.median_ns(), 10 * kMs);
}

TEST(CycleEstimator, FollowsACycleChangeWithinHalfAWindow) {
  CycleEstimator e;
  for (int i = 0; i < 16; ++i)
    e.add_interval(10 * kMs);
  for (int i = 0; i < 8; ++i)
    e.add_interval(20 * kMs);
  EXPECT_EQ(e.median_ns(), 20 * kMs);  // the upper median of 8 x 10 ms and 8 x 20 ms
  EXPECT_EQ(e.count(), CycleEstimator::kWindow);
}

TEST(CycleEstimator, MedianMatchesASelectionOverTheLastWindow) {
  // GIVEN intervals with many repeats (a few distinct values), so that equal keys leave and enter
  constexpr unsigned kSeed = 20261213;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  std::mt19937 rng(kSeed);
  std::uniform_int_distribution<std::int64_t> interval(-1, 6);
  CycleEstimator e;
  std::deque<std::int64_t> window;
  for (int i = 0; i < 2000; ++i) {
    const std::int64_t v = interval(rng) * kMs;
    e.add_interval(v);
    if (v > 0) {
      window.push_back(v);
      if (window.size() > CycleEstimator::kWindow) window.pop_front();
    }
    // THEN the median is always the upper median of the last 16 positive intervals
    std::vector<std::int64_t> sorted(window.begin(), window.end());
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(e.count(), sorted.size());
    ASSERT_EQ(e.median_ns(), sorted.empty() ? 0 : sorted[sorted.size() / 2]) << "after " << i;
  }
}

TEST(TimeoutMonitor, GivenCycleTimesOutAfterTenCyclesAndRecovers) {
  // GIVEN a 10 ms message (GenMsgCycleTime 10) and the default 10 x cycle timeout
  TimeoutMonitor monitor;
  const std::size_t idx = monitor.add(0x123, false, 10 * kMs);
  monitor.start(0);
  for (std::int64_t t = 0; t <= 50 * kMs; t += 10 * kMs)
    EXPECT_EQ(monitor.feed(0x123, false, t).status, FeedStatus::kOk);
  EXPECT_EQ(monitor.timeout_ns(idx), 100 * kMs);
  // WHEN polled exactly at the timeout THEN nothing yet; one nanosecond later it times out, once
  EXPECT_TRUE(monitor.poll(150 * kMs).timed_out.empty());
  const PollResult late = monitor.poll(150 * kMs + 1);
  ASSERT_EQ(late.timed_out.size(), 1U);
  EXPECT_EQ(late.timed_out[0].id, 0x123U);
  EXPECT_EQ(late.timed_out[0].index, idx);
  EXPECT_FALSE(late.timed_out[0].never_seen);
  EXPECT_EQ(late.timed_out[0].silent_ns, 100 * kMs + 1);
  EXPECT_TRUE(monitor.poll(400 * kMs).timed_out.empty());
  EXPECT_EQ(monitor.message(idx).state, MessageState::kTimedOut);
  // AND a new frame brings it back
  const FeedResult back = monitor.feed(0x123, false, 401 * kMs);
  EXPECT_EQ(back.status, FeedStatus::kRecovered);
  EXPECT_EQ(back.index, idx);
  EXPECT_EQ(monitor.message(idx).timeouts, 1U);
  EXPECT_EQ(monitor.message(idx).frames, 7U);
}

TEST(TimeoutMonitor, LearnedCycleIsUsedOnceEnoughIntervalsWereSeen) {
  TimeoutMonitor monitor;
  const std::size_t idx = monitor.add(0x18FEF100, true);  // no GenMsgCycleTime: learn
  // Three intervals of 20 ms are not enough to trust (learn_min_intervals = 4)...
  for (std::int64_t t = 0; t <= 60 * kMs; t += 20 * kMs)
    monitor.feed(0x18FEF100, true, t);
  EXPECT_EQ(monitor.cycle_ns(idx), 0);
  EXPECT_TRUE(monitor.poll(10'000 * kMs).timed_out.empty());  // unknown cycle: no timeout
  // ...a fourth is.
  monitor.feed(0x18FEF100, true, 10'000 * kMs);  // a long gap, then regular frames again
  for (std::int64_t t = 10'020 * kMs; t <= 10'080 * kMs; t += 20 * kMs)
    monitor.feed(0x18FEF100, true, t);
  EXPECT_EQ(monitor.cycle_ns(idx), 20 * kMs);
  EXPECT_EQ(monitor.timeout_ns(idx), 200 * kMs);
  EXPECT_TRUE(monitor.poll(10'280 * kMs).timed_out.empty());
  EXPECT_EQ(monitor.poll(10'281 * kMs).timed_out.size(), 1U);
}

TEST(TimeoutMonitor, MessagesThatNeverArriveTimeOutFromStart) {
  TimeoutMonitor monitor;
  monitor.add(0x100, false, 10 * kMs);
  monitor.add(0x200, false);  // learned: never seen means never timed out
  monitor.start(1'000 * kMs);
  EXPECT_TRUE(monitor.poll(1'100 * kMs).timed_out.empty());
  const PollResult r = monitor.poll(1'100 * kMs + 1);
  ASSERT_EQ(r.timed_out.size(), 1U);
  EXPECT_EQ(r.timed_out[0].id, 0x100U);
  EXPECT_TRUE(r.timed_out[0].never_seen);
}

TEST(TimeoutMonitor, ConfigurableMultiplier) {
  TimeoutMonitor monitor({.timeout_cycles = 2.5});
  const std::size_t idx = monitor.add(0x1, false, 40 * kMs);
  EXPECT_EQ(monitor.timeout_ns(idx), 100 * kMs);
  EXPECT_THROW(TimeoutMonitor({.timeout_cycles = 0.0}), std::invalid_argument);
  EXPECT_THROW(TimeoutMonitor({.learn_min_intervals = 17}), std::invalid_argument);
}

TEST(TimeoutMonitor, BusSilenceAfterHalfASecondWithoutAnyFrame) {
  TimeoutMonitor monitor;
  monitor.add(0x100, false, 10 * kMs);
  EXPECT_EQ(monitor.feed(0x7FF, false, 0).status, FeedStatus::kUnknownId);  // any frame is activity
  EXPECT_EQ(monitor.unknown_frames(), 1U);
  PollResult r = monitor.poll(499 * kMs);
  EXPECT_FALSE(r.bus_silent);
  EXPECT_FALSE(r.bus_silence_changed);
  r = monitor.poll(500 * kMs);
  EXPECT_TRUE(r.bus_silent);
  EXPECT_TRUE(r.bus_silence_changed);
  EXPECT_FALSE(monitor.poll(600 * kMs).bus_silence_changed);
  monitor.feed(0x100, false, 601 * kMs);
  r = monitor.poll(602 * kMs);
  EXPECT_FALSE(r.bus_silent);
  EXPECT_TRUE(r.bus_silence_changed);
}

TEST(TimeoutMonitor, IdsAreKeyedWithTheirFormat) {
  TimeoutMonitor monitor;
  const std::size_t standard = monitor.add(0x123, false, 10 * kMs);
  const std::size_t extended = monitor.add(0x123, true, 20 * kMs);
  EXPECT_NE(standard, extended);
  EXPECT_THROW(monitor.add(0x123, true), std::invalid_argument);
  EXPECT_THROW(monitor.add(0x124, false, -1), std::invalid_argument);
  EXPECT_EQ(monitor.feed(0x123, true, 0).index, extended);
  EXPECT_EQ(monitor.feed(0x123, false, 0).index, standard);
  EXPECT_EQ(monitor.message(extended).frames, 1U);
}

TEST(TimeoutMonitor, Rav4PowertrainReplayLearnsCyclesWithoutFalseTimeouts) {
  // GIVEN every can0 id of the RAV4 log registered with a learned cycle, fed from the log and polled every
  // 10 ms of log time
  std::ifstream in(kTestData + "/comma2k19_rav4/can.log");
  ASSERT_TRUE(in) << kTestData << "/comma2k19_rav4/can.log";
  CandumpReader reader(in);
  std::map<std::uint32_t, std::size_t> index;
  std::vector<CandumpRecord> frames;
  CandumpRecord r;
  while (reader.next(r) == ReadResult::kRecord)
    if (r.iface == "can0") frames.push_back(r);
  ASSERT_FALSE(frames.empty());
  TimeoutMonitor monitor;
  for (const CandumpRecord& f : frames)
    if (!index.contains(f.frame.id)) index[f.frame.id] = monitor.add(f.frame.id, false);
  EXPECT_EQ(index.size(), 90U);
  std::size_t timeouts = 0;
  std::int64_t next_poll = frames.front().t_ns;
  for (const CandumpRecord& f : frames) {
    while (next_poll < f.t_ns) {
      timeouts += monitor.poll(next_poll).timed_out.size();
      next_poll += 10 * kMs;
    }
    monitor.feed(f.frame.id, false, f.t_ns);
  }
  // THEN no message timed out during the drive
  EXPECT_EQ(timeouts, 0U);
  // AND WHEEL_SPEEDS (0xAA, nominally 80 Hz here ~11.2 ms) was learned
  const std::int64_t wheel_cycle = monitor.cycle_ns(index.at(0xAA));
  EXPECT_GT(wheel_cycle, 10 * kMs);
  EXPECT_LT(wheel_cycle, 13 * kMs);
  // AND when the log ends, the fast messages time out and the bus falls silent
  const PollResult after = monitor.poll(frames.back().t_ns + 600 * kMs);
  EXPECT_TRUE(after.bus_silent);
  std::size_t timed_out_fast = 0;
  for (const TimeoutEvent& e : after.timed_out)
    timed_out_fast += monitor.cycle_ns(e.index) < 50 * kMs ? 1U : 0U;
  EXPECT_EQ(timed_out_fast, 19U);  // the 19 ids with cycles under 50 ms
}

}  // namespace
}  // namespace navgw::can
