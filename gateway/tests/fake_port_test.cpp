#include "navgw/gateway/fake_port.hpp"

#include <gtest/gtest.h>

namespace navgw::gw {
namespace {

can::TimedFrame make_frame(std::uint32_t id, bool extended, std::int64_t t_ns) {
  can::TimedFrame tf;
  tf.t_ns = t_ns;
  tf.frame.id = id;
  tf.frame.extended = extended;
  tf.frame.len = 2;
  tf.frame.data[0] = 0xAB;
  return tf;
}

TEST(FakeCanPort, DeliversInjectedFramesInOrderThroughTheEventLoop) {
  boost::asio::io_context io;
  FakeCanPort port(io, "fake0");
  std::vector<std::int64_t> times;
  port.start([&](const can::TimedFrame& f) { times.push_back(f.t_ns); }, nullptr);
  port.inject(make_frame(0x100, false, 10));
  port.inject(make_frame(0x101, false, 20));
  EXPECT_TRUE(times.empty());  // nothing is delivered before the loop runs
  io.run();
  EXPECT_EQ(times, (std::vector<std::int64_t>{10, 20}));
  EXPECT_EQ(port.counters().rx_frames, 2U);
}

TEST(FakeCanPort, AppliesExactIdFiltersLikeTheKernel) {
  boost::asio::io_context io;
  FakeCanPort port(io, "fake0", std::vector<can::IdFilter>{{0x123, false}});
  int received = 0;
  port.start([&](const can::TimedFrame&) { ++received; }, nullptr);
  port.inject(make_frame(0x123, false, 1));
  port.inject(make_frame(0x123, true, 2));  // same low bits, 29-bit: must not pass an 11-bit filter
  port.inject(make_frame(0x124, false, 3));
  io.run();
  EXPECT_EQ(received, 1);
}

TEST(FakeCanPort, ErrorFramesGoToHealthNeverToDecoders) {
  boost::asio::io_context io;
  FakeCanPort port(io, "fake0");
  int frames = 0;
  std::vector<HealthEvent> events;
  port.start([&](const can::TimedFrame&) { ++frames; }, [&](const HealthEvent& e) { events.push_back(e); });
  can::TimedFrame err = make_frame(0x40, false, 5);  // CAN_ERR_BUSOFF
  err.frame.kind = can::FrameKind::kError;
  err.frame.len = 8;
  port.inject(err);
  io.run();
  EXPECT_EQ(frames, 0);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, HealthKind::kErrorFrame);
  EXPECT_EQ(describe(events[0], "fake0"), "fake0: error frame: bus-off");
}

TEST(FakeCanPort, SendBeyondCapacityIsDroppedAndCounted) {
  boost::asio::io_context io;
  FakeCanPort port(io, "fake0");
  port.set_tx_capacity(1);
  EXPECT_EQ(port.send(make_frame(1, false, 0).frame), SendStatus::kSent);
  EXPECT_EQ(port.send(make_frame(2, false, 0).frame), SendStatus::kDropped);
  EXPECT_EQ(port.counters().tx_frames, 1U);
  EXPECT_EQ(port.counters().tx_dropped, 1U);
}

TEST(FakeCanPort, NothingIsDeliveredAfterClose) {
  boost::asio::io_context io;
  FakeCanPort port(io, "fake0");
  int frames = 0;
  port.start([&](const can::TimedFrame&) { ++frames; }, nullptr);
  port.inject(make_frame(1, false, 0));
  port.close();
  io.run();
  EXPECT_EQ(frames, 0);
}

}  // namespace
}  // namespace navgw::gw
