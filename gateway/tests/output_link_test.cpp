// OutputLink on the in-process fake port: send failures reported at a bounded rate, frames of another
// transmitter on navgw's output ids counted, flagged, logged once per episode and published in NAV_EVENTS.
#include "navgw/gateway/output_link.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <string>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/gateway/fake_port.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "shipped_config.hpp"

namespace navgw::gw {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSlotNs = 10 * kMs;  // the 100 Hz output slot
constexpr int kFramesPerSlot = 10;

const std::vector<OutputMessageCount> kOutputs{{"NAV_STATUS", 0x600, false, 0},
                                               {"NAV_TIME", 0x601, false, 0}};

can::Frame frame(std::uint32_t id) {
  can::Frame f;
  f.id = id;
  f.len = 8;
  return f;
}

// A fake port behind an OutputLink on a clock the test moves, with every log line kept.
struct Link {
  boost::asio::io_context io;
  FakeCanPort port{io, "fake0"};
  std::int64_t now_ns = 1'000'000'000;
  std::vector<LinkLogLine> lines;
  std::vector<can::TimedFrame> passed;     // frames the link handed on
  std::vector<HealthEvent> passed_health;  // health events the link handed on
  OutputLink link{port, kOutputs, [this] { return now_ns; },
                  [this](const LinkLogLine& l) { lines.push_back(l); }};

  Link() {
    link.start([this](const can::TimedFrame& f) { passed.push_back(f); },
               [this](const HealthEvent& e) { passed_health.push_back(e); });
  }
  // One output slot as `navgw run` serves it: the link polled, then the slot's frames sent.
  void slot() {
    link.poll();
    for (int i = 0; i < kFramesPerSlot; ++i)
      link.send(frame(0x600));
    now_ns += kSlotNs;
  }
  void slots(int n) {
    for (int i = 0; i < n; ++i)
      slot();
  }
  void inject(const can::Frame& f) {
    port.inject({now_ns, f});
    io.restart();
    io.run();
  }
};

TEST(OutputLink, ALinkThatStaysDownIsOneLineThenOneEveryTenSecondsThenOneWhenItRecovers) {
  // GIVEN sending works for a second
  Link l;
  l.slots(100);
  EXPECT_TRUE(l.lines.empty());
  // WHEN every write is refused for 25 s (1,000 frames a second: the kernel's ENETDOWN with the link down)
  l.port.set_send_error({ENETDOWN, std::generic_category()});
  l.slots(2500);
  // AND then sending works again for 2 s
  l.port.set_send_error({});
  l.slots(200);
  // THEN the log has one line when it began (interface and errno text), one after 10 s and one after 20 s
  // with the frames lost in each interval, and one when it had recovered with the total lost
  ASSERT_EQ(l.lines.size(), 4U);
  EXPECT_TRUE(l.lines[0].warning);
  EXPECT_EQ(
      l.lines[0].text,
      "fake0: sending fails (Network is down): output frames are lost, reported every 10 s until sending "
      "recovers");
  EXPECT_EQ(
      l.lines[1].text,
      "fake0: sending still fails (Network is down): 10000 frame(s) lost in the last 10 s, 10000 in 10 s");
  EXPECT_EQ(
      l.lines[2].text,
      "fake0: sending still fails (Network is down): 10000 frame(s) lost in the last 10 s, 20000 in 20 s");
  EXPECT_FALSE(l.lines[3].warning);
  EXPECT_EQ(l.lines[3].text, "fake0: sending recovered after 25.0 s: 25000 frame(s) lost meanwhile");
  // AND TX_DROPPED counts the same frames as the port, and the refused writes never reached the other
  // health handler (which logs every event it gets)
  EXPECT_EQ(l.link.diagnostics().tx_dropped, 25000U);
  EXPECT_EQ(l.port.counters().tx_errors, 25000U);
  EXPECT_TRUE(l.passed_health.empty());
}

TEST(OutputLink, AFlappingLinkIsOneEpisodeNotALinePerFrame) {
  // GIVEN every 50th slot (one each 0.5 s) is refused, for 10.5 s: never the 1 s without loss that
  // recovery takes
  Link l;
  for (int k = 0; k < 1050; ++k) {
    l.port.set_send_error(k % 50 == 0 ? std::error_code(ENETDOWN, std::generic_category())
                                      : std::error_code());
    l.slot();
  }
  // THEN one line when it began and one 10 s later (20 refused slots before it), 21 slots lost in all
  ASSERT_EQ(l.lines.size(), 2U);
  EXPECT_EQ(l.lines[0].text.rfind("fake0: sending fails (Network is down)", 0), 0U) << l.lines[0].text;
  EXPECT_EQ(l.lines[1].text,
            "fake0: sending still fails (Network is down): 200 frame(s) lost in the last 10 s, 200 in 10 s");
  EXPECT_EQ(l.link.diagnostics().tx_dropped, 21U * kFramesPerSlot);
}

TEST(OutputLink, AFullTransmitQueueIsNamedAsSuch) {
  // GIVEN a transmit queue that takes 5 frames and no more (the port gives up and drops, as on ENOBUFS)
  Link l;
  l.port.set_tx_capacity(5);
  l.slots(3);
  // THEN the line names the full queue; the dropped frames are TX_DROPPED
  ASSERT_EQ(l.lines.size(), 1U);
  EXPECT_EQ(l.lines[0].text.rfind("fake0: sending fails (transmit queue full: No buffer space available)", 0),
            0U)
      << l.lines[0].text;
  EXPECT_EQ(l.link.diagnostics().tx_dropped, 3U * kFramesPerSlot - 5U);
}

TEST(OutputLink, AnotherTransmittersFramesOnOutputIdsAreCountedFlaggedAndLoggedOncePerEpisode) {
  Link l;
  // GIVEN a sensor frame and then three frames on navgw's NAV_TIME id within a second
  l.inject(frame(0x170));
  ASSERT_EQ(l.passed.size(), 1U);
  EXPECT_FALSE(l.link.diagnostics().foreign_transmitter);
  for (int i = 0; i < 3; ++i) {
    l.inject(frame(0x601));
    l.slots(30);
  }
  // THEN they are not handed on, they are counted and flagged, and logged once with id, message and interface
  EXPECT_EQ(l.passed.size(), 1U);
  EXPECT_EQ(l.link.diagnostics().foreign_frames, 3U);
  EXPECT_TRUE(l.link.diagnostics().foreign_transmitter);
  ASSERT_EQ(l.lines.size(), 1U);
  EXPECT_TRUE(l.lines[0].warning);
  EXPECT_EQ(l.lines[0].text,
            "fake0: another transmitter sends on navgw's output id 0x601 (NAV_TIME): frames with navgw's ids "
            "may not be navgw's (NAV_EVENTS FOREIGN_TRANSMITTER)");
  // WHEN nothing more comes: still flagged until 3 s after the last one, then one line
  l.slots(270);  // 2.7 s after the last; 2.99 s at the last poll
  EXPECT_TRUE(l.link.diagnostics().foreign_transmitter);
  EXPECT_EQ(l.lines.size(), 1U);
  l.slots(1);  // 3.0 s
  EXPECT_FALSE(l.link.diagnostics().foreign_transmitter);
  ASSERT_EQ(l.lines.size(), 2U);
  EXPECT_FALSE(l.lines[1].warning);
  EXPECT_EQ(l.lines[1].text,
            "fake0: the other transmitter on navgw's output ids has gone quiet: 3 frame(s) in 0.6 s, none "
            "for 3 s");
  // AND a 29-bit frame with the number of an 11-bit output id is not on navgw's output id
  can::Frame extended = frame(0x601);
  extended.extended = true;
  l.inject(extended);
  EXPECT_EQ(l.link.diagnostics().foreign_frames, 3U);
  EXPECT_EQ(l.passed.size(), 2U);
}

// The daemon's wiring on the fake port: the pipeline of the shipped configuration sends through the link
// and publishes what the link saw in NAV_EVENTS.
TEST(OutputLink, NavEventsPublishesTheForeignFramesOfTheLink) {
  std::string text = test::shipped_config_text("vehicle_sensors.toml");
  ASSERT_GT(test::replace_all(text, "../../dbc/", std::string(NAVGW_SOURCE_DIR) + "/dbc/"), 0U);
  Pipeline pipeline(parse_config(text, "/test/output_link.toml"));
  boost::asio::io_context io;
  FakeCanPort port(io, "fake0");
  std::int64_t now_ns = 0;
  OutputLink link(
      port, pipeline.output_message_counts(), [&] { return now_ns; }, [](const LinkLogLine&) {});
  const Pipeline::OutputSink sink = [&](std::int64_t, const can::Frame& f) { link.send(f); };
  link.start([&](const can::TimedFrame& f) { pipeline.on_frame(0, f, sink); }, nullptr);
  const can::DbcParseResult dbc = can::load_dbc(std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc");
  ASSERT_TRUE(dbc.ok());
  const can::Codec codec(dbc.database);
  const can::MessageCodec* events = codec.find("NAV_EVENTS");
  ASSERT_NE(events, nullptr);
  const std::size_t frames_at = *events->message().signal_index("FOREIGN_FRAMES");
  const std::size_t flag_at = *events->message().signal_index("FOREIGN_TRANSMITTER");
  // The last NAV_EVENTS sent after running the slots up to `until_ns`: (FOREIGN_FRAMES, FOREIGN_TRANSMITTER).
  const auto run_until = [&](std::int64_t until_ns) {
    for (; now_ns <= until_ns; now_ns += kSlotNs) {
      link.poll();
      pipeline.set_link_diagnostics(link.diagnostics());
      pipeline.advance(now_ns, sink);
    }
    std::vector<can::SignalValue> values(events->signal_count());
    for (const can::Frame& f : port.sent())
      if (f.id == events->message().id()) events->decode(f, values);
    return std::pair(values[frames_at].value, values[flag_at].value);
  };
  const std::int64_t t0 = 1'700'000'000'000'000'000;
  now_ns = t0;
  EXPECT_EQ(run_until(t0 + 1000 * kMs), std::pair(0.0, 0.0));
  // WHEN two frames arrive on NAV_STATUS's id
  for (int i = 0; i < 2; ++i) {
    port.inject({now_ns, frame(0x600)});
    io.restart();
    io.run();
  }
  EXPECT_EQ(run_until(now_ns + 500 * kMs), std::pair(2.0, 1.0));
  // THEN the pipeline never saw them, and NAV_EVENTS clears the flag 3 s on, keeping the count
  EXPECT_EQ(pipeline.counters().frames, 0U);
  EXPECT_EQ(run_until(now_ns + 3000 * kMs), std::pair(2.0, 0.0));
}

}  // namespace
}  // namespace navgw::gw
