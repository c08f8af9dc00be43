#pragma once
// Strapdown inertial navigation: two mechanizations with one interface.
//
//  - FirstOrderEciIns: the first-order ECI mechanization of the course (Groves (2013) §5.2 with the
//    first-order attitude update): C_b_i(+) = C_b_i(-) (I + Omega_ib_b tau), the specific force resolved
//    with the mean of the two attitudes, velocity with gravitation, trapezoidal position. Simple and
//    instructive, accurate only for low rates and short times; its attitude matrix is deliberately not
//    re-orthonormalised, so the first-order error stays visible.
//  - PrecisionNedIns: the precision NED mechanization (Groves (2013) §5.4-5.5, in the form of i2Nav
//    KF-GINS): velocity -> position -> attitude; two-sample coning and sculling; Earth rate, transport
//    rate, Coriolis and normal gravity (with height terms) at the extrapolated mid-interval position;
//    exact attitude update from the rotation vector; position through the NED-to-ECEF quaternion.
//
// Both consume IMU increments (ImuIncrement: attitude and velocity increments over (t - dt, t]) at any
// rate, with variable intervals, and report NavState (geodetic position, NED velocity, C_b_n). Each step
// is noexcept and allocation-free; a bad increment (non-positive or non-finite interval, non-finite
// increments) is rejected with a status and leaves the state unchanged.
#include <concepts>
#include <cstdint>
#include <string_view>

#include "navgw/nav/types.hpp"

namespace navgw::nav {

enum class StepStatus : std::uint8_t {
  kOk,
  kBadInterval,   // dt_s not finite or not positive
  kBadIncrement,  // an angle or velocity increment is not finite
};
[[nodiscard]] std::string_view describe(StepStatus status) noexcept;

// What the CLI, the tests and the benchmarks need from a mechanization.
template <class M>
concept StrapdownMechanization = requires(M m, const M& cm, const ImuIncrement& imu) {
  { m.step(imu) } -> std::same_as<StepStatus>;
  { cm.state() } -> std::convertible_to<NavState>;
};

// Two-sample coning and sculling weight for intervals of unequal length. With the angular rate and the
// specific force linear in time over the previous and the current interval (lengths dt_prev and dt), the
// exact second-order corrections are k (dtheta_prev x dtheta) and k (dtheta_prev x dv + dv_prev x dtheta)
// with k = dt^2 / (6 dt_prev (dt + dt_prev)); for equal intervals k = 1/12, the classical two-sample
// algorithms (Savage (1998), Strapdown Analytics, ch. 7; derivation in ins.cpp). The body rotation vector and
// the rotation-and-sculling-compensated velocity increment:
//   phi_b   = dtheta + k dtheta_prev x dtheta
//   dv_sf_b = dv + 1/2 dtheta x dv + k (dtheta_prev x dv + dv_prev x dtheta)
[[nodiscard]] double two_sample_weight(double dt_prev_s, double dt_s) noexcept;

class PrecisionNedIns {
 public:
  // Precondition: initial.C_b_n is a rotation matrix.
  explicit PrecisionNedIns(const NavState& initial) noexcept;

  [[nodiscard]] StepStatus step(const ImuIncrement& imu) noexcept;
  [[nodiscard]] const NavState& state() const noexcept { return state_; }

 private:
  NavState state_;
  Quat q_b_n_;
  ImuIncrement previous_;
  bool has_previous_ = false;
};

class FirstOrderEciIns {
 public:
  // The ECI frame is the ECEF frame frozen at initial.t_s (C_e_i = I at that instant).
  explicit FirstOrderEciIns(const NavState& initial) noexcept;

  [[nodiscard]] StepStatus step(const ImuIncrement& imu) noexcept;
  // The state converted to geodetic position, NED velocity and attitude (Groves (2013) §2.5); C_b_n is the
  // nearest rotation to the internal (non-orthonormal) attitude matrix.
  [[nodiscard]] NavState state() const noexcept;

  [[nodiscard]] double t_s() const noexcept { return t_s_; }
  [[nodiscard]] const Vec3& r_ib_i_m() const noexcept { return r_ib_i_m_; }
  [[nodiscard]] const Vec3& v_ib_i_mps() const noexcept { return v_ib_i_mps_; }
  [[nodiscard]] const Mat3& C_b_i() const noexcept { return C_b_i_; }

 private:
  double t0_s_;
  double t_s_;
  Vec3 r_ib_i_m_;
  Vec3 v_ib_i_mps_;
  Mat3 C_b_i_;
};

// ECI (= ECEF at time t0_s) <-> ECEF rotation at time t_s: x_e = C_i_e(t_s - t0_s) x_i (Groves (2013)
// §2.5.1).
[[nodiscard]] Mat3 C_i_e(double elapsed_s) noexcept;

}  // namespace navgw::nav
