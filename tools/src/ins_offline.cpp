#include "navgw/tools/ins_offline.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <vector>

#include "navgw/nav/ins.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/nav/sample_interval.hpp"
#include "navgw/tools/input_error.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

constexpr std::array<std::string_view, 7> kImuColumns{"t", "wx", "wy", "wz", "fx", "fy", "fz"};
constexpr std::array<std::string_view, 10> kInitFields{"T",  "LAT_DEG", "LON_DEG",  "H_M",       "VN",
                                                       "VE", "VD",      "ROLL_DEG", "PITCH_DEG", "YAW_DEG"};

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  while (true) {
    const std::size_t comma = line.find(',');
    fields.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    line.remove_prefix(comma + 1);
  }
}

// A finite decimal number filling the whole field ('+' signs are accepted, as most CSV writers may emit).
std::optional<double> parse_number(std::string_view field) noexcept {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (field.empty() || ec != std::errc() || ptr != field.data() + field.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// Far beyond any IMU's range (57,000 deg/s, 1,000 g): a sample above is not a measurement.
constexpr double kMaxRateRadps = 1e3;
constexpr double kMaxSpecificForceMps2 = 1e4;

gw::TrajectoryPoint to_point(const nav::NavState& s) {
  const nav::Euler e = nav::euler_from_dcm(s.C_b_n);
  return {s.t_s,
          s.pos.lat_rad,
          s.pos.lon_rad,
          s.pos.h_m,
          s.v_eb_n_mps.x(),
          s.v_eb_n_mps.y(),
          s.v_eb_n_mps.z(),
          e.roll_rad,
          e.pitch_rad,
          e.yaw_rad};
}

template <nav::StrapdownMechanization M>
InsRunSummary run(ImuCsvReader& reader, std::string_view imu_name, const nav::NavState& init,
                  std::ostream& nav_out) {
  M ins(init);
  TrajectoryCsvWriter writer(nav_out);
  InsRunSummary summary;
  double t_prev_s = init.t_s;
  // The time rule of every navigator (nav/sample_interval.hpp): an unaided mechanization cannot bridge a
  // gap, so a step longer than the bound ends the run with an error rather than integrating it.
  nav::SampleInterval interval;
  (void)interval.next(init.t_s);
  nav::ImuSample sample;
  while (reader.next(sample)) {
    const double bound_s = interval.bound_s();
    if (interval.next(sample.t_s) == nav::IntervalKind::kGap) {
      throw InputError(
          fmt::format("{}:{}: a time gap of {} s after t = {} (longer than {} s, {} cycles of the "
                      "IMU's {} s): the unaided mechanization cannot bridge it",
                      imu_name, reader.line(), interval.dt_s(), t_prev_s, bound_s,
                      nav::SampleIntervalConfig{}.gap_cycles, interval.cycle_s()));
    }
    if (sample.omega_ib_b_radps.cwiseAbs().maxCoeff() > kMaxRateRadps ||
        sample.f_ib_b_mps2.cwiseAbs().maxCoeff() > kMaxSpecificForceMps2) {
      throw InputError(
          fmt::format("{}:{}: a rate above {} rad/s or a specific force above {} m/s^2 is outside "
                      "any IMU's range",
                      imu_name, reader.line(), kMaxRateRadps, kMaxSpecificForceMps2));
    }
    // The reader guarantees increasing times and finite values; rate x interval can still overflow.
    const nav::StepStatus status = ins.step(nav::to_increment(sample, t_prev_s));
    if (status != nav::StepStatus::kOk) {
      throw InputError(fmt::format("{}:{}: {}", imu_name, reader.line(), nav::describe(status)));
    }
    t_prev_s = sample.t_s;
    writer.write(to_point(ins.state()));
    ++summary.samples;
  }
  summary.final_state = ins.state();
  return summary;
}

}  // namespace

std::optional<InsMechanization> parse_mechanization(std::string_view name) noexcept {
  if (name == "ned") return InsMechanization::kPrecisionNed;
  if (name == "eci-first-order") return InsMechanization::kFirstOrderEci;
  return std::nullopt;
}

std::string_view mechanization_name(InsMechanization mechanization) noexcept {
  return mechanization == InsMechanization::kPrecisionNed ? "ned" : "eci-first-order";
}

nav::NavState parse_ins_init(std::string_view text) {
  const std::vector<std::string_view> fields = split_fields(text);
  if (fields.size() != kInitFields.size()) {
    throw InputError(
        fmt::format("--init: expected 10 comma-separated numbers "
                    "T,LAT_DEG,LON_DEG,H_M,VN,VE,VD,ROLL_DEG,PITCH_DEG,YAW_DEG, got {} field{}",
                    fields.size(), fields.size() == 1 ? "" : "s"));
  }
  std::array<double, 10> v{};
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::optional<double> value = parse_number(fields[i]);
    if (!value) {
      throw InputError(fmt::format("--init: field {} ({}): '{}' is not a finite number", i + 1,
                                   kInitFields[i], fields[i]));
    }
    v[i] = *value;
  }
  const auto check_range = [&](std::size_t i, double lo, double hi) {
    if (v[i] < lo || v[i] > hi) {
      throw InputError(
          fmt::format("--init: field {} ({}): {} is outside [{}, {}]", i + 1, kInitFields[i], v[i], lo, hi));
    }
  };
  check_range(1, -90.0, 90.0);
  check_range(2, -180.0, 180.0);
  check_range(7, -180.0, 180.0);
  check_range(8, -90.0, 90.0);
  nav::NavState s;
  s.t_s = v[0];
  s.pos = {v[1] * nav::kDegToRad, v[2] * nav::kDegToRad, v[3]};
  s.v_eb_n_mps = nav::Vec3(v[4], v[5], v[6]);
  s.C_b_n = nav::dcm_from_euler({v[7] * nav::kDegToRad, v[8] * nav::kDegToRad, v[9] * nav::kDegToRad});
  return s;
}

ImuCsvReader::ImuCsvReader(std::istream& in, std::string name, double t_start_s)
    : in_(in), name_(std::move(name)), t_prev_s_(t_start_s) {}

void ImuCsvReader::fail(const std::string& message) const {
  throw InputError(fmt::format("{}:{}: {}", name_, line_, message));
}

void ImuCsvReader::read_header() {
  while (std::getline(in_, text_)) {
    ++line_;
    if (trim(text_).empty()) continue;
    const std::vector<std::string_view> names = split_fields(text_);
    field_count_ = names.size();
    for (std::size_t c = 0; c < kImuColumns.size(); ++c) {
      std::size_t found = names.size();
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] != kImuColumns[c]) continue;
        if (found != names.size())
          fail(fmt::format("column '{}' appears twice in the header", kImuColumns[c]));
        found = i;
      }
      if (found == names.size()) {
        fail(fmt::format("header lacks column '{}' (expected t,wx,wy,wz,fx,fy,fz)", kImuColumns[c]));
      }
      column_of_[c] = found;
    }
    have_header_ = true;
    return;
  }
  fail("empty file: expected the header t,wx,wy,wz,fx,fy,fz");
}

bool ImuCsvReader::next(nav::ImuSample& out) {
  if (!have_header_) read_header();
  while (std::getline(in_, text_)) {
    ++line_;
    if (trim(text_).empty()) continue;
    const std::vector<std::string_view> fields = split_fields(text_);
    if (fields.size() != field_count_) {
      fail(fmt::format("expected {} fields as in the header, got {}", field_count_, fields.size()));
    }
    std::array<double, 7> v{};
    for (std::size_t c = 0; c < kImuColumns.size(); ++c) {
      const std::string_view field = fields[column_of_[c]];
      const std::optional<double> value = parse_number(field);
      if (!value) {
        fail(fmt::format("field {} ({}): '{}' is not a finite number", column_of_[c] + 1, kImuColumns[c],
                         field));
      }
      v[c] = *value;
    }
    if (!(v[0] > t_prev_s_)) {
      fail(fmt::format("time {} is not after the {} ({})", v[0],
                       have_sample_ ? "previous sample's" : "--init time", t_prev_s_));
    }
    t_prev_s_ = v[0];
    have_sample_ = true;
    out = {v[0], nav::Vec3(v[1], v[2], v[3]), nav::Vec3(v[4], v[5], v[6])};
    return true;
  }
  if (in_.bad()) fail("read error");
  return false;
}

InsRunSummary run_offline_ins(std::istream& imu_csv, std::string_view imu_name, const nav::NavState& init,
                              InsMechanization mechanization, std::ostream& nav_out) {
  ImuCsvReader reader(imu_csv, std::string(imu_name), init.t_s);
  return mechanization == InsMechanization::kPrecisionNed
             ? run<nav::PrecisionNedIns>(reader, imu_name, init, nav_out)
             : run<nav::FirstOrderEciIns>(reader, imu_name, init, nav_out);
}

}  // namespace navgw::gw
