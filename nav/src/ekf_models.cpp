// EKF measurement models h(x) and their error-state Jacobians J = d h(correct(x, dx)) / d dx.
//
// Building blocks, all from correct() (ekf_state.cpp), with ^ the estimate:
//   v = v^ - dv                                   -> d v / d dv = -I
//   C_b_n = exp(-[dpsi x]) C^_b_n                 -> d (C_b_n a) / d dpsi = [(C^ a) x]
//                                                    d (C_n_b w) / d dpsi = -C^_n_b [w x]
//   b_g = b^_g - dbg, omega_eb = omega~ - b_g - C_n_b omega_ie
//                                                 -> d omega_eb / d dbg = I, d omega_eb / d dpsi = C^_n_b
//                                                 [omega_ie x]
//   C_b_v = R_z(yaw) R_y(pitch) R_x(roll)         -> d C_b_v / d yaw = [e_z x] C_b_v,
//                                                    d C_b_v / d pitch = [(R_z(yaw) e_y) x] C_b_v,
//                                                    and d / d dmu = -d / d mu
#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"

namespace navgw::nav {

using namespace ekf;

namespace {

struct Mounting {
  Mat3 C_b_v;
  Vec3 axis_pitch;  // rotation axis of d C_b_v / d pitch (vehicle frame)
  Vec3 axis_yaw;    // ... of d C_b_v / d yaw
};

Mounting mounting(const EkfState& x, const EkfContext& c) noexcept {
  return {mounting_C_b_v(c.mount_roll_rad, x.mount_pitch_rad, x.mount_yaw_rad),
          Vec3(-std::sin(x.mount_yaw_rad), std::cos(x.mount_yaw_rad), 0.0), Vec3::UnitZ()};
}

// Angular rate of the body w.r.t. the Earth, body frame.
Vec3 omega_eb_b(const EkfState& x, const EkfContext& c, const Vec3& w_ie_n) noexcept {
  return c.omega_ib_b_radps - x.gyro_bias_radps - x.nav.C_b_n.transpose() * w_ie_n;
}

}  // namespace

Vec3 odometer_nhc_model(const EkfState& x, const EkfContext& c, EkfJacobian<3>* J) noexcept {
  const Mounting m = mounting(x, c);
  const Mat3 C_n_b = x.nav.C_b_n.transpose();
  const Vec3 w_ie = omega_ie_n(x.nav.pos.lat_rad);
  const Vec3 w = omega_eb_b(x, c, w_ie);
  const Vec3 l_b = -m.C_b_v.transpose() * c.imu_lever_arm_v_m;  // reference point w.r.t. the IMU
  const Vec3 v_b = C_n_b * x.nav.v_eb_n_mps + w.cross(l_b);
  const Vec3 v_v = m.C_b_v * v_b;
  const double k = 1.0 / (1.0 + x.odo_scale_error);
  if (J != nullptr) {
    EkfJacobian<3>& H = *J;
    H.setZero();
    const Mat3 L = skew(l_b);
    H.block<3, 3>(0, kVel) = -m.C_b_v * C_n_b;
    H.block<3, 3>(0, kAtt) = m.C_b_v * (-C_n_b * skew(x.nav.v_eb_n_mps) - L * C_n_b * skew(w_ie));
    H.block<3, 3>(0, kGyroBias) = -m.C_b_v * L;
    // d v_v / d mu = a x v_v + (C_b_v omega) x (a x l_v) for rotation axis a; the error state enters with -1.
    const Vec3 w_v = m.C_b_v * w;
    H.col(kMountPitch) = -(m.axis_pitch.cross(v_v) + w_v.cross(m.axis_pitch.cross(c.imu_lever_arm_v_m)));
    H.col(kMountYaw) = -(m.axis_yaw.cross(v_v) + w_v.cross(m.axis_yaw.cross(c.imu_lever_arm_v_m)));
    H.row(0) *= k;
    H(0, kOdoScale) = v_v.x() * k * k;
  }
  return {v_v.x() * k, v_v.y(), v_v.z()};
}

Vec3 zero_velocity_model(const EkfState& x, EkfJacobian<3>* J) noexcept {
  if (J != nullptr) {
    J->setZero();
    J->block<3, 3>(0, kVel) = -Mat3::Identity();
  }
  return x.nav.v_eb_n_mps;
}

Vec3 zero_rate_model(const EkfState& x, const EkfContext& c, EkfJacobian<3>* J) noexcept {
  const Vec3 w_ie = omega_ie_n(x.nav.pos.lat_rad);
  if (J != nullptr) {
    J->setZero();
    J->block<3, 3>(0, kAtt) = x.nav.C_b_n.transpose() * skew(w_ie);
    J->block<3, 3>(0, kGyroBias) = Mat3::Identity();
  }
  return omega_eb_b(x, c, w_ie);
}

double baro_model(const EkfState& x, EkfJacobian<1>* J) noexcept {
  if (J != nullptr) {
    J->setZero();
    (*J)(0, kPos + 2) = 1.0;
    (*J)(0, kBaroBias) = -1.0;
  }
  return x.nav.pos.h_m + x.baro_bias_m;
}

double heading_model(const EkfState& x, EkfJacobian<1>* J) noexcept {
  const Mat3& C = x.nav.C_b_n;
  if (J != nullptr) {
    // psi = atan2(C10, C00); d C / d dpsi_k = -[e_k x] C, so column 0 changes by -e_k x c0.
    const Vec3 c0 = C.col(0);
    const double n2 = C(0, 0) * C(0, 0) + C(1, 0) * C(1, 0);
    J->setZero();
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = -Vec3::Unit(k).cross(c0);
      (*J)(0, kAtt + k) = (C(0, 0) * d.y() - C(1, 0) * d.x()) / n2;
    }
  }
  return std::atan2(C(1, 0), C(0, 0));
}

Vec3 gnss_position_model(const EkfState& x, const EkfContext& c, const Geodetic& reference,
                         EkfJacobian<3>* J) noexcept {
  const Vec3 lever_n = x.nav.C_b_n * c.gnss_lever_arm_b_m;
  if (J != nullptr) {
    J->setZero();
    J->block<3, 3>(0, kPos) = -Mat3::Identity();
    J->block<3, 3>(0, kAtt) = skew(lever_n);
  }
  return curvilinear_ned(x.nav.pos, reference) + lever_n;
}

Vec3 gnss_velocity_model(const EkfState& x, const EkfContext& c, EkfJacobian<3>* J) noexcept {
  const Vec3 w_ie = omega_ie_n(x.nav.pos.lat_rad);
  const Vec3& l = c.gnss_lever_arm_b_m;
  const Vec3 lever_velocity_n = x.nav.C_b_n * omega_eb_b(x, c, w_ie).cross(l);
  if (J != nullptr) {
    const Mat3& C = x.nav.C_b_n;
    J->setZero();
    J->block<3, 3>(0, kVel) = -Mat3::Identity();
    J->block<3, 3>(0, kAtt) = skew(lever_velocity_n) - C * skew(l) * C.transpose() * skew(w_ie);
    J->block<3, 3>(0, kGyroBias) = -C * skew(l);
  }
  return x.nav.v_eb_n_mps + lever_velocity_n;
}

double odometry_yaw_rate_model(const EkfState& x, const EkfContext& c, EkfJacobian<1>* J) noexcept {
  const Mounting m = mounting(x, c);
  const Vec3 w_ie = omega_ie_n(x.nav.pos.lat_rad);
  const Vec3 w_v = m.C_b_v * omega_eb_b(x, c, w_ie);
  if (J != nullptr) {
    J->setZero();
    J->block<1, 3>(0, kAtt) = m.C_b_v.row(2) * x.nav.C_b_n.transpose() * skew(w_ie);
    J->block<1, 3>(0, kGyroBias) = m.C_b_v.row(2);
    (*J)(0, kMountPitch) = -m.axis_pitch.cross(w_v).z();
    (*J)(0, kMountYaw) = -m.axis_yaw.cross(w_v).z();
  }
  return w_v.z();
}

}  // namespace navgw::nav
