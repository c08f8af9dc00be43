#include "navgw/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

namespace {

constexpr double kStandstillSpeed_mps = 0.05;  // profiles: below this the vehicle counts as at rest
constexpr double kProfileTimeTolerance_s = 1e-6;

bool is_front(WheelPosition w) noexcept {
  return w == WheelPosition::kFrontLeft || w == WheelPosition::kFrontRight;
}

Gear gear_for_speed(double speed_mps, Gear current) noexcept {
  if (speed_mps > 0.0) return Gear::kDrive;
  if (speed_mps < 0.0) return Gear::kReverse;
  return current;
}

// Road z axis (the normal, down) in NED for heading psi and pitch theta: the third row of C_n_r with zero
// roll (Groves eq. 2.22), so that (C_n_r x)_z = normal . x.
Vec3 road_normal_n(double cos_pitch, double sin_pitch, double cos_heading, double sin_heading) noexcept {
  return {sin_pitch * cos_heading, sin_pitch * sin_heading, cos_pitch};
}

// Earth-relative yaw rate about the road normal: v kappa (w.r.t. the local NED frame) plus the NED frame's
// own rotation w.r.t. the Earth (transport rate) resolved about the normal.
double earth_yaw_rate_radps(double speed_mps, double curvature_pm, const Vec3& normal_n, const Geodetic& pos,
                            const Vec3& v_eb_n_mps) noexcept {
  return speed_mps * curvature_pm + normal_n.dot(omega_en_n(pos, v_eb_n_mps));
}

bool finite(double x) noexcept {
  return std::isfinite(x);
}

// Compiles segments into phases; the cursor is the state at the end of the phases so far.
class PhaseCompiler {
 public:
  explicit PhaseCompiler(const TrajectorySpec& spec)
      : spec_(spec),
        t_s_(spec.start.t_s),
        speed_mps_(spec.start.speed_mps),
        grade_(spec.start.grade),
        heading_rad_(spec.start.heading_rad),
        gear_(gear_for_speed(spec.start.speed_mps, spec.start.gear)) {}

  std::optional<TrajectoryError> compile(std::vector<TrajectoryPhase>& phases, double& path_length_m) {
    phases_ = &phases;
    if (auto e = check_start()) return e;
    for (segment_ = 0; segment_ < spec_.segments.size(); ++segment_) {
      if (auto e = std::visit([this](const auto& s) { return add(s); }, spec_.segments[segment_])) return e;
    }
    path_length_m = path_length_m_;
    return std::nullopt;
  }
  [[nodiscard]] double end_time_s() const noexcept { return t_s_; }

 private:
  std::optional<TrajectoryError> fail(std::string message) const {
    return TrajectoryError{segment_, std::move(message)};
  }

  std::optional<TrajectoryError> check_start() const {
    const TrajectoryStart& s = spec_.start;
    const VehicleGeometry& g = spec_.vehicle.geometry;
    if (!finite(s.t_s) || !finite(s.heading_rad) || !finite(s.speed_mps) || !finite(s.grade) ||
        !finite(s.pos.lon_rad) || !finite(s.pos.h_m) || !finite(s.pos.lat_rad)) {
      return fail("start: every value must be finite");
    }
    if (std::abs(s.pos.lat_rad) > 89.0 * kDegToRad) return fail("start: latitude must be within +-89 deg");
    if (std::abs(s.grade) > 1.0) return fail("start: |grade| must not exceed 1 (45 deg)");
    if (!(g.wheelbase_m > 0.0) || !(g.track_front_m > 0.0) || !(g.track_rear_m > 0.0) ||
        !finite(g.wheelbase_m + g.track_front_m + g.track_rear_m)) {
      return fail("vehicle: wheelbase and track widths must be positive");
    }
    if (!finite(spec_.vehicle.roll_per_lateral_accel_rad_per_mps2))
      return fail("vehicle: roll gradient not finite");
    return std::nullopt;
  }

  // Appends a phase of `duration_s` and moves the cursor to its end.
  void push(double duration_s, double accel_mps2, double curvature0_pm, double curvature_rate_pmps,
            double grade_rate_ps, Gear gear) {
    TrajectoryPhase p;
    p.t0_s = t_s_;
    p.duration_s = duration_s;
    p.speed0_mps = speed_mps_;
    p.accel_mps2 = accel_mps2;
    p.curvature0_pm = curvature0_pm;
    p.curvature_rate_pmps = curvature_rate_pmps;
    p.grade0 = grade_;
    p.grade_rate_ps = grade_rate_ps;
    p.heading0_rad = heading_rad_;
    p.gear = gear;
    p.segment = segment_;
    phases_->push_back(p);
    const double T = duration_s;
    path_length_m_ += std::abs(speed_mps_ * T + 0.5 * accel_mps2 * T * T);
    heading_rad_ += speed_mps_ * std::sqrt(1.0 + grade_ * grade_) *
                    (curvature0_pm * T + 0.5 * curvature_rate_pmps * T * T);
    speed_mps_ += accel_mps2 * T;
    grade_ += grade_rate_ps * T;
    t_s_ += T;
    gear_ = gear;
  }

  std::optional<TrajectoryError> add(const StraightSegment& s) {
    if (!finite(s.distance_m) || !finite(s.duration_s) || s.distance_m < 0.0 || s.duration_s < 0.0 ||
        (s.distance_m > 0.0) == (s.duration_s > 0.0)) {
      return fail("straight: give exactly one of distance_m and duration_s, positive");
    }
    if (s.distance_m > 0.0 && speed_mps_ == 0.0) return fail("straight: a distance needs a non-zero speed");
    const double T = s.duration_s > 0.0 ? s.duration_s : s.distance_m / std::abs(speed_mps_);
    push(T, 0.0, 0.0, 0.0, 0.0, gear_);
    return std::nullopt;
  }

  std::optional<TrajectoryError> add(const SpeedSegment& s) {
    if (!finite(s.target_speed_mps) || !(s.accel_mps2 > 0.0) || !finite(s.accel_mps2)) {
      return fail("speed: target_speed_mps must be finite and accel_mps2 positive");
    }
    if (s.target_speed_mps == speed_mps_) return fail("speed: already at the target speed");
    if (speed_mps_ * s.target_speed_mps < 0.0) {
      // Through a standstill: brake to zero in the current gear, then pull away in the other.
      const double a = speed_mps_ > 0.0 ? -s.accel_mps2 : s.accel_mps2;
      push(std::abs(speed_mps_) / s.accel_mps2, a, 0.0, 0.0, 0.0, gear_);
      speed_mps_ = 0.0;  // exact, whatever the rounding of the phase above
    }
    const double dv = s.target_speed_mps - speed_mps_;
    const Gear gear = speed_mps_ == 0.0 ? gear_for_speed(s.target_speed_mps, gear_) : gear_;
    push(std::abs(dv) / s.accel_mps2, std::copysign(s.accel_mps2, dv), 0.0, 0.0, 0.0, gear);
    speed_mps_ = s.target_speed_mps;
    return std::nullopt;
  }

  std::optional<TrajectoryError> add(const TurnSegment& s) {
    const VehicleGeometry& g = spec_.vehicle.geometry;
    if (speed_mps_ == 0.0) return fail("turn: needs a non-zero speed (add a speed segment before it)");
    if (!finite(s.radius_m) || s.radius_m <= 0.5 * std::max(g.track_front_m, g.track_rear_m)) {
      return fail("turn: radius_m must exceed half the track width");
    }
    if (!finite(s.angle_rad) || !(s.angle_rad > 0.0)) return fail("turn: angle must be positive");
    if (!finite(s.transition_s) || s.transition_s < 0.0) return fail("turn: transition_s must be >= 0");
    const double kappa = (s.direction == TurnDirection::kRight ? 1.0 : -1.0) / s.radius_m;
    const double heading_rate_radps = std::abs(speed_mps_) * std::sqrt(1.0 + grade_ * grade_) / s.radius_m;
    const double hold_s = s.angle_rad / heading_rate_radps - s.transition_s;
    if (hold_s < -1e-9) {
      return fail("turn: the transitions alone turn more than the angle (shorten transition_s)");
    }
    const double heading_end = heading_rad_ + std::copysign(s.angle_rad, speed_mps_ * kappa);
    if (s.transition_s > 0.0) push(s.transition_s, 0.0, 0.0, kappa / s.transition_s, 0.0, gear_);
    if (hold_s > 0.0) push(hold_s, 0.0, kappa, 0.0, 0.0, gear_);
    if (s.transition_s > 0.0) push(s.transition_s, 0.0, kappa, -kappa / s.transition_s, 0.0, gear_);
    heading_rad_ = heading_end;  // exact, whatever the rounding of the phases above
    return std::nullopt;
  }

  std::optional<TrajectoryError> add(const StopSegment& s) {
    if (speed_mps_ != 0.0) return fail("stop: the vehicle is moving (add a speed segment to 0 before it)");
    if (!finite(s.duration_s) || !(s.duration_s > 0.0)) return fail("stop: duration_s must be positive");
    push(s.duration_s, 0.0, 0.0, 0.0, 0.0, s.park ? Gear::kPark : gear_);
    return std::nullopt;
  }

  std::optional<TrajectoryError> add(const GradeSegment& s) {
    if (speed_mps_ == 0.0) return fail("grade: needs a non-zero speed");
    if (!finite(s.target_grade) || std::abs(s.target_grade) > 1.0) {
      return fail("grade: |target_grade| must not exceed 1 (45 deg)");
    }
    if (!finite(s.distance_m) || !(s.distance_m > 0.0)) return fail("grade: distance_m must be positive");
    const double T = s.distance_m / std::abs(speed_mps_);
    const double target = s.target_grade;
    push(T, 0.0, 0.0, 0.0, (target - grade_) / T, gear_);
    grade_ = target;
    return std::nullopt;
  }

  const TrajectorySpec& spec_;
  std::vector<TrajectoryPhase>* phases_ = nullptr;
  std::size_t segment_ = 0;
  double t_s_;
  double speed_mps_;
  double grade_;
  double heading_rad_;
  Gear gear_;
  double path_length_m_ = 0.0;
};

}  // namespace

std::array<double, kWheelCount> wheel_rolling_speeds(const VehicleGeometry& geometry, double speed_mps,
                                                     double yaw_rate_radps) noexcept {
  std::array<double, kWheelCount> s{};
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const auto w = static_cast<WheelPosition>(i);
    const WheelLeverArm l = wheel_lever_arm(geometry, w);
    const double longitudinal = speed_mps - yaw_rate_radps * l.y_m;
    s[i] = is_front(w) ? std::copysign(std::hypot(longitudinal, yaw_rate_radps * l.x_m), longitudinal)
                       : longitudinal;
  }
  return s;
}

void append_hill(std::vector<Segment>& segments, double grade, double length_m, double transition_m) {
  const double flat_m = 0.5 * (length_m - 4.0 * transition_m);
  segments.emplace_back(GradeSegment{grade, transition_m});
  segments.emplace_back(StraightSegment{flat_m, 0.0});
  segments.emplace_back(GradeSegment{-grade, 2.0 * transition_m});
  segments.emplace_back(StraightSegment{flat_m, 0.0});
  segments.emplace_back(GradeSegment{0.0, transition_m});
}

// ---- SegmentTrajectory --------------------------------------------------------------------------------

TrajectoryBuildResult SegmentTrajectory::build(const TrajectorySpec& spec) {
  TrajectoryBuildResult result;
  SegmentTrajectory trajectory(spec);
  PhaseCompiler compiler(trajectory.spec_);
  if (auto error = compiler.compile(trajectory.phases_, trajectory.path_length_m_)) {
    result.error = std::move(error);
    return result;
  }
  if (trajectory.phases_.empty()) {
    result.error = TrajectoryError{0, "the trajectory has no segments"};
    return result;
  }
  trajectory.end_time_s_ = compiler.end_time_s();
  result.trajectory = std::move(trajectory);
  return result;
}

std::size_t SegmentTrajectory::phase_index(double t_s) const noexcept {
  // First phase whose end lies beyond t_s; the last phase for t_s at or after the end.
  const auto it =
      std::upper_bound(phases_.begin(), phases_.end(), t_s,
                       [](double t, const TrajectoryPhase& p) { return t < p.t0_s + p.duration_s; });
  return it == phases_.end() ? phases_.size() - 1 : static_cast<std::size_t>(it - phases_.begin());
}

VehicleMotion SegmentTrajectory::motion(std::size_t phase, double t_s) const noexcept {
  const TrajectoryPhase& p = phases_[phase];
  const double tau = std::clamp(t_s - p.t0_s, 0.0, p.duration_s);
  VehicleMotion m;
  m.speed_mps = p.speed0_mps + p.accel_mps2 * tau;
  m.accel_mps2 = p.accel_mps2;
  m.curvature_pm = p.curvature0_pm + p.curvature_rate_pmps * tau;
  m.curvature_rate_pmps = p.curvature_rate_pmps;
  const double grade = p.grade0 + p.grade_rate_ps * tau;
  m.pitch_rad = std::atan(grade);
  // dpsi/dt = v kappa sqrt(1 + G^2); curvature varies only in phases of constant speed and grade.
  m.heading_rad = p.heading0_rad + p.speed0_mps * std::sqrt(1.0 + p.grade0 * p.grade0) *
                                       (p.curvature0_pm * tau + 0.5 * p.curvature_rate_pmps * tau * tau);
  m.roll_rad =
      -spec_.vehicle.roll_per_lateral_accel_rad_per_mps2 * m.speed_mps * m.speed_mps * m.curvature_pm;
  m.gear = p.gear;
  m.segment = p.segment;
  return m;
}

// ---- TrajectorySampler --------------------------------------------------------------------------------

TrajectorySampler::TrajectorySampler(const SegmentTrajectory& trajectory, double max_step_s) noexcept
    : trajectory_(&trajectory),
      max_step_s_(max_step_s > 0.0 ? max_step_s : 0.01),
      t_s_(trajectory.start_time_s()) {
  y_.setZero();
}

Geodetic TrajectorySampler::position(const State& y) const noexcept {
  const Geodetic& p0 = trajectory_->spec().start.pos;
  return {p0.lat_rad + y(0), p0.lon_rad + y(1), p0.h_m + y(2)};
}

TrajectorySampler::State TrajectorySampler::derivative(std::size_t phase, double t_s,
                                                       const State& y) const noexcept {
  const VehicleMotion m = trajectory_->motion(phase, t_s);
  const double cos_pitch = std::cos(m.pitch_rad);
  const double sin_pitch = std::sin(m.pitch_rad);
  const double cos_heading = std::cos(m.heading_rad);
  const double sin_heading = std::sin(m.heading_rad);
  const Vec3 v_n = m.speed_mps * Vec3(cos_pitch * cos_heading, cos_pitch * sin_heading, -sin_pitch);
  const Geodetic pos = position(y);
  const double yaw_rate = earth_yaw_rate_radps(
      m.speed_mps, m.curvature_pm, road_normal_n(cos_pitch, sin_pitch, cos_heading, sin_heading), pos, v_n);
  const std::array<double, kWheelCount> s =
      wheel_rolling_speeds(trajectory_->spec().vehicle.geometry, m.speed_mps, yaw_rate);
  State d;
  d.head<3>() = geodetic_rate(pos, v_n);
  d.tail<4>() = Eigen::Vector4d(s[0], s[1], s[2], s[3]);
  return d;
}

void TrajectorySampler::advance(double t_s) noexcept {
  const std::vector<TrajectoryPhase>& phases = trajectory_->phases();
  while (t_s_ < t_s) {
    const TrajectoryPhase& p = phases[phase_];
    const double phase_end = p.t0_s + p.duration_s;
    if (t_s_ >= phase_end && phase_ + 1 < phases.size()) {
      ++phase_;
      continue;
    }
    const double target = phase_ + 1 < phases.size() ? std::min(t_s, phase_end) : t_s;
    const double span = target - t_s_;
    const double steps = std::ceil(span / max_step_s_ - 1e-9);
    const int n = std::max(1, static_cast<int>(steps));
    const double h = span / n;
    for (int k = 0; k < n; ++k) {
      const double t0 = t_s_ + k * h;
      const State k1 = derivative(phase_, t0, y_);
      const State k2 = derivative(phase_, t0 + 0.5 * h, y_ + 0.5 * h * k1);
      const State k3 = derivative(phase_, t0 + 0.5 * h, y_ + 0.5 * h * k2);
      const State k4 = derivative(phase_, t0 + h, y_ + h * k3);
      y_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    t_s_ = target;
  }
}

bool TrajectorySampler::sample(double t_s, VehicleTruth& out) noexcept {
  if (!(t_s >= t_s_ - 1e-12)) return false;
  const double t = std::clamp(t_s, t_s_, trajectory_->end_time_s());
  advance(t);
  // The phase that holds t (the later one at a boundary), searched forward from the integration's.
  std::size_t phase = phase_;
  const std::vector<TrajectoryPhase>& phases = trajectory_->phases();
  while (phase + 1 < phases.size() && t >= phases[phase].t0_s + phases[phase].duration_s)
    ++phase;
  const VehicleMotion m = trajectory_->motion(phase, t);
  const VehicleGeometry& g = trajectory_->spec().vehicle.geometry;

  out.nav.t_s = t;
  out.nav.pos = position(y_);
  const double cos_pitch = std::cos(m.pitch_rad);
  const double sin_pitch = std::sin(m.pitch_rad);
  const double cos_heading = std::cos(m.heading_rad);
  const double sin_heading = std::sin(m.heading_rad);
  out.nav.v_eb_n_mps = m.speed_mps * Vec3(cos_pitch * cos_heading, cos_pitch * sin_heading, -sin_pitch);
  out.nav.C_b_n = dcm_from_euler({m.roll_rad, m.pitch_rad, m.heading_rad});
  out.speed_mps = m.speed_mps;
  out.accel_mps2 = m.accel_mps2;
  out.yaw_rate_radps = earth_yaw_rate_radps(m.speed_mps, m.curvature_pm,
                                            road_normal_n(cos_pitch, sin_pitch, cos_heading, sin_heading),
                                            out.nav.pos, out.nav.v_eb_n_mps);
  out.curvature_pm = m.speed_mps != 0.0 ? out.yaw_rate_radps / m.speed_mps : m.curvature_pm;
  const double L_kappa = g.wheelbase_m * out.curvature_pm;
  out.steering_angle_rad = std::atan(L_kappa);
  out.steering_rate_radps = g.wheelbase_m * m.curvature_rate_pmps / (1.0 + L_kappa * L_kappa);
  out.wheel_speed_mps = wheel_rolling_speeds(g, m.speed_mps, out.yaw_rate_radps);
  for (std::size_t i = 0; i < kWheelCount; ++i)
    out.wheel_distance_m[i] = y_(3 + static_cast<Eigen::Index>(i));
  out.gear = m.gear;
  return true;
}

// ---- Profiles -----------------------------------------------------------------------------------------

NavState nav_state_from_groves(const GrovesRow& row) noexcept {
  NavState s;
  s.t_s = row.t_s;
  s.pos = {row.lat_deg * kDegToRad, row.lon_deg * kDegToRad, row.h_m};
  s.v_eb_n_mps = Vec3(row.v_north_mps, row.v_east_mps, row.v_down_mps);
  s.C_b_n = dcm_from_euler({row.roll_deg * kDegToRad, row.pitch_deg * kDegToRad, row.yaw_deg * kDegToRad});
  return s;
}

GrovesRow groves_from_nav_state(const NavState& state) noexcept {
  const Euler e = euler_from_dcm(state.C_b_n);
  return {state.t_s,
          state.pos.lat_rad * kRadToDeg,
          state.pos.lon_rad * kRadToDeg,
          state.pos.h_m,
          state.v_eb_n_mps.x(),
          state.v_eb_n_mps.y(),
          state.v_eb_n_mps.z(),
          e.roll_rad * kRadToDeg,
          e.pitch_rad * kRadToDeg,
          e.yaw_rad * kRadToDeg};
}

ProfileBuildResult ProfileTrajectory::build(std::span<const GrovesRow> rows, const VehicleModel& vehicle) {
  ProfileBuildResult result;
  const auto fail = [&](std::size_t row, std::string message) {
    result.error = ProfileError{row, std::move(message)};
    return std::move(result);
  };
  if (rows.size() < 2) return fail(0, "a profile needs at least two rows");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const GrovesRow& r = rows[i];
    const std::array<double, 10> v{r.t_s,        r.lat_deg,    r.lon_deg,  r.h_m,       r.v_north_mps,
                                   r.v_east_mps, r.v_down_mps, r.roll_deg, r.pitch_deg, r.yaw_deg};
    if (!std::all_of(v.begin(), v.end(), finite)) return fail(i, "not a finite number");
    if (std::abs(r.lat_deg) > 90.0) return fail(i, "latitude beyond +-90 deg");
    if (i > 0 && !(r.t_s > rows[i - 1].t_s)) return fail(i, "time does not increase");
  }
  ProfileTrajectory p;
  p.samples_.resize(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    p.samples_[i].nav = nav_state_from_groves(rows[i]);

  const std::size_t n = rows.size();
  const VehicleGeometry& g = vehicle.geometry;
  const auto central = [n](std::size_t i) {
    return std::pair{i == 0 ? std::size_t{0} : i - 1, i + 1 == n ? i : i + 1};
  };
  std::vector<Euler> euler(n);
  for (std::size_t i = 0; i < n; ++i) {
    VehicleTruth& s = p.samples_[i];
    euler[i] = euler_from_dcm(s.nav.C_b_n);
    s.speed_mps = (s.nav.C_b_n.transpose() * s.nav.v_eb_n_mps).x();
  }
  Gear gear = Gear::kPark;
  for (std::size_t i = 0; i < n; ++i) {
    VehicleTruth& s = p.samples_[i];
    const auto [a, b] = central(i);
    const double dt = p.samples_[b].nav.t_s - p.samples_[a].nav.t_s;
    const double heading_rate = wrap_pi(euler[b].yaw_rad - euler[a].yaw_rad) / dt;
    const double cos_pitch = std::cos(euler[i].pitch_rad);
    const Vec3 normal = road_normal_n(cos_pitch, std::sin(euler[i].pitch_rad), std::cos(euler[i].yaw_rad),
                                      std::sin(euler[i].yaw_rad));
    s.yaw_rate_radps = heading_rate * cos_pitch + normal.dot(omega_en_n(s.nav.pos, s.nav.v_eb_n_mps));
    const bool moving = std::abs(s.speed_mps) >= kStandstillSpeed_mps;
    s.curvature_pm = moving ? s.yaw_rate_radps / s.speed_mps : 0.0;
    s.steering_angle_rad = std::atan(g.wheelbase_m * s.curvature_pm);
    s.accel_mps2 = (p.samples_[b].speed_mps - p.samples_[a].speed_mps) / dt;
    s.wheel_speed_mps = wheel_rolling_speeds(g, s.speed_mps, s.speed_mps * s.curvature_pm);
    if (moving) gear = gear_for_speed(s.speed_mps, gear);
    s.gear = gear;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto [a, b] = central(i);
    p.samples_[i].steering_rate_radps =
        (p.samples_[b].steering_angle_rad - p.samples_[a].steering_angle_rad) /
        (p.samples_[b].nav.t_s - p.samples_[a].nav.t_s);
    if (i == 0) continue;
    const VehicleTruth& prev = p.samples_[i - 1];
    const double dt = p.samples_[i].nav.t_s - prev.nav.t_s;
    for (std::size_t w = 0; w < kWheelCount; ++w) {
      p.samples_[i].wheel_distance_m[w] =
          prev.wheel_distance_m[w] + 0.5 * dt * (prev.wheel_speed_mps[w] + p.samples_[i].wheel_speed_mps[w]);
    }
  }
  result.trajectory = std::move(p);
  return result;
}

bool ProfileTrajectory::sample(double t_s, VehicleTruth& out) noexcept {
  const double t = std::clamp(t_s, start_time_s(), end_time_s());
  if (t < samples_[cursor_].nav.t_s - kProfileTimeTolerance_s) return false;
  while (cursor_ + 1 < samples_.size() && samples_[cursor_].nav.t_s < t - kProfileTimeTolerance_s)
    ++cursor_;
  if (std::abs(samples_[cursor_].nav.t_s - t) > kProfileTimeTolerance_s) return false;
  out = samples_[cursor_];
  return true;
}

}  // namespace navgw::nav
