// SocketCanPort against the real kernel: cansend/candump/cangen/python-can as independent peers.
#include "navgw/gateway/socketcan_port.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <vector>

#include "navgw/can/frame_text.hpp"
#include "vcan_support.hpp"

namespace navgw::vcan {
namespace {

using gw::HealthEvent;
using gw::HealthKind;
using gw::SendStatus;
using gw::SocketCanOptions;
using gw::SocketCanPort;

can::Frame frame_of(const std::string& text) {
  can::Frame f;
  EXPECT_TRUE(can::parse_frame_text(text, f).ok()) << text;
  return f;
}

SocketCanOptions options(const std::string& iface,
                         std::optional<std::vector<can::IdFilter>> filters = std::nullopt) {
  SocketCanOptions o;
  o.interface = iface;
  o.filters = std::move(filters);
  return o;
}

struct Recorder {
  std::vector<can::TimedFrame> frames;
  std::vector<HealthEvent> events;
  void attach(gw::CanPort& port) {
    port.start([this](const can::TimedFrame& f) { frames.push_back(f); },
               [this](const HealthEvent& e) { events.push_back(e); });
  }
  [[nodiscard]] bool has_text(const std::string& text) const {
    return std::any_of(frames.begin(), frames.end(),
                       [&](const can::TimedFrame& f) { return can::format_frame_text(f.frame) == text; });
  }
  [[nodiscard]] bool saw(HealthKind kind) const {
    return std::any_of(events.begin(), events.end(), [&](const HealthEvent& e) { return e.kind == kind; });
  }
};

TEST(VcanPort, CansendFramesArriveWithKernelTimestampsThroughExactFilters) {
  // GIVEN a port on vcan0 that asks for 11-bit 0x123 and 29-bit 0x1ABCDEF0 only
  boost::asio::io_context io;
  SocketCanPort port(io, options("vcan0", std::vector<can::IdFilter>{{0x123, false}, {0x1ABCDEF0, true}}));
  Recorder rec;
  rec.attach(port);
  // WHEN cansend, a separate process, sends wanted frames, look-alikes, and finally a sentinel
  const std::int64_t before = realtime_ns();
  ASSERT_EQ(sh("cansend vcan0 123#11223344 && cansend vcan0 1ABCDEF0#AA && cansend vcan0 124#00 && "
               "cansend vcan0 00000123#55 && cansend vcan0 123#R && cansend vcan0 0ABCDEF0#01 && "
               "cansend vcan0 123#FF"),
            0);
  const std::int64_t after = realtime_ns();
  ASSERT_TRUE(run_until(io, [&] { return rec.has_text("123#FF"); }));
  // THEN exactly the wanted frames arrived, in order, stamped by the kernel between send start and end
  ASSERT_EQ(rec.frames.size(), 3U);
  EXPECT_EQ(can::format_frame_text(rec.frames[0].frame), "123#11223344");
  EXPECT_EQ(can::format_frame_text(rec.frames[1].frame), "1ABCDEF0#AA");
  EXPECT_TRUE(rec.frames[1].frame.extended);
  for (const can::TimedFrame& f : rec.frames) {
    EXPECT_GE(f.t_ns, before);
    EXPECT_LE(f.t_ns, after);
  }
  EXPECT_LE(rec.frames[0].t_ns, rec.frames[1].t_ns);
  EXPECT_EQ(port.counters().rx_frames, 3U);
  EXPECT_TRUE(rec.events.empty());
}

TEST(VcanPort, FramesOutsideTheFilterNeverArriveUnderAFlood) {
  // GIVEN a port filtering 11-bit 0x100 only
  boost::asio::io_context io;
  SocketCanPort port(io, options("vcan0", std::vector<can::IdFilter>{{0x100, false}}));
  Recorder rec;
  rec.attach(port);
  // WHEN cangen floods other 11-bit ids, 29-bit 0x100 and remote requests, then 0x100 arrives once
  ASSERT_EQ(sh("cangen vcan0 -I 101 -L 8 -D i -n 300 -g 0 && cangen vcan0 -e -I 100 -n 100 -g 0 && "
               "cangen vcan0 -I 100 -R -n 20 -g 0 && cansend vcan0 100#0100"),
            0);
  ASSERT_TRUE(run_until(io, [&] { return !rec.frames.empty(); }));
  // THEN only that frame passed (the others were filtered in the kernel, not by us)
  ASSERT_TRUE(run_until(
                  io, [] { return false; }, std::chrono::milliseconds(100)) == false);
  ASSERT_EQ(rec.frames.size(), 1U);
  EXPECT_EQ(can::format_frame_text(rec.frames[0].frame), "100#0100");
}

TEST(VcanPort, FramesThePortSendsAreSeenByCandump) {
  const std::string out = scratch("candump.log");
  const std::string pid = scratch("candump.pid");
  ASSERT_EQ(sh("candump -L vcan0 > " + out + " 2>&1 & echo $! > " + pid), 0);
  boost::asio::io_context io;
  SocketCanPort port(io, options("vcan0", std::vector<can::IdFilter>{}));
  port.start(nullptr, nullptr);
  // candump is ready once it has logged a probe; until then our probes go unseen.
  const can::Frame probe = frame_of("7AB#01");
  bool ready = false;
  for (int i = 0; i < 200 && !ready; ++i) {
    ASSERT_EQ(port.send(probe), SendStatus::kSent);
    run_until(
        io, [] { return false; }, std::chrono::milliseconds(25));
    ready = read_file(out).find("7AB#01") != std::string::npos;
  }
  ASSERT_TRUE(ready) << "candump did not start: " << read_file(out);
  const std::vector<std::string> frames = {"123#DEADBEEF", "18FEF100#0102030405060708", "321#R4",
                                           "456##1" + std::string(128, 'A'), "7AB#02"};
  for (const std::string& text : frames)
    EXPECT_EQ(port.send(frame_of(text)), SendStatus::kSent) << text;
  for (int i = 0; i < 200 && read_file(out).find("7AB#02") == std::string::npos; ++i)
    run_until(
        io, [] { return false; }, std::chrono::milliseconds(10));
  sh("kill $(cat " + pid + ")");
  // Compare frames, not text: this kernel marks received FD frames with CANFD_FDF, which candump shows in
  // the flag nibble ("456##5" for BRS), and our parser reads that nibble like can-utils does.
  std::vector<std::string> logged;
  std::istringstream lines(read_file(out));
  for (std::string line; std::getline(lines, line);) {
    const std::size_t at = line.find(" vcan0 ");
    ASSERT_NE(at, std::string::npos) << line;
    can::Frame f;
    ASSERT_TRUE(can::parse_frame_text(line.substr(at + 7), f).ok()) << line;
    logged.push_back(can::format_frame_text(f));
  }
  for (const std::string& text : frames) {
    EXPECT_NE(std::find(logged.begin(), logged.end(), can::format_frame_text(frame_of(text))), logged.end())
        << text;
  }
}

TEST(VcanPort, FdFramesRoundTripBetweenTwoPortsAndStayOnTheirBus) {
  boost::asio::io_context io;
  SocketCanPort tx(io, options("vcan0", std::vector<can::IdFilter>{}));
  SocketCanPort rx(io, options("vcan0"));
  SocketCanPort other_bus(io, options("vcan1"));
  Recorder rec;
  Recorder other;
  tx.start(nullptr, nullptr);
  rec.attach(rx);
  other.attach(other_bus);
  std::vector<can::Frame> sent;
  can::Frame fd64;
  fd64.id = 0x1F334455;
  fd64.extended = true;
  fd64.kind = can::FrameKind::kFd;
  fd64.brs = true;
  fd64.len = 64;
  for (std::size_t i = 0; i < 64; ++i)
    fd64.data[i] = static_cast<std::uint8_t>(i * 3 + 1);
  sent.push_back(fd64);
  can::Frame fd12 = frame_of("0AB##2112233445566778899AABBCC");  // ESI, 12 bytes
  sent.push_back(fd12);
  sent.push_back(frame_of("0AC#0102030405060708"));
  for (const can::Frame& f : sent)
    ASSERT_EQ(tx.send(f), SendStatus::kSent);
  ASSERT_TRUE(run_until(io, [&] { return rec.frames.size() >= sent.size(); }));
  ASSERT_EQ(rec.frames.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const can::Frame& got = rec.frames[i].frame;
    EXPECT_EQ(got.kind, sent[i].kind);
    EXPECT_EQ(got.id, sent[i].id);
    EXPECT_EQ(got.extended, sent[i].extended);
    EXPECT_EQ(got.brs, sent[i].brs);
    EXPECT_EQ(got.esi, sent[i].esi);
    ASSERT_EQ(got.len, sent[i].len);
    EXPECT_TRUE(std::equal(got.payload().begin(), got.payload().end(), sent[i].payload().begin()));
  }
  EXPECT_TRUE(other.frames.empty());
}

TEST(VcanPort, PythonCanSendsToAndReceivesFromThePort) {
  // python-can (a different SocketCAN user-space stack) echoes our frame back with id + 1, data reversed.
  const std::string script = scratch("echo.py");
  {
    std::ofstream py(script);
    py << "import can\n"
          "with can.Bus(interface='socketcan', channel='vcan0', fd=True,\n"
          "             can_filters=[{'can_id': 0x3A0, 'can_mask': 0x7FF, 'extended': False}]) as bus:\n"
          "    msg = bus.recv(timeout=20)\n"
          "    assert msg is not None, 'no frame from navgw'\n"
          "    bus.send(can.Message(arbitration_id=msg.arbitration_id + 1, is_extended_id=False,\n"
          "                         data=bytes(reversed(msg.data))))\n";
  }
  const std::string done = scratch("echo.rc");
  ASSERT_EQ(sh("(python3 " + script + "; echo $? > " + done + ") &"), 0);
  boost::asio::io_context io;
  SocketCanPort port(io, options("vcan0", std::vector<can::IdFilter>{{0x3A1, false}}));
  Recorder rec;
  rec.attach(port);
  // Repeat until the Python side, which needs a moment to start, has answered.
  for (int i = 0; i < 600 && rec.frames.empty(); ++i) {
    port.send(frame_of("3A0#0102030405"));
    run_until(
        io, [&] { return !rec.frames.empty(); }, std::chrono::milliseconds(50));
  }
  ASSERT_FALSE(rec.frames.empty()) << "no reply from python-can";
  EXPECT_EQ(can::format_frame_text(rec.frames[0].frame), "3A1#0504030201");
  for (int i = 0; i < 200 && read_file(done).empty(); ++i)
    run_until(
        io, [] { return false; }, std::chrono::milliseconds(10));
  EXPECT_EQ(read_file(done), "0\n");
}

TEST(VcanPort, KernelDropCounterRisesWhenTheReceiverIsStarved) {
  // GIVEN a port with the smallest receive buffer, whose loop does not run while cangen floods the bus
  boost::asio::io_context io;
  SocketCanOptions o = options("vcan0", std::vector<can::IdFilter>{{0x222, false}});
  o.receive_buffer_bytes = 1;  // the kernel raises it to its minimum
  SocketCanPort port(io, o);
  Recorder rec;
  rec.attach(port);
  constexpr int kFlood = 3000;
  ASSERT_EQ(sh("cangen vcan0 -I 222 -L 8 -D i -g 0 -n " + std::to_string(kFlood)), 0);
  // WHEN the loop finally runs, drains what the kernel kept, and then one more frame arrives
  run_until(
      io, [] { return false; }, std::chrono::milliseconds(200));
  const std::size_t kept = rec.frames.size();
  ASSERT_EQ(sh("cansend vcan0 222#FFFFFFFFFFFFFFFF"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.has_text("222#FFFFFFFFFFFFFFFF"); }));
  // THEN that frame's SO_RXQ_OVFL count says how many were lost, and kept + lost = sent
  EXPECT_GT(port.counters().rx_kernel_drops, 0U);
  EXPECT_LT(kept, static_cast<std::size_t>(kFlood));
  EXPECT_EQ(kept + port.counters().rx_kernel_drops, static_cast<std::size_t>(kFlood));
}

TEST(VcanPort, SendingIntoAFullQueueReportsDropsWithoutBlocking) {
  // GIVEN vcan0 behind a token-bucket qdisc of ~8 frames/s with room for two queued frames, so that the
  // kernel answers ENOBUFS like a real controller's full TX queue (txqueuelen exhausted)
  ASSERT_EQ(sh("tc qdisc add dev vcan0 root tbf rate 1kbit burst 100 limit 40"), 0)
      << "tc/sch_tbf unavailable in this kernel";
  boost::asio::io_context io;
  SocketCanOptions o = options("vcan0", std::vector<can::IdFilter>{});
  o.tx_pending_capacity = 4;
  o.tx_max_attempts = 3;
  o.tx_retry_interval = std::chrono::microseconds(200);
  SocketCanPort port(io, o);
  port.start(nullptr, nullptr);
  // WHEN 200 frames are sent back to back from the event loop
  int sent = 0;
  int queued = 0;
  int dropped = 0;
  for (int i = 0; i < 200; ++i) {
    switch (port.send(frame_of("111#00"))) {
      case SendStatus::kSent:
        ++sent;
        break;
      case SendStatus::kQueued:
        ++queued;
        break;
      case SendStatus::kDropped:
        ++dropped;
        break;
      case SendStatus::kError:
        ADD_FAILURE() << "unexpected send error";
        break;
    }
  }
  ASSERT_TRUE(run_until(
      io, [&] { return port.pending_tx() == 0; }, std::chrono::seconds(5)));
  sh("tc qdisc del dev vcan0 root");
  // THEN every call returned, the kernel took a few, and the rest were retried boundedly then dropped
  const gw::PortCounters& c = port.counters();
  EXPECT_GT(sent, 0);
  EXPECT_GT(queued + dropped, 0);
  EXPECT_GT(c.tx_retries, 0U);
  EXPECT_GT(c.tx_dropped, 0U);
  EXPECT_EQ(c.tx_frames + c.tx_dropped, 200U);
  EXPECT_EQ(c.tx_errors, 0U);
}

TEST(VcanPort, ReportsAndSurvivesTheInterfaceGoingDownAndUp) {
  boost::asio::io_context io;
  SocketCanOptions o = options("vcan0", std::vector<can::IdFilter>{{0x1F0, false}});
  o.link_poll_interval = std::chrono::milliseconds(20);
  SocketCanPort port(io, o);
  Recorder rec;
  rec.attach(port);
  ASSERT_EQ(sh("cansend vcan0 1F0#01"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.frames.size() == 1; }));
  // WHEN the link goes down: the port reports it (and sending fails without blocking)
  ASSERT_EQ(sh("ip link set vcan0 down"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.saw(HealthKind::kInterfaceDown); }))
      << "no interface-down event";
  EXPECT_TRUE(port.link_down());
  // AND comes back: the port reports it and receives again on the same socket
  ASSERT_EQ(sh("ip link set vcan0 up"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.saw(HealthKind::kInterfaceUp); })) << "no interface-up event";
  ASSERT_EQ(sh("cansend vcan0 1F0#02"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.has_text("1F0#02"); }));
}

TEST(VcanPort, ReopensWithBackoffWhenTheInterfaceIsRemovedAndRecreated) {
  boost::asio::io_context io;
  SocketCanOptions o = options("vcan1", std::vector<can::IdFilter>{{0x2F0, false}});
  o.reopen_backoff_initial = std::chrono::milliseconds(20);
  o.reopen_backoff_max = std::chrono::milliseconds(80);
  SocketCanPort port(io, o);
  Recorder rec;
  rec.attach(port);
  ASSERT_EQ(sh("ip link del dev vcan1"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.saw(HealthKind::kPortLost); })) << "no port-lost event";
  ASSERT_TRUE(run_until(io, [&] { return rec.saw(HealthKind::kReopenFailed); }));
  ASSERT_EQ(sh("ip link add dev vcan1 type vcan && ip link set up vcan1"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.saw(HealthKind::kReopened); })) << "no reopen";
  ASSERT_EQ(sh("cansend vcan1 2F0#AA"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.has_text("2F0#AA"); }));
  EXPECT_EQ(port.counters().reopens, 1U);
}

TEST(VcanPort, ErrorFramesAreHealthEventsNotFrames) {
  // vcan forwards a frame with CAN_ERR_FLAG like a controller's error report: bus-off + controller passive.
  boost::asio::io_context io;
  SocketCanPort port(io, options("vcan0", std::vector<can::IdFilter>{{0x010, false}}));
  Recorder rec;
  rec.attach(port);
  ASSERT_EQ(sh("cansend vcan0 20000044#0030000000000000 && cansend vcan0 010#00"), 0);
  ASSERT_TRUE(run_until(io, [&] { return rec.frames.size() == 1; }));
  ASSERT_EQ(rec.events.size(), 1U);
  EXPECT_EQ(rec.events[0].kind, HealthKind::kErrorFrame);
  EXPECT_EQ(rec.events[0].error_class, 0x44U);
  EXPECT_EQ(gw::describe(rec.events[0], "vcan0"),
            "vcan0: error frame: controller problem, bus-off [error passive]");
  EXPECT_EQ(port.counters().rx_error_frames, 1U);
}

TEST(VcanPort, OpeningAMissingInterfaceNamesItAndTheErrno) {
  boost::asio::io_context io;
  try {
    SocketCanPort port(io, options("vcan9"));
    FAIL() << "opened a missing interface";
  } catch (const std::system_error& e) {
    EXPECT_EQ(std::string(e.what()), "vcan9: cannot resolve interface index: No such device");
  }
}

}  // namespace
}  // namespace navgw::vcan
