// The output contract read back: frames scheduled by OutputScheduler from known solutions, decoded by
// SolutionDecoder, give those solutions within the quantization of each signal of dbc/nav_output.dbc.
#include "navgw/gateway/solution_decoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "navgw/gateway/output.hpp"
#include "navgw/tools/dbc_commands.hpp"

namespace navgw::gw {
namespace {

const std::string kDbc = std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc";
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr std::int64_t kMs = 1'000'000;
constexpr double kT0 = 1700000000.0;  // start of the published stretch, seconds since 1970

// A solution moving with time: t_s on the sensor time base.
Solution solution_at(double t_s) {
  Solution s;
  s.t_s = t_s;
  t_s -= kT0;
  s.mode = NavMode::kDeadReckoning;
  s.valid = kAttitudeValid | kHeadingValid | kVelocityValid | kPositionValid;
  s.used = kSensorWheels | kSensorImu;
  s.timed_out = kSensorBaro;
  s.lat_rad = (52.52 + 1e-5 * t_s) * kDegToRad;
  s.lon_rad = (13.40 - 2e-5 * t_s) * kDegToRad;
  s.h_m = 34.5 + 0.1 * t_s;
  s.vn_mps = 1.25;
  s.ve_mps = -3.5;
  s.vd_mps = 0.02;
  s.roll_rad = 0.01;
  s.pitch_rad = -0.02;
  s.heading_rad = 4.5;
  s.sigma_north_m = 1.5;
  s.sigma_east_m = 2.5;
  s.distance_m = 100.0 + 3.7 * t_s;
  s.speed_mps = 3.7;
  return s;
}

std::vector<can::Frame> publish(double t0_s, double duration_s, bool fd) {
  OutputConfig oc;
  oc.dbc = kDbc;
  oc.fd_single_frame = fd;
  OutputScheduler scheduler(oc, load_dbc_or_throw(kDbc));
  std::vector<can::Frame> out;
  const auto t0_ns = static_cast<std::int64_t>(std::llround(t0_s * 1e9));
  for (std::int64_t t = t0_ns; t <= t0_ns + static_cast<std::int64_t>(duration_s * 1e9); t += kMs) {
    const double t_s = static_cast<double>(t) * 1e-9;
    scheduler.advance(t, solution_at(t_s), OutputDiagnostics{},
                      [&](std::int64_t, const can::Frame& f) { out.push_back(f); });
  }
  return out;
}

// odometer_period_s: the distance is published at 10 Hz in the classic frames, in every FD frame.
void expect_matches(const Solution& got, double slot_s, double odometer_period_s) {
  // The solution published in a slot is the state at the last advance before it: up to 1 ms earlier.
  const Solution want = solution_at(slot_s);
  EXPECT_EQ(got.mode, want.mode);
  EXPECT_EQ(got.valid, want.valid);
  EXPECT_EQ(got.used, want.used);
  EXPECT_EQ(got.timed_out, want.timed_out);
  // LATITUDE/LONGITUDE: 1e-7 deg; 1 ms of motion is 1e-8 deg.
  EXPECT_NEAR(got.lat_rad / kDegToRad, want.lat_rad / kDegToRad, 1.1e-7);
  EXPECT_NEAR(got.lon_rad / kDegToRad, want.lon_rad / kDegToRad, 1.1e-7);
  EXPECT_NEAR(got.h_m, want.h_m, 0.011);
  EXPECT_NEAR(got.vn_mps, want.vn_mps, 0.006);
  EXPECT_NEAR(got.ve_mps, want.ve_mps, 0.006);
  EXPECT_NEAR(got.heading_rad, want.heading_rad, 1e-3);
  EXPECT_NEAR(got.sigma_east_m, want.sigma_east_m, 0.011);
  // Between odometer frames the decoded distance is the last one received.
  const double since_odometer_s = std::fmod(slot_s - kT0 + 1e-6, odometer_period_s) - 1e-6;
  EXPECT_NEAR(got.distance_m, want.distance_m - 3.7 * since_odometer_s, 0.02);
}

// Every solution the decoder gives for `frames`, the last epoch's included.
std::vector<Solution> decode(SolutionDecoder& decoder, const std::vector<can::Frame>& frames) {
  std::vector<Solution> got;
  for (const can::Frame& f : frames)
    if (auto s = decoder.feed(f)) got.push_back(*s);
  if (auto s = decoder.finish()) got.push_back(*s);
  return got;
}

// GIVEN two seconds of classic output frames (100 Hz position, 10 Hz status), WHEN decoded, THEN there is
// one solution per 10 ms slot, at its SOLUTION_TIME, equal to the published one within quantization.
TEST(SolutionDecoder, ClassicFramesDecodeToThePublishedSolutions) {
  SolutionDecoder decoder(load_dbc_or_throw(kDbc));
  const std::vector<Solution> got = decode(decoder, publish(kT0, 2.0, false));
  ASSERT_GE(got.size(), 195U);
  EXPECT_EQ(decoder.counters().rejected_e2e, 0U);
  EXPECT_EQ(decoder.counters().other_id, 0U);
  for (std::size_t i = 1; i < got.size(); ++i)
    ASSERT_NEAR(got[i].t_s - got[i - 1].t_s, 0.010, 1e-6) << i;
  // The status frame comes at 10 Hz: from the first one on, every epoch carries its flags.
  std::size_t first_status = 0;
  while (first_status < got.size() && got[first_status].mode != NavMode::kDeadReckoning)
    ++first_status;
  ASSERT_LT(first_status, 11U);
  // NAV_STATUS precedes NAV_TIME in its slot and so lands in the epoch before: the first full epoch is
  // the one after.
  for (std::size_t i = first_status + 1; i < got.size(); ++i)
    expect_matches(got[i], got[i].t_s, 0.1);
}

// GIVEN the CAN FD single frame, THEN the same.
TEST(SolutionDecoder, FdSingleFrameDecodesToThePublishedSolutions) {
  SolutionDecoder decoder(load_dbc_or_throw(kDbc));
  const std::vector<Solution> got = decode(decoder, publish(kT0, 1.0, true));
  ASSERT_GE(got.size(), 95U);
  for (const Solution& s : got)
    expect_matches(s, s.t_s, 0.01);
}

// GIVEN a frame with a corrupted CRC and a foreign id, THEN they are counted and not used.
TEST(SolutionDecoder, CorruptedAndForeignFramesAreCountedNotUsed) {
  std::vector<can::Frame> frames = publish(kT0, 0.5, false);
  ASSERT_GT(frames.size(), 20U);
  std::size_t latitude = 0;
  while (frames[latitude].id != 0x602)
    ++latitude;
  frames[latitude].data[1] ^= 0x40U;  // a latitude bit flipped on the bus
  SolutionDecoder decoder(load_dbc_or_throw(kDbc));
  can::Frame foreign;
  foreign.id = 0x123;
  foreign.len = 8;
  std::size_t epochs = 0;
  for (const can::Frame& c : frames) {
    if (decoder.feed(c)) ++epochs;
    EXPECT_FALSE(decoder.feed(foreign).has_value());
  }
  EXPECT_EQ(decoder.counters().rejected_e2e, 1U);
  EXPECT_EQ(decoder.counters().other_id, frames.size());
  EXPECT_GT(epochs, 40U);
}

}  // namespace
}  // namespace navgw::gw
