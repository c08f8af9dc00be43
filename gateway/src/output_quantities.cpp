#include "navgw/gateway/output_quantities.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace navgw::gw {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

constexpr double bit(std::uint8_t flags, std::uint8_t mask) {
  return (flags & mask) != 0 ? 1.0 : 0.0;
}
constexpr void set_bit(std::uint8_t& flags, std::uint8_t mask, double value) {
  flags = value != 0.0 ? static_cast<std::uint8_t>(flags | mask) : static_cast<std::uint8_t>(flags & ~mask);
}

// A Solution member published as member * SCALE.
#define NAVGW_FIELD(NAME, MEMBER, SCALE)                                                                    \
  OutputQuantity {                                                                                          \
    NAME, [](const Solution& s, const OutputDiagnostics&, double) -> double { return s.MEMBER * (SCALE); }, \
        [](Solution& s, double v) { s.MEMBER = v / (SCALE); }                                               \
  }
// One bit of a Solution flag byte, published as 0/1.
#define NAVGW_BIT(NAME, MEMBER, MASK)                                                                        \
  OutputQuantity {                                                                                           \
    NAME, [](const Solution& s, const OutputDiagnostics&, double) -> double { return bit(s.MEMBER, MASK); }, \
        [](Solution& s, double v) { set_bit(s.MEMBER, MASK, v); }                                            \
  }
// A whole Solution flag byte (the FD frame's flag bytes).
#define NAVGW_BYTE(NAME, MEMBER)                                                            \
  OutputQuantity {                                                                          \
    NAME,                                                                                   \
        [](const Solution& s, const OutputDiagnostics&, double) -> double {                 \
          return static_cast<double>(s.MEMBER);                                             \
        },                                                                                  \
        [](Solution& s, double v) { s.MEMBER = static_cast<std::uint8_t>(std::lround(v)); } \
  }
// A 1-sigma accuracy: published only while its quantity is valid, else "not available" (NaN, which the
// output encodes as the signal's not_available value; fusion/validity.hpp).
#define NAVGW_ACCURACY(NAME, MEMBER, VALID)                                 \
  OutputQuantity {                                                          \
    NAME,                                                                   \
        [](const Solution& s, const OutputDiagnostics&, double) -> double { \
          return (s.valid & (VALID)) != 0 ? s.MEMBER : kNotAvailable;       \
        },                                                                  \
        [](Solution& s, double v) { s.MEMBER = v; }                         \
  }
// Published only (see OutputQuantity::set).
#define NAVGW_PUBLISHED(NAME, EXPR)                                             \
  OutputQuantity {                                                              \
    NAME,                                                                       \
        [](const Solution& s, const OutputDiagnostics& d, double t) -> double { \
          (void)s;                                                              \
          (void)d;                                                              \
          (void)t;                                                              \
          return EXPR;                                                          \
        },                                                                      \
        nullptr                                                                 \
  }

// A Solution counter published modulo the field's range.
#define NAVGW_COUNT(NAME, MEMBER, MODULO)                                                    \
  OutputQuantity {                                                                           \
    NAME,                                                                                    \
        [](const Solution& s, const OutputDiagnostics&, double) -> double {                  \
          return static_cast<double>(s.MEMBER % (MODULO));                                   \
        },                                                                                   \
        [](Solution& s, double v) { s.MEMBER = static_cast<std::uint32_t>(std::lround(v)); } \
  }

const std::array kQuantities{
    OutputQuantity{"NAV_MODE",
                   [](const Solution& s, const OutputDiagnostics&, double) -> double {
                     return static_cast<double>(s.mode);
                   },
                   [](Solution& s, double v) {
                     const long mode = std::lround(v);
                     s.mode = mode >= 0 && mode <= static_cast<long>(NavMode::kInvalid)
                                  ? static_cast<NavMode>(mode)
                                  : NavMode::kInvalid;
                   }},
    NAVGW_BIT("ATTITUDE_VALID", valid, kAttitudeValid),
    NAVGW_BIT("HEADING_VALID", valid, kHeadingValid),
    NAVGW_BIT("VELOCITY_VALID", valid, kVelocityValid),
    NAVGW_BIT("POSITION_VALID", valid, kPositionValid),
    NAVGW_BIT("ALTITUDE_VALID", valid, kAltitudeValid),
    NAVGW_BIT("CALIBRATION_VALID", valid, kCalibrationValid),
    NAVGW_BIT("ALIGNMENT_CONVERGED", valid, kAlignmentConverged),
    NAVGW_BIT("NUMERICAL_FAULT", valid, kNumericalFault),
    NAVGW_BIT("WHEELS_USED", used, kSensorWheels),
    NAVGW_BIT("IMU_USED", used, kSensorImu),
    NAVGW_BIT("ESC_USED", used, kSensorEsc),
    NAVGW_BIT("BARO_USED", used, kSensorBaro),
    NAVGW_BIT("MAG_USED", used, kSensorMag),
    NAVGW_BIT("GNSS_USED", used, kSensorGnss),
    NAVGW_BIT("GEAR_USED", used, kSensorGear),
    NAVGW_BIT("STEERING_USED", used, kSensorSteering),
    NAVGW_BIT("WHEELS_TIMEOUT", timed_out, kSensorWheels),
    NAVGW_BIT("IMU_TIMEOUT", timed_out, kSensorImu),
    NAVGW_BIT("ESC_TIMEOUT", timed_out, kSensorEsc),
    NAVGW_BIT("BARO_TIMEOUT", timed_out, kSensorBaro),
    NAVGW_BIT("MAG_TIMEOUT", timed_out, kSensorMag),
    NAVGW_BIT("GNSS_TIMEOUT", timed_out, kSensorGnss),
    NAVGW_BIT("GEAR_TIMEOUT", timed_out, kSensorGear),
    NAVGW_BIT("STEERING_TIMEOUT", timed_out, kSensorSteering),
    NAVGW_BIT("ZUPT_ACTIVE", events, kZuptActive),
    NAVGW_BIT("ZARU_ACTIVE", events, kZaruActive),
    NAVGW_BIT("WHEEL_SLIP", events, kWheelSlip),
    NAVGW_BIT("MAG_DISTURBED", events, kMagDisturbed),
    NAVGW_BIT("ODOMETER_REJECTED", events, kOdometerRejected),
    NAVGW_BIT("BARO_REJECTED", events, kBaroRejected),
    NAVGW_BIT("MAG_REJECTED", events, kMagRejected),
    NAVGW_BIT("GNSS_REJECTED", events, kGnssRejected),
    NAVGW_BYTE("VALID_FLAGS", valid),
    NAVGW_BYTE("USED_FLAGS", used),
    NAVGW_BYTE("TIMEOUT_FLAGS", timed_out),
    NAVGW_BYTE("EVENT_FLAGS", events),
    NAVGW_FIELD("DEAD_RECKONING_TIME", dead_reckoning_s, 1.0),
    NAVGW_PUBLISHED("SOLUTION_TIME", t + d.wall_offset_s),
    NAVGW_FIELD("LATITUDE", lat_rad, kRadToDeg),
    NAVGW_FIELD("LONGITUDE", lon_rad, kRadToDeg),
    NAVGW_FIELD("ALTITUDE", h_m, 1.0),
    NAVGW_ACCURACY("NORTH_ACCURACY", sigma_north_m, kPositionValid),
    NAVGW_ACCURACY("EAST_ACCURACY", sigma_east_m, kPositionValid),
    NAVGW_ACCURACY("ALTITUDE_ACCURACY", sigma_down_m, kAltitudeValid),
    NAVGW_FIELD("VELOCITY_N", vn_mps, 1.0),
    NAVGW_FIELD("VELOCITY_E", ve_mps, 1.0),
    NAVGW_FIELD("VELOCITY_D", vd_mps, 1.0),
    NAVGW_ACCURACY("VELOCITY_N_ACCURACY", sigma_vn_mps, kVelocityValid),
    NAVGW_ACCURACY("VELOCITY_E_ACCURACY", sigma_ve_mps, kVelocityValid),
    NAVGW_ACCURACY("VELOCITY_D_ACCURACY", sigma_vd_mps, kVelocityValid),
    NAVGW_PUBLISHED("VELOCITY_ACCURACY",
                    (s.valid & kVelocityValid) != 0
                        ? std::sqrt(s.sigma_vn_mps * s.sigma_vn_mps + s.sigma_ve_mps * s.sigma_ve_mps +
                                    s.sigma_vd_mps * s.sigma_vd_mps)
                        : kNotAvailable),
    NAVGW_FIELD("ROLL", roll_rad, 1.0),
    NAVGW_FIELD("PITCH", pitch_rad, 1.0),
    NAVGW_FIELD("HEADING", heading_rad, 1.0),
    NAVGW_ACCURACY("ROLL_ACCURACY", sigma_roll_rad, kAttitudeValid),
    NAVGW_ACCURACY("PITCH_ACCURACY", sigma_pitch_rad, kAttitudeValid),
    NAVGW_ACCURACY("HEADING_ACCURACY", sigma_heading_rad, kHeadingValid),
    NAVGW_FIELD("RATE_X", rate_x_radps, 1.0),
    NAVGW_FIELD("RATE_Y", rate_y_radps, 1.0),
    NAVGW_FIELD("RATE_Z", rate_z_radps, 1.0),
    NAVGW_FIELD("ACCEL_X", accel_x_mps2, 1.0),
    NAVGW_FIELD("ACCEL_Y", accel_y_mps2, 1.0),
    NAVGW_FIELD("ACCEL_Z", accel_z_mps2, 1.0),
    // The bus carries the unsigned path length; a consumer sees the magnitude.
    OutputQuantity{
        "DISTANCE",
        [](const Solution& s, const OutputDiagnostics&, double) -> double { return std::abs(s.distance_m); },
        [](Solution& s, double v) { s.distance_m = v; }},
    NAVGW_FIELD("SPEED", speed_mps, 1.0),
    NAVGW_FIELD("ODO_SCALE_ERROR", odo_scale_error, 1.0),
    NAVGW_FIELD("MOUNT_YAW", mount_yaw_rad, 1.0),
    NAVGW_FIELD("BARO_BIAS", baro_bias_m, 1.0),
    NAVGW_FIELD("GYRO_BIAS_X", gyro_bias_x_radps, kRadToDeg),
    NAVGW_FIELD("GYRO_BIAS_Y", gyro_bias_y_radps, kRadToDeg),
    NAVGW_FIELD("GYRO_BIAS_Z", gyro_bias_z_radps, kRadToDeg),
    NAVGW_FIELD("ACCEL_BIAS_X", accel_bias_x_mps2, 1.0),
    NAVGW_FIELD("ACCEL_BIAS_Y", accel_bias_y_mps2, 1.0),
    NAVGW_FIELD("ACCEL_BIAS_Z", accel_bias_z_mps2, 1.0),
    NAVGW_FIELD("POS_TEST_RATIO", pos_test_ratio, 1.0),
    NAVGW_FIELD("VEL_TEST_RATIO", vel_test_ratio, 1.0),
    NAVGW_FIELD("ODO_TEST_RATIO", odo_test_ratio, 1.0),
    NAVGW_FIELD("HGT_TEST_RATIO", hgt_test_ratio, 1.0),
    NAVGW_FIELD("MAG_TEST_RATIO", mag_test_ratio, 1.0),
    OutputQuantity{"IMU_CLIPPED",
                   [](const Solution& s, const OutputDiagnostics&, double) -> double {
                     return s.imu_clipped ? 1.0 : 0.0;
                   },
                   [](Solution& s, double v) { s.imu_clipped = v != 0.0; }},
    OutputQuantity{"FILTER_KIND",
                   [](const Solution& s, const OutputDiagnostics&, double) -> double {
                     return static_cast<double>(s.filter);
                   },
                   [](Solution& s, double v) {
                     const long k = std::lround(v);
                     s.filter = k == 1   ? FilterKind::kStrapdown
                                : k == 2 ? FilterKind::kPlanar
                                         : FilterKind::kDeadReckoning;
                   }},
    // Wrapping counters: the frame's field width (4, 8 or 12 bits); the decoder reads the wrapped count.
    NAVGW_COUNT("FILTER_RESETS", filter_resets, 16),
    NAVGW_COUNT("GNSS_REJECTS", gnss_rejects, 4096),
    NAVGW_COUNT("ODO_REJECTS", odo_rejects, 4096),
    NAVGW_COUNT("BARO_REJECTS", baro_rejects, 4096),
    NAVGW_COUNT("MAG_REJECTS", mag_rejects, 4096),
    NAVGW_PUBLISHED("REJECTED_CHECKSUM", static_cast<double>(d.rejected_checksum % 4096)),
    NAVGW_PUBLISHED("REJECTED_COUNTER", static_cast<double>(d.rejected_counter % 4096)),
    NAVGW_PUBLISHED("REJECTED_LENGTH", static_cast<double>(d.rejected_length % 256)),
    NAVGW_PUBLISHED("REJECTED_RANGE", static_cast<double>(d.rejected_range % 256)),
    NAVGW_PUBLISHED("TX_DROPPED", static_cast<double>(d.link.tx_dropped % 256)),
    NAVGW_COUNT("TIME_GAPS", time_faults.gaps, 4096),
    NAVGW_COUNT("TIME_BACKWARDS", time_faults.out_of_order, 4096),
    NAVGW_PUBLISHED("CLOCK_STEPS", static_cast<double>(d.clock_steps % 256)),
    OutputQuantity{"TIME_DISCONTINUITY",
                   [](const Solution& s, const OutputDiagnostics&, double) -> double {
                     return s.time_discontinuity ? 1.0 : 0.0;
                   },
                   [](Solution& s, double v) { s.time_discontinuity = v != 0.0; }},
    // Saturating, not wrapping: a consumer must never read a wrapped 0 as "no foreign frames".
    NAVGW_PUBLISHED("FOREIGN_FRAMES",
                    static_cast<double>(std::min<std::uint64_t>(d.link.foreign_frames, 4095))),
    NAVGW_PUBLISHED("FOREIGN_TRANSMITTER", d.link.foreign_transmitter ? 1.0 : 0.0),
};
#undef NAVGW_FIELD
#undef NAVGW_BIT
#undef NAVGW_BYTE
#undef NAVGW_PUBLISHED
#undef NAVGW_COUNT
#undef NAVGW_ACCURACY

}  // namespace

const OutputQuantity* find_output_quantity(std::string_view name) noexcept {
  const auto it = std::find_if(kQuantities.begin(), kQuantities.end(),
                               [&](const OutputQuantity& q) { return q.name == name; });
  return it == kQuantities.end() ? nullptr : &*it;
}

}  // namespace navgw::gw
