// EKF prediction: the error dynamics F, the process noise, and the propagation of state and covariance.
#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"

namespace navgw::nav {

using namespace ekf;

namespace {

constexpr int kNavRows = 9;  // only the position, velocity and attitude rows of F are non-zero
using NavRows = Eigen::Matrix<double, kNavRows, kStateCount>;

// F.topRows<9>() * X with F's block pattern (see error_dynamics).
NavRows nav_rows_times(const EkfMatrix& F, const EkfMatrix& X) noexcept {
  NavRows out;
  // Coefficient-based products: for these small fixed sizes Eigen's default (blocked GEMM with packing)
  // costs more than the arithmetic.
  out.middleRows<3>(kPos).noalias() = F.block<3, 6>(kPos, kPos).lazyProduct(X.topRows<6>());
  out.middleRows<3>(kVel).noalias() = F.block<3, 9>(kVel, kPos).lazyProduct(X.topRows<9>());
  out.middleRows<3>(kVel).noalias() +=
      F.block<3, 3>(kVel, kAccelBias).lazyProduct(X.middleRows<3>(kAccelBias));
  out.middleRows<3>(kAtt).noalias() = F.block<3, 12>(kAtt, kPos).lazyProduct(X.topRows<12>());
  return out;
}

}  // namespace

// Groves (2013) §14.2.4 (eqs. 14.63-14.70) with the position error in NED metres (ekf.hpp) and every error
// "estimate minus truth". Notation: L latitude, h height, R_N, R_E the radii of curvature, v = v_eb_n,
// f_n = C_b_n f_ib_b, omega_in = omega_ie + omega_en.
//   d(dr)/dt   = F_rr dr + dv
//   d(dv)/dt   = F_vr dr + F_vv dv - [f_n x] dpsi - C_b_n dba
//   d(dpsi)/dt = F_psi_r dr + F_psi_v dv - [omega_in x] dpsi - C_b_n dbg
// with F_vv = -[(2 omega_ie + omega_en) x] + [v x] d(omega_en)/dv, F_vr = [v x] d(2 omega_ie + omega_en)/dr
// + dg/dr, F_psi_v = -d(omega_en)/dv, F_psi_r = -d(omega_in)/dr. The derivatives follow from Groves eqs.
// 2.123 (Earth rate) and 5.44 (transport rate) with dL = dr_N / (R_N + h), dh = -dr_D, and the height
// gradient of gravity dg_D/dh = -2 g / R (Groves eq. 14.69 with R = sqrt(R_N R_E)). F_rr is the
// time derivative of the curvilinear mapping itself (terms of order v / R).
EkfMatrix error_dynamics(const EkfState& x, const Vec3& f_ib_b_mps2) noexcept {
  const Geodetic& p = x.nav.pos;
  const Vec3& v = x.nav.v_eb_n_mps;
  const Mat3& C = x.nav.C_b_n;
  const double sL = std::sin(p.lat_rad), cL = std::cos(p.lat_rad), tL = sL / cL;
  const RadiiOfCurvature radii = radii_from_sin_lat(sL);
  const double RN = radii.R_N_m + p.h_m, RE = radii.R_E_m + p.h_m;
  const Vec3 w_ie = omega_ie_n(sL, cL);
  const Vec3 w_en = omega_en_n(radii, tL, p.h_m, v);
  const double g = gravity_from_sin_cos_lat(sL, cL, p.h_m).z();
  constexpr double we = wgs84::kEarthRate_radps;

  Mat3 dwen_dv;
  dwen_dv << 0.0, 1.0 / RE, 0.0,  //
      -1.0 / RN, 0.0, 0.0,        //
      0.0, -tL / RE, 0.0;
  // Columns: d/d(dr_N), d/d(dr_E) (nothing depends on longitude), d/d(dr_D) = -d/dh.
  Mat3 dwie_dr = Mat3::Zero();
  dwie_dr.col(0) = Vec3(-we * sL, 0.0, -we * cL) / RN;
  Mat3 dwen_dr = Mat3::Zero();
  dwen_dr(2, 0) = -v.y() / (RE * cL * cL * RN);
  dwen_dr.col(2) = -Vec3(-v.y() / (RE * RE), v.x() / (RN * RN), v.y() * tL / (RE * RE));

  Mat3 F_rr = Mat3::Zero();
  F_rr(0, 0) = -v.z() / RN;
  F_rr(0, 2) = v.x() / RN;
  F_rr(1, 0) = v.y() * tL / RN;
  F_rr(1, 1) = -(v.z() / RE + v.x() * tL / RN);
  F_rr(1, 2) = v.y() / RE;

  Mat3 dg_dr = Mat3::Zero();
  dg_dr(2, 2) = 2.0 * g / std::sqrt(radii.R_N_m * radii.R_E_m);

  const Mat3 V = skew(v);
  EkfMatrix F = EkfMatrix::Zero();
  F.block<3, 3>(kPos, kPos) = F_rr;
  F.block<3, 3>(kPos, kVel) = Mat3::Identity();
  F.block<3, 3>(kVel, kPos) = V * (2.0 * dwie_dr + dwen_dr) + dg_dr;
  F.block<3, 3>(kVel, kVel) = -skew(2.0 * w_ie + w_en) + V * dwen_dv;
  F.block<3, 3>(kVel, kAtt) = -skew(C * f_ib_b_mps2);
  F.block<3, 3>(kVel, kAccelBias) = -C;
  F.block<3, 3>(kAtt, kPos) = -(dwie_dr + dwen_dr);
  F.block<3, 3>(kAtt, kVel) = -dwen_dv;
  F.block<3, 3>(kAtt, kAtt) = -skew(w_ie + w_en);
  F.block<3, 3>(kAtt, kGyroBias) = -C;
  return F;
}

// Phi P Phi^T = M + dt (F M^T)^T with M = Phi P = P + dt F P; both F products touch only F's nine
// non-zero rows (about 1/5 of a dense 19 x 19 product each).
EkfMatrix propagate_covariance(const EkfMatrix& P, const EkfMatrix& F, double dt_s) noexcept {
  EkfMatrix M = P;
  M.topRows<kNavRows>() += dt_s * nav_rows_times(F, P);
  const EkfMatrix Mt = M.transpose();
  M.leftCols<kNavRows>() += dt_s * nav_rows_times(F, Mt).transpose();
  return M;
}

EkfVector process_noise_psd(const EkfProcessNoise& n) noexcept {
  auto markov_psd = [](double sigma, double tau_s) {
    return tau_s > 0.0 ? 2.0 * sigma * sigma / tau_s : 0.0;
  };
  EkfVector q = EkfVector::Zero();
  q.segment<3>(kVel).setConstant(n.accel_vrw_mps_per_rts * n.accel_vrw_mps_per_rts);
  q.segment<3>(kAtt).setConstant(n.gyro_arw_rad_per_rts * n.gyro_arw_rad_per_rts);
  q.segment<3>(kGyroBias).setConstant(markov_psd(n.gyro_bias_sigma_radps, n.gyro_bias_tau_s) +
                                      n.gyro_bias_rw_radps_per_rts * n.gyro_bias_rw_radps_per_rts);
  q.segment<3>(kAccelBias)
      .setConstant(markov_psd(n.accel_bias_sigma_mps2, n.accel_bias_tau_s) +
                   n.accel_bias_rw_mps2_per_rts * n.accel_bias_rw_mps2_per_rts);
  q(kOdoScale) = n.odo_scale_rw_per_rts * n.odo_scale_rw_per_rts;
  q(kMountPitch) = q(kMountYaw) = n.mount_rw_rad_per_rts * n.mount_rw_rad_per_rts;
  q(kBaroBias) = n.baro_bias_rw_m_per_rts * n.baro_bias_rw_m_per_rts;
  return q;
}

UnestimatedImuNoise unestimated_imu_noise(const EkfProcessNoise& n, const Vec3& omega_eb_b_radps,
                                          const Vec3& delta_f_b_mps2) noexcept {
  UnestimatedImuNoise q;
  if (!(n.manoeuvre_correlation_time_s > 0.0)) return q;
  const double k = 2.0 * n.manoeuvre_correlation_time_s;
  const Vec3 w2 = omega_eb_b_radps.cwiseAbs2();
  const Vec3 f2 = delta_f_b_mps2.cwiseAbs2();
  const double sg = n.gyro_scale_factor_sigma, cg = n.gyro_cross_coupling_sigma,
               gg = n.gyro_g_sensitivity_sigma;
  const double sa = n.accel_scale_factor_sigma, ca = n.accel_cross_coupling_sigma;
  for (int i = 0; i < 3; ++i) {
    // Row i of M u: the diagonal (scale factor) times u_i plus the off-diagonal (cross-coupling) terms.
    q.attitude_psd_b(i) = k * (sg * sg * w2(i) + cg * cg * (w2.sum() - w2(i)) + gg * gg * f2.sum());
    q.velocity_psd_b(i) = k * (sa * sa * f2(i) + ca * ca * (f2.sum() - f2(i)));
  }
  return q;
}

StepStatus Ekf::predict(const ImuIncrement& imu) noexcept {
  if (!std::isfinite(imu.dt_s) || !(imu.dt_s > 0.0)) {
    bad_imu_ = true;
    return StepStatus::kBadInterval;
  }
  if (!imu.dtheta_ib_b_rad.allFinite() || !imu.dv_ib_b_mps.allFinite()) {
    bad_imu_ = true;
    return StepStatus::kBadIncrement;
  }
  bad_imu_ = false;
  const double dt = imu.dt_s;
  context_.omega_ib_b_radps = imu.dtheta_ib_b_rad / dt;
  f_ib_b_mps2_ = imu.dv_ib_b_mps / dt - x_.accel_bias_mps2;
  imu_t_s_ = imu.t_s;
  if (!initialized_) return StepStatus::kOk;

  // The error dynamics are taken at the start of the interval.
  if (pending_.dt_s == 0.0) pending_.start = x_;

  ImuIncrement corrected = imu;
  corrected.dtheta_ib_b_rad -= x_.gyro_bias_radps * dt;
  corrected.dv_ib_b_mps -= x_.accel_bias_mps2 * dt;
  if (ins_stale_) {
    // After feedback the mechanization restarts from the corrected state; it loses the previous
    // increment of its two-sample coning/sculling terms for this one step (ins.hpp has no state reset).
    ins_ = PrecisionNedIns(x_.nav);
    ins_stale_ = false;
  }
  const StepStatus status = ins_.step(corrected);
  if (status != StepStatus::kOk) {
    bad_imu_ = true;
    return status;
  }
  x_.nav = ins_.state();

  pending_.dt_s += dt;
  pending_.last_dt_s = dt;
  pending_.dtheta_b_rad += corrected.dtheta_ib_b_rad;
  pending_.dv_b_mps += corrected.dv_ib_b_mps;
  add_clipping_noise(imu);
  // Propagate when the next increment would overshoot the interval by more than half its own length: every
  // increment at or below 1 / covariance_interval_s, every k-th at k times that rate.
  if (pending_.dt_s + 0.5 * dt >= config_.covariance_interval_s) propagate_pending();
  return StepStatus::kOk;
}

void Ekf::propagate_pending() noexcept {
  if (!(pending_.dt_s > 0.0)) return;
  const double T = pending_.dt_s;
  const Vec3 f_mean_b = pending_.dv_b_mps / T;
  const EkfMatrix F = error_dynamics(pending_.start, f_mean_b);
  // P+ = Phi P Phi^T + Q T (Groves (2013) eq. 3.46 with the first-order discrete process noise).
  P_ = propagate_covariance(P_, F, T);
  P_.diagonal() += process_noise_psd(config_.process) * T;
  // Resolved in NED: C_b_n diag(q_b) C_b_n^T.
  const Mat3& C = x_.nav.C_b_n;
  const Vec3 omega_eb_b = pending_.dtheta_b_rad / T - C.transpose() * omega_ie_n(x_.nav.pos.lat_rad);
  const UnestimatedImuNoise u =
      unestimated_imu_noise(config_.process, omega_eb_b, f_mean_b - f_reference_b_mps2_);
  P_.block<3, 3>(kAtt, kAtt).noalias() += C * (u.attitude_psd_b * T).asDiagonal() * C.transpose();
  P_.block<3, 3>(kVel, kVel).noalias() += C * (u.velocity_psd_b * T).asDiagonal() * C.transpose();
  P_.block<3, 3>(kVel, kVel) += pending_.clipping_vel_n;
  P_.block<3, 3>(kAtt, kAtt) += pending_.clipping_att_n;
  // The latest gyro output carries white noise w of variance ARW^2 / dt per axis; the attitude error took
  // C_b_n w dt of it (d(dpsi)/dt = -C_b_n dbg + C_b_n w, the rate error being w - dbg), so
  // E[dpsi w^T] = C_b_n ARW^2. A zero-rate update measures the same w (its noise is -w): keep
  // E[dx (-w)^T] for it (the velocity's second-order share, g dt / 2 of this, is neglected).
  const double arw2 = config_.process.gyro_arw_rad_per_rts * config_.process.gyro_arw_rad_per_rts;
  gyro_noise_corr_.setZero();
  gyro_noise_corr_.middleRows<3>(kAtt) = -arw2 * C;
  gyro_noise_var_radps2_ = arw2 / pending_.last_dt_s;
  pending_ = PendingPropagation{};
  condition_covariance();
}

void Ekf::bridge_gap(double t_s, double gap_s) noexcept {
  if (!initialized_ || !(gap_s > 0.0)) return;
  propagate_pending();  // the increments before the gap
  const GapGrowth growth = gap_growth(gap_s, x_.nav.v_eb_n_mps.norm());
  const auto sq = [](double x) { return x * x; };
  P_.diagonal().segment<2>(kPos).array() += sq(growth.position_m);
  P_(kPos + 2, kPos + 2) += sq(kGapTiltRad * growth.position_m);
  P_.diagonal().segment<3>(kVel).array() += sq(growth.velocity_mps);
  P_.diagonal().segment<2>(kAtt).array() += sq(growth.level_rad);
  P_(kAtt + 2, kAtt + 2) += sq(growth.heading_rad);
  // The sensor errors move on by their own process noise (random walks and Gauss-Markov drivers).
  P_.diagonal().tail<ekf::kStateCount - kGyroBias>() +=
      process_noise_psd(config_.process).tail<ekf::kStateCount - kGyroBias>() * gap_s;
  if (t_s > x_.nav.t_s) {
    x_.nav.t_s = t_s;
    imu_t_s_ = t_s;
  }
  ins_stale_ = true;
  gyro_noise_corr_.setZero();  // the gyro noise of the last output before the gap is not the next one's
  condition_covariance();
}

void Ekf::add_clipping_noise(const ImuIncrement& imu) noexcept {
  const EkfImuRange& range = config_.imu_range;
  const double dt = imu.dt_s;
  // Per-axis variance of the lost increment, body frame; zero for axes inside the range.
  auto lost_variance = [&](const Vec3& increment, double range_per_s) {
    Vec3 var = Vec3::Zero();
    if (!(range_per_s > 0.0)) return var;
    const double sigma = range.excess_sigma_rel * range_per_s * dt;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(increment(i)) >= range.clip_fraction * range_per_s * dt) var(i) = sigma * sigma;
    }
    return var;
  };
  const Vec3 var_dtheta = lost_variance(imu.dtheta_ib_b_rad, range.gyro_radps);
  const Vec3 var_dv = lost_variance(imu.dv_ib_b_mps, range.accel_mps2);
  if (var_dtheta.isZero(0.0) && var_dv.isZero(0.0)) return;
  ++clipped_imu_increments_;
  clipped_at_s_ = imu.t_s;
  // A body-frame increment error e enters as dv_n = C_b_n e and dpsi = C_b_n e (error equations above);
  // added with the interval's process noise.
  const Mat3& C = x_.nav.C_b_n;
  pending_.clipping_vel_n += C * var_dv.asDiagonal() * C.transpose();
  pending_.clipping_att_n += C * var_dtheta.asDiagonal() * C.transpose();
}

}  // namespace navgw::nav
