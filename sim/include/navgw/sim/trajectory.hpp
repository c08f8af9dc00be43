#pragma once
// Scenario trajectories of a land vehicle, turned into exact truth for the simulator.
//
// A trajectory is either
//  - built from segments (straight, speed change, constant-radius turn with optional clothoid
//    transitions, stop, grade change) starting at a geodetic position and heading: SegmentTrajectory,
//    sampled at any time by a TrajectorySampler; or
//  - a tabulated motion profile in Groves' CSV layout (the caller reads the file, this library has no
//    I/O): ProfileTrajectory.
// Both produce VehicleTruth: the navigation state of the vehicle reference point plus the wheel
// kinematics an ESC and a steering sensor see. The ideal IMU follows from consecutive navigation states
// through kinematics.hpp (the inverse of the navigation equations), which the sensor models of
// sensor_sim.hpp do.
//
// Model (segment trajectories). The reference point is the rear-axle centre (odometry.hpp) and carries the
// IMU; the vehicle never slips sideways, so its velocity is speed * body x. The road has a heading psi
// (clockwise from north, w.r.t. the local NED frame) and a grade G = tan(theta) (rise over run, theta the
// pitch); it has no bank. The body pitches with the road and, optionally, rolls outward in turns on its
// suspension by roll = -k a_lat (a_lat = v^2 kappa the centripetal acceleration, positive to the right;
// k in rad per m/s^2, ~4 deg/g for a passenger car): the roll turns the body about its x axis, so it leaves
// the velocity direction unchanged. The path curvature kappa (1/m, road plane, positive when steering
// right) gives the road's yaw rate v kappa about its normal; with Groves eq. 2.56 at zero roll,
// dpsi/dt = v kappa / cos(theta). Within a phase at most one of speed, curvature and grade varies, and
// linearly in time, so speed, heading, pitch and roll are closed-form; the position (Groves eq. 2.111)
// and the wheel distances are integrated with fourth-order Runge-Kutta steps that never cross a phase
// boundary, i.e. over smooth functions (position error ~ nm). Reversing (negative speed) with the wheels
// steered right turns the heading left, as in a car.
//
// Wheel kinematics (rigid body, no side slip, Ackermann steering; odometry.hpp's relation): with the yaw
// rate omega about the road normal w.r.t. the Earth and a wheel at lever arm (x_i, y_i) from the
// reference point, its contact point moves at (v - omega y_i, omega x_i) in the road plane, so the
// rolling speed is s_i = v - omega y_i for a rear wheel and sgn(v - omega y_i) |(v - omega y_i, omega x_i)|
// for a steered front wheel; the bicycle road-wheel angle is atan(L kappa).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "navgw/nav/odometry.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

// The exact state of the vehicle at one instant.
struct VehicleTruth {
  NavState nav;             // reference point (rear-axle centre, IMU location): position, velocity, C_b_n
  double speed_mps = 0.0;   // along body x; negative when reversing
  double accel_mps2 = 0.0;  // d(speed_mps)/dt
  // Rotation rate of the vehicle about the road normal (z down) w.r.t. the Earth: v kappa plus the
  // transport-rate component (~1e-6 rad/s: a constant heading w.r.t. north is not a geodesic), the rate
  // wheel-speed differences measure.
  double yaw_rate_radps = 0.0;
  // Earth-relative path curvature yaw_rate / speed (the segment's curvature at standstill), positive
  // steering right (1/m).
  double curvature_pm = 0.0;
  double steering_angle_rad = 0.0;   // bicycle-model road-wheel angle atan(L curvature), positive right
  double steering_rate_radps = 0.0;  // its time derivative
  std::array<double, kWheelCount> wheel_speed_mps{};   // signed rolling speed of each contact point
  std::array<double, kWheelCount> wheel_distance_m{};  // signed distance each wheel rolled since the start
  Gear gear = Gear::kPark;
};

// Rolling speeds of the four contact points (order of WheelPosition) at reference speed v and yaw rate
// omega (see the file comment).
[[nodiscard]] std::array<double, kWheelCount> wheel_rolling_speeds(const VehicleGeometry& geometry,
                                                                   double speed_mps,
                                                                   double yaw_rate_radps) noexcept;

// ---- Segments -----------------------------------------------------------------------------------------

enum class TurnDirection : std::uint8_t { kLeft, kRight };

// Constant speed for a distance or a duration: exactly one of the two is positive. By distance needs a
// non-zero speed; by duration at zero speed it is a standstill that keeps the gear.
struct StraightSegment {
  double distance_m = 0.0;
  double duration_s = 0.0;
};

// Constant acceleration of magnitude accel_mps2 (> 0) from the current speed to target_speed_mps
// (negative: reverse). A change through zero stops for an instant, where the gear changes (D <-> R).
struct SpeedSegment {
  double target_speed_mps = 0.0;
  double accel_mps2 = 1.0;
};

// A turn of radius radius_m (road plane, > half the track) at the current non-zero speed, steering in
// `direction`, through a heading change of angle_rad (> 0). With transition_s > 0 the curvature ramps
// linearly (a clothoid) over transition_s at the entry and at the exit, so the lateral acceleration, the
// steering and the roll are continuous; the ramps count towards angle_rad, which must be at least
// v transition_s / (R cos(theta)).
struct TurnSegment {
  TurnDirection direction = TurnDirection::kRight;
  double radius_m = 50.0;
  double angle_rad = 0.0;
  double transition_s = 0.0;
};

// Standstill for duration_s (> 0); park selects gear P for its duration.
struct StopSegment {
  double duration_s = 0.0;
  bool park = false;
};

// A vertical curve: the grade (tan pitch) changes linearly with distance from its current value to
// target_grade over distance_m (> 0), on a straight road at the current non-zero speed.
struct GradeSegment {
  double target_grade = 0.0;
  double distance_m = 0.0;
};

using Segment = std::variant<StraightSegment, SpeedSegment, TurnSegment, StopSegment, GradeSegment>;

// A hill on a level road: grade 0 -> grade over transition_m, constant, then -> -grade over 2 transition_m
// (the crest), constant, and back to 0 over transition_m; total length length_m, net height change zero,
// peak height ~ grade (length_m / 2 - transition_m). Appends five segments; the caller's road must be
// level at the start. Precondition: length_m > 4 transition_m > 0.
void append_hill(std::vector<Segment>& segments, double grade, double length_m, double transition_m);

struct TrajectoryStart {
  double t_s = 0.0;
  Geodetic pos;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  double grade = 0.0;
  Gear gear = Gear::kPark;  // at rest; a start in motion takes D or R from the sign of the speed
};

struct VehicleModel {
  VehicleGeometry geometry;
  // Body roll per lateral acceleration (rad per m/s^2), outward in turns; 0 keeps the body level.
  double roll_per_lateral_accel_rad_per_mps2 = 0.0;
};

struct TrajectorySpec {
  TrajectoryStart start;
  VehicleModel vehicle;
  std::vector<Segment> segments;
};

// One piece of a compiled trajectory: speed, curvature and grade are linear in the phase time tau, and at
// most one of them varies.
struct TrajectoryPhase {
  double t0_s = 0.0;
  double duration_s = 0.0;
  double speed0_mps = 0.0;
  double accel_mps2 = 0.0;
  double curvature0_pm = 0.0;
  double curvature_rate_pmps = 0.0;
  double grade0 = 0.0;
  double grade_rate_ps = 0.0;
  double heading0_rad = 0.0;
  Gear gear = Gear::kPark;
  std::size_t segment = 0;  // index in TrajectorySpec::segments
};

// Closed-form motion at an instant (everything but the position and the wheel distances).
struct VehicleMotion {
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double curvature_pm = 0.0;
  double curvature_rate_pmps = 0.0;
  double heading_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
  Gear gear = Gear::kPark;
  std::size_t segment = 0;
};

struct TrajectoryError {
  std::size_t segment = 0;  // index of the offending segment (0 for a bad start)
  std::string message;
};

struct TrajectoryBuildResult;

class SegmentTrajectory {
 public:
  // Validates the spec and compiles it into phases; the first violation is returned as an error that
  // names the segment. Load time only (allocates).
  [[nodiscard]] static TrajectoryBuildResult build(const TrajectorySpec& spec);

  [[nodiscard]] const TrajectorySpec& spec() const noexcept { return spec_; }
  [[nodiscard]] const std::vector<TrajectoryPhase>& phases() const noexcept { return phases_; }
  [[nodiscard]] double start_time_s() const noexcept { return spec_.start.t_s; }
  [[nodiscard]] double end_time_s() const noexcept { return end_time_s_; }
  // Distance travelled by the reference point (sum of |speed| dt), closed form.
  [[nodiscard]] double path_length_m() const noexcept { return path_length_m_; }

  // The phase that holds t_s: the one with t0 <= t_s < t0 + duration (the last one from its start on);
  // t_s is clamped into [start_time_s(), end_time_s()].
  [[nodiscard]] std::size_t phase_index(double t_s) const noexcept;
  // Motion of phase `phase` at t_s (which may lie at either end of the phase).
  [[nodiscard]] VehicleMotion motion(std::size_t phase, double t_s) const noexcept;
  [[nodiscard]] VehicleMotion motion(double t_s) const noexcept { return motion(phase_index(t_s), t_s); }

 private:
  explicit SegmentTrajectory(TrajectorySpec spec) : spec_(std::move(spec)) {}

  TrajectorySpec spec_;
  std::vector<TrajectoryPhase> phases_;
  double end_time_s_ = 0.0;
  double path_length_m_ = 0.0;
};

struct TrajectoryBuildResult {
  std::optional<SegmentTrajectory> trajectory;
  std::optional<TrajectoryError> error;
  [[nodiscard]] bool ok() const noexcept { return trajectory.has_value(); }
};

// Where the simulator takes its truth from. Calls to sample() must come in non-decreasing time.
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  [[nodiscard]] virtual double start_time_s() const noexcept = 0;
  [[nodiscard]] virtual double end_time_s() const noexcept = 0;
  // The truth at t_s (clamped into [start, end]). False, `out` unchanged, if the source has no state at
  // t_s (a tabulated profile between its rows) or t_s lies before the previous call's time.
  [[nodiscard]] virtual bool sample(double t_s, VehicleTruth& out) noexcept = 0;
};

// Integrates a SegmentTrajectory forward in time (see the file comment). The trajectory must outlive the
// sampler. Allocation-free.
class TrajectorySampler final : public TruthSource {
 public:
  // max_step_s bounds the Runge-Kutta step (phase boundaries always end a step).
  explicit TrajectorySampler(const SegmentTrajectory& trajectory, double max_step_s = 0.01) noexcept;

  [[nodiscard]] double start_time_s() const noexcept override { return trajectory_->start_time_s(); }
  [[nodiscard]] double end_time_s() const noexcept override { return trajectory_->end_time_s(); }
  [[nodiscard]] bool sample(double t_s, VehicleTruth& out) noexcept override;

 private:
  // Integrated state: latitude, longitude (rad) and height (m) relative to the start (small numbers, so
  // that rounding does not accumulate), the four wheel distances (m).
  using State = Eigen::Matrix<double, 7, 1>;
  [[nodiscard]] Geodetic position(const State& y) const noexcept;
  [[nodiscard]] State derivative(std::size_t phase, double t_s, const State& y) const noexcept;
  void advance(double t_s) noexcept;

  const SegmentTrajectory* trajectory_;
  double max_step_s_;
  double t_s_;
  std::size_t phase_ = 0;
  State y_;
};

// ---- Tabulated profiles -------------------------------------------------------------------------------

// One row of a Groves motion profile / truth CSV: t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg.
struct GrovesRow {
  double t_s = 0.0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double h_m = 0.0;
  double v_north_mps = 0.0;
  double v_east_mps = 0.0;
  double v_down_mps = 0.0;
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
};

[[nodiscard]] NavState nav_state_from_groves(const GrovesRow& row) noexcept;
// Yaw in (-180, 180] degrees (euler_from_dcm).
[[nodiscard]] GrovesRow groves_from_nav_state(const NavState& state) noexcept;

struct ProfileError {
  std::size_t row = 0;  // 0-based index of the offending row
  std::string message;
};

struct ProfileBuildResult;

// A tabulated trajectory. Wheel kinematics are derived from the rows: speed along body x, yaw rate from
// the central difference of the heading (times cos(pitch), plus the transport rate), curvature = yaw
// rate / speed (0 below 0.05 m/s), steering from it, wheel speeds from the lever arms, wheel distances by
// the trapezoidal rule, gear from the sign of the speed (kept at rest; P before the first motion).
class ProfileTrajectory final : public TruthSource {
 public:
  // Rows: strictly increasing finite times, finite values, at least two rows. Load time only.
  [[nodiscard]] static ProfileBuildResult build(std::span<const GrovesRow> rows, const VehicleModel& vehicle);

  [[nodiscard]] const std::vector<VehicleTruth>& samples() const noexcept { return samples_; }
  [[nodiscard]] double start_time_s() const noexcept override { return samples_.front().nav.t_s; }
  [[nodiscard]] double end_time_s() const noexcept override { return samples_.back().nav.t_s; }
  // Only at row times (within 1 us).
  [[nodiscard]] bool sample(double t_s, VehicleTruth& out) noexcept override;
  // Rewinds the forward cursor of sample().
  void rewind() noexcept { cursor_ = 0; }

 private:
  ProfileTrajectory() = default;
  std::vector<VehicleTruth> samples_;
  std::size_t cursor_ = 0;
};

struct ProfileBuildResult {
  std::optional<ProfileTrajectory> trajectory;
  std::optional<ProfileError> error;
  [[nodiscard]] bool ok() const noexcept { return trajectory.has_value(); }
};

}  // namespace navgw::nav
