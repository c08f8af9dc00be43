// A consumer of the installed navgw libraries: decodes a frame with a DBC (can_protocol), runs one step of
// the precision mechanization at rest (nav), and carries a late GNSS fix forward (fusion). Exit status 0
// when each result is the one worked out by hand below, 1 otherwise, with the reason on stderr.
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/fusion/ins_navigator.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"

namespace {

int failures = 0;

void check(bool ok, const char* what, double value) {
  if (!ok) {
    std::fprintf(stderr, "consumer: %s (got %.9g)\n", what, value);
    ++failures;
  }
}

}  // namespace

int main() {
  using namespace navgw;

  // 0x25B5 * 0.01 - 67.67 = 28.86 km/h, the RAV4's wheel-speed scaling (Motorola byte order).
  const can::DbcParseResult dbc = can::parse_dbc(R"(VERSION ""
BU_: ABS
BO_ 170 WHEEL_SPEEDS: 8 ABS
 SG_ WHEEL_SPEED_FR : 7|16@0+ (0.01,-67.67) [0|250] "km/h" Vector__XXX
)");
  if (!dbc.database) {
    std::fprintf(stderr, "consumer: the DBC did not parse\n");
    return 1;
  }
  const can::Codec codec(dbc.database);
  can::Frame frame;
  frame.id = 170;
  frame.len = 8;
  frame.data[0] = 0x25;
  frame.data[1] = 0xB5;
  std::vector<can::SignalValue> values(codec.max_signal_count());
  const can::DecodedFrame decoded = codec.decode(frame, values);
  check(decoded.message != nullptr && decoded.result.valid == 1, "WHEEL_SPEEDS not decoded", 0.0);
  check(std::abs(values[0].value - 28.86) < 1e-9, "WHEEL_SPEED_FR is not 28.86 km/h", values[0].value);

  // At rest, level, facing north at 48 deg N: the IMU senses the Earth's rate and the reaction to gravity;
  // 0.01 s of it leaves the position and velocity where they were.
  nav::NavState initial;
  initial.pos = {48.0 * std::numbers::pi / 180.0, 11.0 * std::numbers::pi / 180.0, 500.0};
  const double dt_s = 0.01;
  const nav::Vec3 omega_ie_n(nav::wgs84::kEarthRate_radps * std::cos(initial.pos.lat_rad), 0.0,
                             -nav::wgs84::kEarthRate_radps * std::sin(initial.pos.lat_rad));
  nav::ImuIncrement imu;
  imu.t_s = dt_s;
  imu.dt_s = dt_s;
  imu.dtheta_ib_b_rad = omega_ie_n * dt_s;
  imu.dv_ib_b_mps = -nav::gravity_n(initial.pos) * dt_s;
  nav::PrecisionNedIns ins(initial);
  check(ins.step(imu) == nav::StepStatus::kOk, "the mechanization step failed", 0.0);
  check(ins.state().v_eb_n_mps.norm() < 1e-6, "velocity after one step at rest",
        ins.state().v_eb_n_mps.norm());
  check(std::abs(ins.state().pos.h_m - 500.0) < 1e-6, "height after one step at rest", ins.state().pos.h_m);

  // A fix 0.1 s old, driving north at 10 m/s: carried forward by v age = 1 m north.
  const nav::Vec3 v_n(10.0, 0.0, 0.0);
  const gw::AlignedFix fix = gw::align_late_fix(initial.pos, v_n, 0.1, v_n, nav::Vec3::Zero());
  const double north_m = (fix.position.lat_rad - initial.pos.lat_rad) *
                         (nav::radii_of_curvature(initial.pos.lat_rad).R_N_m + initial.pos.h_m);
  check(std::abs(north_m - 1.0) < 1e-3, "the late fix did not move 1 m north", north_m);

  if (failures == 0) std::printf("consumer: decode, mechanization and fusion from the installed navgw: ok\n");
  return failures == 0 ? 0 : 1;
}
