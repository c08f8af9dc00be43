// The offline strapdown INS behind `navgw ins` (cli_ins.cpp wires it to CLI11), as functions that tests
// call directly. The command-line contract, which scripts rely on:
//
//   navgw ins --imu IMU.csv --init T,LAT_DEG,LON_DEG,H_M,VN,VE,VD,ROLL_DEG,PITCH_DEG,YAW_DEG --out NAV.csv
//             [--mechanization ned|eci-first-order]
//
//   IMU.csv  a header row naming the columns t,wx,wy,wz,fx,fy,fz (any order; further columns are ignored),
//            then one row per sample: t in seconds, the body-frame angular rate of the body w.r.t.
//            inertial space (rad/s) and specific force (m/s^2), each the mean over the interval that ends at
//            t. The first interval starts at the --init time T; times must increase strictly, by no more
//            than the time rule's bound (nav/sample_interval.hpp: 2 of the IMU's cycles, within
//            0.1..1 s; 1 s before the cycle is learned), and the samples must be within any IMU's range
//            (|rate| <= 1000 rad/s, |specific force| <= 10,000 m/s^2). Fields are
//            decimal numbers (spaces around them allowed); line ends LF or CRLF; blank lines are skipped.
//   --init   the state at time T: geodetic WGS84 latitude/longitude in degrees, ellipsoidal height (m),
//            NED velocity (m/s), roll, pitch and yaw (heading, clockwise from north) in degrees.
//   NAV.csv  header t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg (the Groves profile layout of
//            trajectory_io.hpp), one row per IMU sample with the state at its time, every value the
//            shortest decimal that reads back to the same double.
//   ned              the precision NED mechanization (nav::PrecisionNedIns), the default
//   eci-first-order  the first-order ECI mechanization of the course (nav::FirstOrderEciIns)
//
// Bad input (unreadable file, missing column, wrong field count, a field that is not a finite number,
// time not increasing, a time gap, a sample outside any IMU's range, a bad --init) throws InputError with
// "file:line: message".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "navgw/nav/types.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {

enum class InsMechanization : std::uint8_t { kPrecisionNed, kFirstOrderEci };

// "ned" / "eci-first-order"; nullopt for anything else.
[[nodiscard]] std::optional<InsMechanization> parse_mechanization(std::string_view name) noexcept;
[[nodiscard]] std::string_view mechanization_name(InsMechanization mechanization) noexcept;

// Parses the --init value; throws InputError naming the bad field.
[[nodiscard]] nav::NavState parse_ins_init(std::string_view text);

// Streams IMU.csv samples. The first call reads the header.
class ImuCsvReader {
 public:
  // `name` labels error messages ("IMU.csv:12: ..."); `t_start_s` is the --init time: the first sample
  // must come after it.
  ImuCsvReader(std::istream& in, std::string name, double t_start_s);
  // Returns false at the end of the input; throws InputError on bad input.
  [[nodiscard]] bool next(nav::ImuSample& out);
  [[nodiscard]] std::uint64_t line() const noexcept { return line_; }

 private:
  [[noreturn]] void fail(const std::string& message) const;
  void read_header();

  std::istream& in_;
  std::string name_;
  std::string text_;
  std::uint64_t line_ = 0;
  double t_prev_s_;
  bool have_header_ = false;
  bool have_sample_ = false;
  std::size_t field_count_ = 0;
  std::array<std::size_t, 7> column_of_{};  // field index of t, wx, wy, wz, fx, fy, fz
};

struct InsRunSummary {
  std::uint64_t samples = 0;
  nav::NavState final_state;
};

// Reads every sample, propagates the mechanization from `init` and writes NAV.csv rows to `nav_out`.
// Throws InputError on bad input (after the rows of the samples before it were written).
InsRunSummary run_offline_ins(std::istream& imu_csv, std::string_view imu_name, const nav::NavState& init,
                              InsMechanization mechanization, std::ostream& nav_out);

}  // namespace navgw::gw
