#pragma once
// Ideal IMU outputs from a truth trajectory: the inverse of the navigation equations (the "kinematics"
// step of Groves' book software, Kinematics_NED). Given the exact states at the ends of an interval, the
// body rotation w.r.t. inertial space and the specific-force velocity increment over the interval follow
// exactly from the geometry: the rotation from C_b_i at both ends (C_b_i = C_e_i(t) C_n_e C_b_n), the
// specific-force increment from the velocity change minus the gravity and Coriolis terms of the NED
// velocity equation (trapezoidal rule over the interval, Groves (2013) §5.4.3).
//
// IdealImu then turns these into increments (dtheta, dv) under the precision mechanization's assumption:
// angular rate and specific force linear in time over two adjacent intervals, i.e. it inverts the
// two-sample coning and sculling relations of ins.hpp. Fed to PrecisionNedIns, the increments reproduce
// the truth states to within the consistency of the truth itself (its position against its velocity).
#include <span>
#include <vector>

#include "navgw/nav/types.hpp"

namespace navgw::nav {

struct IntervalKinematics {
  Vec3 phi_b_rad = Vec3::Zero();    // rotation vector of b(end) w.r.t. b(start), inertial, in b(start)
  Vec3 dv_sf_b_mps = Vec3::Zero();  // integrated specific force, rotation-compensated, in b(start)
  Vec3 zeta_n_rad = Vec3::Zero();   // rotation vector of n(end) w.r.t. n(start), inertial, in n(start)
};

// Precondition: to.t_s > from.t_s; C_b_n of both are rotations.
[[nodiscard]] IntervalKinematics interval_kinematics(const NavState& from, const NavState& to) noexcept;

class IdealImu {
 public:
  // The increment over (from.t_s, to.t_s]. Calls must follow the trajectory in order (the two-sample
  // inversion uses the previous increment); reset() starts a new trajectory.
  [[nodiscard]] ImuIncrement next(const NavState& from, const NavState& to) noexcept;
  void reset() noexcept { has_previous_ = false; }

 private:
  ImuIncrement previous_;
  bool has_previous_ = false;
};

// The increments of a whole trajectory: truth.size() - 1 entries (empty for fewer than two states).
[[nodiscard]] std::vector<ImuIncrement> ideal_imu(std::span<const NavState> truth);

}  // namespace navgw::nav
