// Time gaps through the whole gateway path: a simulated drive's CAN frames (navgw sim) with their
// timestamps jumped forward or back, or with seconds of frames lost, fed to the pipeline of a shipped
// configuration, every published solution compared with the truth. The rule (nav/sample_interval.hpp,
// fusion/validity.hpp): after the fault a quantity is either flagged invalid or within 3 sigma of the
// truth (horizontal radius against 3 x hypot(sigma_north, sigma_east)); nothing is ever non-finite.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "log_drive.hpp"
#include "navgw/can/candump.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"
#include "shipped_config.hpp"

namespace navgw::gw {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr double kBackwardSettleS = 0.05;
// Below any accuracy model's resolution: a wheel tick, a cycle's travel at walking pace (an exact configured
// start has sigma 0).
constexpr double kResolutionM = 0.05;

// Three minutes of the urban drive (a 20 s stop, then streets) with GNSS, consumer IMU, seed 7: simulated
// once for every case of this file.
const test::LogDrive& drive() {
  static const test::LogDrive d = [] {
    const std::string dir = NAVGW_TEST_OUTPUT_DIR;
    // One pair of files per process: ctest runs the cases in parallel processes.
    const std::string stem = dir + "/gap_drive_" + std::to_string(::getpid());
    const std::string log = stem + ".log";
    const std::string truth = stem + "_truth.csv";
    std::filesystem::create_directories(dir);
    const std::string command = std::string("'") + NAVGW_BINARY +
                                "' sim urban --duration 180 --gnss --grade consumer --seed 7 --dbc '" +
                                NAVGW_SOURCE_DIR + "/dbc/vehicle_sensors.dbc' --out-log '" + log +
                                "' --truth '" + truth + "' 2>/dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    test::LogDrive out = test::load_log_drive(log, truth);
    std::filesystem::remove(log);
    std::filesystem::remove(truth);
    return out;
  }();
  return d;
}

// kJump: every timestamp from the fault on moved by length_s; kDropout: the frames of length_s lost;
// kGarbage: the payload of every frame of length_s replaced by random bytes (fixed seed).
enum class Fault { kJump, kDropout, kGarbage };

struct Case {
  const char* name;
  Fault fault;
  double at_s;      // drive time of the fault
  double length_s;  // jump (negative: backwards) or lost seconds
  bool gnss;
  bool dead_reckoning;  // navigation.mode = "dead_reckoning", else the shipped "auto" (the strapdown filter)
  // The solutions checked: those within window_s after the fault. The strapdown filter's own consistency
  // over a long GNSS-free stretch is not this file's subject (issue #12,
  // tools/tests/independent_drive_test.cpp and docs/accuracy.md; with GNSS its position sigma is too small
  // for correlated receiver errors); its first seconds after the fault are.
  double window_s;
  // The 3-sigma check. Off for GNSS-aided runs: their position sigma is already too small without a fault
  // (no_fault_gnss: the error reaches 5 x 3 sigma; issue #12), which is no measure of the time rule.
  bool check_sigma = true;
};

struct Outcome {
  std::uint64_t solutions_after = 0;
  std::uint64_t position_valid_after = 0;
  std::uint64_t outside_3_sigma = 0;
  std::uint64_t non_finite = 0;
  double worst_ratio = 0.0;  // largest horizontal error / (3 sigma) among valid solutions
  Solution worst;            // ... that solution
  double worst_error_m = 0.0;
  bool discontinuity_seen = false;
  bool valid_at_end = false;  // the window's last solution has a valid position
  TimeFaults faults;
};

double shift_of(const Case& c) {
  return c.fault == Fault::kJump ? c.length_s : 0.0;
}

Outcome run(const Case& c) {
  std::string text = test::shipped_config_text("vehicle_sensors.toml");
  test::replace_all(text, "../../dbc/", std::string(NAVGW_SOURCE_DIR) + "/dbc/");
  if (c.gnss) test::add_simulated_gnss(text);
  if (c.dead_reckoning) {
    EXPECT_EQ(test::replace_all(text, "mode = \"auto\"", "mode = \"dead_reckoning\""), 1U);
  }
  Pipeline pipeline(load_config(test::write_test_config(text, std::string("gap_") + c.name + ".toml")));
  TruthComparison truth(drive().truth);
  const std::int64_t t0 = drive().frames.front().t_ns;
  const std::int64_t fault_ns = t0 + static_cast<std::int64_t>(c.at_s * kNsPerS);
  const std::int64_t length_ns = static_cast<std::int64_t>(c.length_s * kNsPerS);
  // The log time of a solution -> the drive time its truth is at.
  const double shift_s = shift_of(c);
  // The first log time whose solutions are after the fault. A backward jump: the frames stamped before
  // the latest time are dropped, the first one after it (drive time + |jump|) is bridged; the slot before
  // that still holds the state of the drive time of the jump.
  const double fault_log_s = static_cast<double>(fault_ns) * 1e-9 +
                             (c.fault == Fault::kJump ? std::max(c.length_s, 0.0) : 0.0) +
                             (c.length_s < 0 ? kBackwardSettleS : 0.0);
  Outcome o;
  pipeline.set_observer([&](const Solution& s) {
    const bool finite = std::isfinite(s.lat_rad) && std::isfinite(s.lon_rad) && std::isfinite(s.h_m) &&
                        std::isfinite(s.sigma_north_m) && std::isfinite(s.sigma_east_m) &&
                        std::abs(s.lat_rad) <= std::numbers::pi / 2;
    if (!finite) ++o.non_finite;
    if (s.time_discontinuity) o.discontinuity_seen = true;
    o.faults = s.time_faults;
    if (s.t_s < fault_log_s) return;
    const double t_drive = s.t_s - shift_s;
    if (t_drive < truth.truth().front().t_s || t_drive > truth.truth().back().t_s) return;
    if (s.t_s > fault_log_s + c.window_s) return;
    ++o.solutions_after;
    o.valid_at_end = (s.valid & kPositionValid) != 0;
    if ((s.valid & kPositionValid) == 0) return;
    ++o.position_valid_after;
    const TrajectoryPoint p = truth.truth_at(t_drive);
    const nav::RadiiOfCurvature r = nav::radii_of_curvature(p.lat_rad);
    const double e_n = (s.lat_rad - p.lat_rad) * (r.R_N_m + p.h_m);
    const double e_e = (s.lon_rad - p.lon_rad) * (r.R_E_m + p.h_m) * std::cos(p.lat_rad);
    const double ratio =
        std::hypot(e_n, e_e) / (3.0 * std::hypot(s.sigma_north_m, s.sigma_east_m) + kResolutionM);
    if (ratio > o.worst_ratio) {
      o.worst_ratio = ratio;
      o.worst = s;
      o.worst_error_m = std::hypot(e_n, e_e);
    }
    if (ratio > 1.0) ++o.outside_3_sigma;
  });
  const auto sink = [](std::int64_t, const can::Frame&) {};
  std::uint64_t random = 20261218;
  for (const can::TimedFrame& f : drive().frames) {
    can::TimedFrame g = f;
    if (f.t_ns >= fault_ns) {
      const bool within = f.t_ns < fault_ns + length_ns;
      if (c.fault == Fault::kDropout && within) continue;
      if (c.fault == Fault::kJump) g.t_ns += length_ns;
      if (c.fault == Fault::kGarbage && within) {
        for (std::size_t i = 0; i < g.frame.len; ++i) {
          random = random * 6364136223846793005ULL + 1442695040888963407ULL;  // Knuth's MMIX LCG
          g.frame.data[i] = static_cast<std::uint8_t>(random >> 56);
        }
      }
    }
    pipeline.on_frame(0, g, sink);
  }
  return o;
}

class TimeGapReplay : public ::testing::TestWithParam<Case> {};

TEST_P(TimeGapReplay, AfterTheFaultThePositionIsWithinThreeSigmaOrFlaggedInvalid) {
  const Case& c = GetParam();
  const Outcome o = run(c);
  std::printf(
      "%s: %llu solutions after the fault, %llu with a valid position, worst error %.2f of 3 sigma; "
      "%u gaps, %u out of order, %u bridged\n",
      c.name, static_cast<unsigned long long>(o.solutions_after),
      static_cast<unsigned long long>(o.position_valid_after), o.worst_ratio, o.faults.gaps,
      o.faults.out_of_order, o.faults.bridged);
  EXPECT_GT(o.solutions_after, 500U);
  EXPECT_EQ(o.non_finite, 0U);
  if (c.check_sigma) {
    EXPECT_EQ(o.outside_3_sigma, 0U) << "worst " << o.worst_ratio << " of 3 sigma at "
                                     << o.worst.t_s - shift_of(c) << " s: error " << o.worst_error_m
                                     << " m, sigma "
                                     << std::hypot(o.worst.sigma_north_m, o.worst.sigma_east_m) << " m, mode "
                                     << mode_name(o.worst.mode) << ", filter "
                                     << static_cast<int>(o.worst.filter);
  }
  if (c.length_s > 0) {
    EXPECT_GE(o.faults.gaps, 1U);
    EXPECT_GE(o.faults.bridged, 1U);
    EXPECT_TRUE(o.discontinuity_seen);
  } else if (c.length_s < 0) {
    EXPECT_GT(o.faults.out_of_order, 0U);
    EXPECT_GE(o.faults.bridged, 1U);  // the dropped samples' time is a gap
  } else {
    EXPECT_EQ(o.faults.gaps + o.faults.out_of_order, 0U);
    EXPECT_FALSE(o.discontinuity_seen);
  }
  // With GNSS the filter comes back within the window.
  if (c.gnss) {
    EXPECT_TRUE(o.valid_at_end);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Faults, TimeGapReplay,
    ::testing::Values(
        // Dead reckoning, the whole drive after the fault (up to 165 s).
        Case{"dr_no_fault", Fault::kDropout, 15.0, 0.0, false, true, 1e9},
        Case{"dr_rest_jump_half_second", Fault::kJump, 15.0, 0.5, false, true, 1e9},
        Case{"dr_rest_jump_30s", Fault::kJump, 15.0, 30.0, false, true, 1e9},
        Case{"dr_rest_jump_hour", Fault::kJump, 15.0, 3600.0, false, true, 1e9},
        Case{"dr_rest_jump_day", Fault::kJump, 15.0, 86400.0, false, true, 1e9},
        Case{"dr_rest_jump_1e6s", Fault::kJump, 15.0, 1e6, false, true, 1e9},
        Case{"dr_driving_jump_120s", Fault::kJump, 40.0, 120.0, false, true, 1e9},
        Case{"dr_driving_back_5s", Fault::kJump, 40.0, -5.0, false, true, 1e9},
        Case{"dr_driving_dropout_half_second", Fault::kDropout, 40.0, 0.5, false, true, 1e9},
        Case{"dr_driving_dropout_2s", Fault::kDropout, 40.0, 2.0, false, true, 1e9},
        Case{"dr_driving_garbage_2s", Fault::kGarbage, 40.0, 2.0, false, true, 1e9},
        // The strapdown filter (dead reckoning behind it), 10 s after the fault.
        Case{"ins_no_fault", Fault::kDropout, 15.0, 0.0, false, false, 10.0},
        Case{"ins_rest_jump_half_second", Fault::kJump, 15.0, 0.5, false, false, 10.0},
        Case{"ins_rest_jump_30s", Fault::kJump, 15.0, 30.0, false, false, 10.0},
        Case{"ins_rest_jump_120s", Fault::kJump, 15.0, 120.0, false, false, 10.0},
        Case{"ins_rest_jump_day", Fault::kJump, 15.0, 86400.0, false, false, 10.0},
        Case{"ins_driving_jump_120s", Fault::kJump, 40.0, 120.0, false, false, 10.0},
        Case{"ins_driving_back_5s", Fault::kJump, 40.0, -5.0, false, false, 10.0},
        Case{"ins_driving_dropout_half_second", Fault::kDropout, 40.0, 0.5, false, false, 10.0},
        Case{"ins_driving_dropout_2s", Fault::kDropout, 40.0, 2.0, false, false, 10.0},
        Case{"ins_driving_garbage_2s", Fault::kGarbage, 40.0, 2.0, false, false, 10.0},
        Case{"ins_no_fault_gnss", Fault::kDropout, 15.0, 0.0, true, false, 10.0, false},
        Case{"ins_driving_dropout_2s_gnss", Fault::kDropout, 40.0, 2.0, true, false, 10.0, false},
        Case{"ins_rest_jump_hour_gnss", Fault::kJump, 15.0, 3600.0, true, false, 10.0, false}),
    [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace navgw::gw
