#pragma once
// Planar strapdown mode for a reduced IMU: the yaw rate and the longitudinal and lateral specific force,
// which is what a car's ESC (stability control) sensor cluster provides.
//
// Model and assumptions (a land vehicle on a road):
//  - No side slip and no vertical motion in the body frame: the velocity is speed * body x axis.
//  - The body turns about the local vertical (roll and pitch change slowly compared with the heading), so
//    omega_nb_b = dpsi/dt C_n_b [0, 0, 1] and the one gyro gives
//    dpsi/dt = omega_nb_z / (cos(roll) cos(pitch)), omega_nb_z = omega_z - (C_n_b omega_in_n)_z, with
//    Earth rate and transport rate removed.
//  - Longitudinal: f_x = dv/dt + g sin(pitch) (Coriolis and transport-rate terms, < 1e-3 m/s^2, neglected).
//  - Lateral: f_y = v dpsi/dt cos(roll) - g sin(roll) cos(pitch), so roll follows from f_y once the
//    centripetal term v dpsi/dt is removed: observable while moving and at rest.
//  - Pitch (road grade) is observable only when dv/dt is known from elsewhere: at rest (dv/dt = 0) or
//    with an external speed (odometry) through step(imu, speed). Without it the pitch is held at its last
//    value and the speed integrates f_x - g sin(pitch).
//  - Roll and pitch measurements pass a first-order low-pass filter (time constant tilt_time_constant_s;
//    0 takes every measurement as is), since accelerometer tilt is noisy and reacts to road bumps.
// Position integrates the NED velocity v [cos(pitch) cos(yaw), cos(pitch) sin(yaw), -sin(pitch)] with
// the mid-interval heading (Groves (2013) eq. 2.111). Every step is noexcept and allocation-free.
#include <optional>

#include "navgw/nav/ins.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

// Mean yaw rate (body z, w.r.t. inertial space) and mean specific force along body x and y over the
// interval ending at t_s.
struct PlanarImuSample {
  double t_s = 0.0;
  double omega_z_radps = 0.0;
  double f_x_mps2 = 0.0;
  double f_y_mps2 = 0.0;
};

struct PlanarState {
  double t_s = 0.0;
  Geodetic pos;
  double speed_mps = 0.0;  // along body x; negative when reversing
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct PlanarInsConfig {
  double tilt_time_constant_s = 0.0;
};

// The planar state as a full navigation state (velocity along body x, attitude from the Euler angles).
[[nodiscard]] NavState to_nav_state(const PlanarState& state) noexcept;

class PlanarIns {
 public:
  explicit PlanarIns(const PlanarState& initial, const PlanarInsConfig& config = {}) noexcept;

  // Propagation with the reduced IMU alone; the interval is (state().t_s, imu.t_s].
  [[nodiscard]] StepStatus step(const PlanarImuSample& imu) noexcept;
  // Propagation with an external speed at the end of the interval (e.g. odometry): the speed is taken from
  // it and the pitch observed from f_x - dv/dt.
  [[nodiscard]] StepStatus step(const PlanarImuSample& imu, double speed_mps) noexcept;
  // Levelling at rest: roll and pitch from the two accelerometers (f_x = g sin(pitch),
  // f_y = -g sin(roll) cos(pitch)), without filtering; the speed is set to zero.
  void level_at_rest(double f_x_mps2, double f_y_mps2) noexcept;

  [[nodiscard]] const PlanarState& state() const noexcept { return state_; }

 private:
  StepStatus propagate(const PlanarImuSample& imu, std::optional<double> speed_aid_mps) noexcept;

  PlanarState state_;
  PlanarInsConfig config_;
};

}  // namespace navgw::nav
