#include "navgw/nav/imu_model.hpp"

#include <Eigen/LU>

namespace navgw::nav {

ImuSample apply_imu_errors(const ImuErrorModel& model, const ImuSample& truth) noexcept {
  ImuSample out;
  out.t_s = truth.t_s;
  out.f_ib_b_mps2 = model.accel_bias_mps2 + (Mat3::Identity() + model.M_a) * truth.f_ib_b_mps2;
  out.omega_ib_b_radps = model.gyro_bias_radps + (Mat3::Identity() + model.M_g) * truth.omega_ib_b_radps +
                         model.G_g_radps_per_mps2 * truth.f_ib_b_mps2;
  return out;
}

ImuCompensator::ImuCompensator(const ImuErrorModel& model) noexcept
    : model_(model),
      inv_a_((Mat3::Identity() + model.M_a).inverse()),
      inv_g_((Mat3::Identity() + model.M_g).inverse()) {}

ImuSample ImuCompensator::compensate(const ImuSample& measured) const noexcept {
  ImuSample out;
  out.t_s = measured.t_s;
  out.f_ib_b_mps2 = inv_a_ * (measured.f_ib_b_mps2 - model_.accel_bias_mps2);
  // The g-dependent gyro error acts on the true specific force, hence the compensated one.
  out.omega_ib_b_radps = inv_g_ * (measured.omega_ib_b_radps - model_.gyro_bias_radps -
                                   model_.G_g_radps_per_mps2 * out.f_ib_b_mps2);
  return out;
}

ImuIncrement ImuCompensator::compensate(const ImuIncrement& measured) const noexcept {
  ImuIncrement out;
  out.t_s = measured.t_s;
  out.dt_s = measured.dt_s;
  out.dv_ib_b_mps = inv_a_ * (measured.dv_ib_b_mps - model_.accel_bias_mps2 * measured.dt_s);
  out.dtheta_ib_b_rad = inv_g_ * (measured.dtheta_ib_b_rad - model_.gyro_bias_radps * measured.dt_s -
                                  model_.G_g_radps_per_mps2 * out.dv_ib_b_mps);
  return out;
}

ImuMounting ImuMounting::from_euler(const Euler& imu_in_vehicle, const Vec3& lever_arm_v_m) noexcept {
  return {dcm_from_euler(imu_in_vehicle), lever_arm_v_m};
}

VehicleImuSample imu_to_vehicle(const ImuSample& imu, const ImuMounting& mounting,
                                const Vec3& alpha_iv_v_radps2) noexcept {
  VehicleImuSample out;
  out.t_s = imu.t_s;
  out.omega_iv_v_radps = mounting.C_b_v * imu.omega_ib_b_radps;
  const Vec3& l = mounting.lever_arm_v_m;
  const Vec3& w = out.omega_iv_v_radps;
  out.f_iv_v_mps2 = mounting.C_b_v * imu.f_ib_b_mps2 - alpha_iv_v_radps2.cross(l) - w.cross(w.cross(l));
  return out;
}

VehicleImuSample ImuToVehicle::update(const ImuSample& imu) noexcept {
  const Vec3 omega_v = mounting_.C_b_v * imu.omega_ib_b_radps;
  Vec3 alpha = Vec3::Zero();
  if (has_previous_ && imu.t_s > previous_t_s_)
    alpha = (omega_v - previous_omega_v_) / (imu.t_s - previous_t_s_);
  has_previous_ = true;
  previous_t_s_ = imu.t_s;
  previous_omega_v_ = omega_v;
  return imu_to_vehicle(imu, mounting_, alpha);
}

}  // namespace navgw::nav
