#include "navgw/nav/kinematics.hpp"

#include <Eigen/LU>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

namespace {

// Gravity minus Coriolis and transport-rate terms of the NED velocity equation (Groves (2013) §5.4.3):
// dv/dt = C_b_n f + g - (2 omega_ie + omega_en) x v.
Vec3 non_specific_force_acceleration(const NavState& s) noexcept {
  return gravity_n(s.pos) -
         (2.0 * omega_ie_n(s.pos.lat_rad) + omega_en_n(s.pos, s.v_eb_n_mps)).cross(s.v_eb_n_mps);
}

}  // namespace

IntervalKinematics interval_kinematics(const NavState& from, const NavState& to) noexcept {
  const double dt = to.t_s - from.t_s;
  // C_n(end)^n(start) in inertial space: C_e_n(start) C_e(end)^e(start) C_n_e(end), where the ECEF frame
  // has turned by omega_ie dt about z: C_e(end)^e(start) = C_i_e(dt)^T.
  const Mat3 C_nn = C_e_n(from.pos.lat_rad, from.pos.lon_rad) * C_i_e(dt).transpose() *
                    C_e_n(to.pos.lat_rad, to.pos.lon_rad).transpose();
  const Mat3 C_bb = from.C_b_n.transpose() * C_nn * to.C_b_n;
  IntervalKinematics k;
  k.phi_b_rad = rotvec_from_dcm(C_bb);
  k.zeta_n_rad = rotvec_from_dcm(C_nn);
  // Specific-force increment in the mid-interval NED frame, then back to n(start) and b(start) with the
  // mechanization's (I - 1/2 [zeta x]) frame rotation.
  const Vec3 dv_f_n =
      to.v_eb_n_mps - from.v_eb_n_mps -
      0.5 * dt * (non_specific_force_acceleration(from) + non_specific_force_acceleration(to));
  const Mat3 to_mid = Mat3::Identity() - 0.5 * skew(k.zeta_n_rad);
  k.dv_sf_b_mps = from.C_b_n.transpose() * to_mid.inverse() * dv_f_n;
  return k;
}

ImuIncrement IdealImu::next(const NavState& from, const NavState& to) noexcept {
  const IntervalKinematics k = interval_kinematics(from, to);
  ImuIncrement imu;
  imu.t_s = to.t_s;
  imu.dt_s = to.t_s - from.t_s;
  if (!has_previous_) {
    // phi = dtheta, dv_sf = (I + 1/2 [dtheta x]) dv
    imu.dtheta_ib_b_rad = k.phi_b_rad;
    imu.dv_ib_b_mps = (Mat3::Identity() + 0.5 * skew(imu.dtheta_ib_b_rad)).inverse() * k.dv_sf_b_mps;
  } else {
    // phi = (I + w [dtheta_prev x]) dtheta;
    // dv_sf = (I + 1/2 [dtheta x] + w [dtheta_prev x]) dv + w dv_prev x dtheta.
    const double w = two_sample_weight(previous_.dt_s, imu.dt_s);
    const Mat3 prev_skew = w * skew(previous_.dtheta_ib_b_rad);
    imu.dtheta_ib_b_rad = (Mat3::Identity() + prev_skew).inverse() * k.phi_b_rad;
    const Mat3 M = Mat3::Identity() + 0.5 * skew(imu.dtheta_ib_b_rad) + prev_skew;
    imu.dv_ib_b_mps = M.inverse() * (k.dv_sf_b_mps - w * previous_.dv_ib_b_mps.cross(imu.dtheta_ib_b_rad));
  }
  previous_ = imu;
  has_previous_ = true;
  return imu;
}

std::vector<ImuIncrement> ideal_imu(std::span<const NavState> truth) {
  std::vector<ImuIncrement> out;
  if (truth.size() < 2) return out;
  out.reserve(truth.size() - 1);
  IdealImu generator;
  for (std::size_t i = 1; i < truth.size(); ++i)
    out.push_back(generator.next(truth[i - 1], truth[i]));
  return out;
}

}  // namespace navgw::nav
