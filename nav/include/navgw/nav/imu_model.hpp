#pragma once
// IMU error model and its compensation (Groves (2013) §4.4), and the IMU-to-vehicle mounting: rotation
// and lever arm (rigid-body kinematics).
//
// Error model of one triad, all resolved in the IMU body frame b:
//   f~     = b_a + (I + M_a) f + w_a,
//   omega~ = b_g + (I + M_g) omega + G_g f + w_g,
// with b_a, b_g the biases, M_a, M_g the scale-factor (diagonal) and cross-coupling (off-diagonal)
// matrices, and G_g the g-dependent gyro bias (rad/s per m/s^2). Compensation inverts the deterministic
// part; the noise w stays.
#include "navgw/nav/rotation.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

struct ImuErrorModel {
  Vec3 accel_bias_mps2 = Vec3::Zero();
  Vec3 gyro_bias_radps = Vec3::Zero();
  Mat3 M_a = Mat3::Zero();
  Mat3 M_g = Mat3::Zero();
  Mat3 G_g_radps_per_mps2 = Mat3::Zero();
};

// The model applied to true rates and specific force (what a simulator feeds to the navigation code).
[[nodiscard]] ImuSample apply_imu_errors(const ImuErrorModel& model, const ImuSample& truth) noexcept;

// Inverts the model: f = (I + M_a)^-1 (f~ - b_a), omega = (I + M_g)^-1 (omega~ - b_g - G_g f). The matrix
// inverses are computed once at construction (I + M must be invertible, which any physical scale-factor
// and cross-coupling error far below 1 guarantees).
class ImuCompensator {
 public:
  explicit ImuCompensator(const ImuErrorModel& model) noexcept;

  [[nodiscard]] ImuSample compensate(const ImuSample& measured) const noexcept;
  // Increments over dt: the biases integrate to b dt, and G_g acts on the velocity increment.
  [[nodiscard]] ImuIncrement compensate(const ImuIncrement& measured) const noexcept;

  const ImuErrorModel& model() const noexcept { return model_; }

 private:
  ImuErrorModel model_;
  Mat3 inv_a_;  // (I + M_a)^-1
  Mat3 inv_g_;  // (I + M_g)^-1
};

// IMU mounting in the vehicle: the vehicle frame v is x forward, y right, z down with its origin at the
// vehicle reference point (the rear-axle centre used by odometry.hpp).
struct ImuMounting {
  Mat3 C_b_v = Mat3::Identity();      // IMU body frame -> vehicle frame
  Vec3 lever_arm_v_m = Vec3::Zero();  // IMU position relative to the reference point, vehicle frame

  // Mounting from the roll/pitch/yaw of the IMU axes relative to the vehicle axes (Groves eq. 2.22 with
  // the vehicle frame in place of NED).
  [[nodiscard]] static ImuMounting from_euler(const Euler& imu_in_vehicle,
                                              const Vec3& lever_arm_v_m) noexcept;
};

// IMU outputs resolved in the vehicle frame and moved to the reference point.
struct VehicleImuSample {
  double t_s = 0.0;
  Vec3 omega_iv_v_radps = Vec3::Zero();
  Vec3 f_iv_v_mps2 = Vec3::Zero();  // specific force at the reference point
};

// Rigid body: every point shares the angular rate, omega_iv_v = C_b_v omega_ib_b, and the specific force
// at the reference point is the IMU's minus the lever-arm accelerations,
//   f_ref = C_b_v f_ib_b - alpha x l - omega x (omega x l),
// alpha = d(omega_iv_v)/dt the angular acceleration (Earth-rate terms of the lever arm are negligible).
[[nodiscard]] VehicleImuSample imu_to_vehicle(const ImuSample& imu, const ImuMounting& mounting,
                                              const Vec3& alpha_iv_v_radps2) noexcept;

// Velocity of the reference point from the IMU's, v_ref = v_imu - omega x l (any common resolving frame).
[[nodiscard]] inline Vec3 reference_velocity_from_imu(const Vec3& v_imu_mps, const Vec3& omega_radps,
                                                      const Vec3& lever_arm_m) noexcept {
  return v_imu_mps - omega_radps.cross(lever_arm_m);
}

// imu_to_vehicle with alpha from the difference of successive angular rates (zero for the first sample and
// after a non-increasing time).
class ImuToVehicle {
 public:
  explicit ImuToVehicle(const ImuMounting& mounting) noexcept : mounting_(mounting) {}
  [[nodiscard]] VehicleImuSample update(const ImuSample& imu) noexcept;
  const ImuMounting& mounting() const noexcept { return mounting_; }

 private:
  ImuMounting mounting_;
  bool has_previous_ = false;
  double previous_t_s_ = 0.0;
  Vec3 previous_omega_v_ = Vec3::Zero();
};

}  // namespace navgw::nav
