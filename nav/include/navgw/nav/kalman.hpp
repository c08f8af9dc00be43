#pragma once
// The measurement-update machinery both Kalman filters share (ekf.hpp, the 19-state INS filter, and
// planar_ekf.hpp, the reduced filter for an ESC cluster), for any state dimension N:
//  - gated scalar updates in the Joseph form, P+ = (I - K H) P (I - K H)^T + K R K^T (Groves (2013)
//    eq. 3.58), valid for any gain and so robust to the rounding of sequential processing;
//  - the normalised-innovation gate |y| / sqrt(H P H^T + R) against gate_sigma, per component;
//  - the reset policy after N consecutive rejected epochs (the observed state takes the measured value,
//    PX4 EKF2's policy for GNSS and baro);
//  - covariance conditioning: symmetry and per-state sigma floors and ceilings.
// The error estimate dx of the current epoch accumulates over the scalar updates (sequential processing:
// each innovation is taken against the errors already estimated); the filter feeds it back afterwards.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

namespace navgw::nav {

struct SensorGate {
  double gate_sigma = 5.0;                // reject when |y| / sqrt(S) exceeds this
  std::uint32_t reset_after_rejects = 0;  // consecutive rejects before a reset; 0: never reset
};

struct SensorHealth {
  std::uint32_t accepted = 0;             // scalar updates fused
  std::uint32_t rejected = 0;             // scalar updates rejected by the gate
  std::uint32_t consecutive_rejects = 0;  // epochs in a row with a rejected component
  std::uint32_t resets = 0;
  double last_test_ratio = 0.0;  // largest |y| / sqrt(S) / gate of the last epoch (> 1: rejected)
  bool last_rejected = false;
};

// The outcome of one measurement epoch.
struct UpdateResult {
  std::uint8_t fused = 0;     // components fused
  std::uint8_t rejected = 0;  // components rejected by the gate
  bool reset = false;         // the sensor's reset policy fired
  [[nodiscard]] bool accepted() const noexcept { return rejected == 0 && fused > 0; }
};

namespace kalman {

template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int N>
using Matrix = Eigen::Matrix<double, N, N>;
template <int N>
using Row = Eigen::Matrix<double, 1, N>;

// One gated scalar update of (P, dx); `ratio` receives |y| / sqrt(S) / gate_sigma. Returns false (and
// leaves everything unchanged) when gated out or when S or y is not finite and positive.
// noise_corr (optional): the cross-covariance m = E[dx v] between the prior error and this measurement's
// noise, for a measurement whose noise the prediction has already used (Simon (2006) §7.1, correlated
// process and measurement noise): cov(dx, y) = P H^T + m, S = H P H^T + R + 2 H m.
// tracked (optional): a cross-covariance E[dx w] of the error with C noise terms that later measurements
// will reuse; every update maps it to E[dx+ w] = (I - K H) E[dx w].
// gain_mask (optional): 1 for each state the update corrects, 0 for a "consider" state (the Schmidt-Kalman
// filter, Simon (2006) §7.5): its gain is zeroed, so the measurement does not move it, and the Joseph form,
// valid for any gain, keeps its variance and cross-covariances consistent with the update that was made.
template <int N, int C = 1>
bool fuse_scalar(Matrix<N>& P, Vector<N>& dx, double innovation, const Row<N>& H, double variance,
                 double gate_sigma, double& ratio, const Vector<N>* noise_corr = nullptr,
                 Eigen::Matrix<double, N, C>* tracked = nullptr,
                 const Vector<N>* gain_mask = nullptr) noexcept {
  const Vector<N> PHt = P * H.transpose();
  const double Hm = noise_corr != nullptr ? H.dot(*noise_corr) : 0.0;
  const double S = H.dot(PHt) + variance + 2.0 * Hm;
  const double y = innovation - H.dot(dx);
  if (!(S > 0.0) || !std::isfinite(y)) {
    ratio = std::numeric_limits<double>::infinity();
    return false;
  }
  ratio = std::abs(y) / (std::sqrt(S) * gate_sigma);
  if (ratio > 1.0) return false;
  Vector<N> K = PHt;
  if (noise_corr != nullptr) K += *noise_corr;
  K /= S;
  if (gain_mask != nullptr) K = K.cwiseProduct(*gain_mask);
  dx += K * y;
  // Joseph form as two rank-one updates: B = (I - K H) P = P - K (P H^T)^T, then
  // P+ = B - (B H^T) K^T + R K K^T.
  Matrix<N> B = P;
  B.noalias() -= K * PHt.transpose();
  const Vector<N> BHt = B * H.transpose();
  P = B;
  P.noalias() -= BHt * K.transpose();
  P.noalias() += variance * (K * K.transpose());
  if (noise_corr != nullptr) {
    // The posterior error (I - K H) dx - K v: minus (I - K H) m K^T and its transpose.
    const Vector<N> a = *noise_corr - K * Hm;
    P.noalias() -= a * K.transpose();
    P.noalias() -= K * a.transpose();
  }
  if (tracked != nullptr) tracked->noalias() -= K * (H * *tracked);
  return true;
}

// Reset of `state` to the measurement: the error estimate absorbs the whole innovation, and its
// uncertainty becomes the measurement's, uncorrelated with the rest (and with any tracked noise).
template <int N, int C = 1>
void reset_state(Matrix<N>& P, Vector<N>& dx, const Row<N>& H, int state, double innovation, double variance,
                 Eigen::Matrix<double, N, C>* tracked = nullptr) noexcept {
  const double y = innovation - H.dot(dx);
  const double h = H(state);
  dx(state) += y / h;
  P.row(state).setZero();
  P.col(state).setZero();
  P(state, state) = variance / (h * h);
  if (tracked != nullptr) tracked->row(state).setZero();
}

// One measurement epoch of M uncorrelated components, each gated on its own; `reset_first` >= 0 names the
// state that component 0 resets (component i resets reset_first + i) once the gate has rejected
// `gate.reset_after_rejects` epochs in a row. noise_corr (column i for component i) and tracked as in
// fuse_scalar; noise_corr may alias tracked (each column is read when its component is fused); gain_mask as
// in fuse_scalar.
template <int N, int M, int C = 1>
UpdateResult fuse(Matrix<N>& P, Vector<N>& dx, SensorHealth& health, const SensorGate& gate,
                  const Vector<M>& innovation, const Eigen::Matrix<double, M, N>& H,
                  const Vector<M>& variance, int reset_first,
                  const Eigen::Matrix<double, N, M>* noise_corr = nullptr,
                  Eigen::Matrix<double, N, C>* tracked = nullptr,
                  const Vector<N>* gain_mask = nullptr) noexcept {
  UpdateResult result;
  std::array<bool, static_cast<std::size_t>(M)> rejected{};
  double max_ratio = 0.0;
  for (int i = 0; i < M; ++i) {
    double ratio = 0.0;
    // A copy: the update changes `tracked`, which noise_corr may be.
    const Vector<N> corr = noise_corr != nullptr ? Vector<N>(noise_corr->col(i)) : Vector<N>::Zero();
    if (fuse_scalar<N, C>(P, dx, innovation(i), H.row(i), variance(i), gate.gate_sigma, ratio,
                          noise_corr != nullptr ? &corr : nullptr, tracked, gain_mask)) {
      ++result.fused;
      ++health.accepted;
    } else {
      rejected[static_cast<std::size_t>(i)] = true;
      ++result.rejected;
      ++health.rejected;
    }
    max_ratio = std::max(max_ratio, ratio);
  }
  health.last_test_ratio = max_ratio;
  health.last_rejected = result.rejected > 0;
  health.consecutive_rejects = result.rejected > 0 ? health.consecutive_rejects + 1 : 0;
  if (result.rejected > 0 && reset_first >= 0 && gate.reset_after_rejects > 0 &&
      health.consecutive_rejects >= gate.reset_after_rejects) {
    for (int i = 0; i < M; ++i) {
      if (rejected[static_cast<std::size_t>(i)])
        reset_state<N, C>(P, dx, H.row(i), reset_first + i, innovation(i), variance(i), tracked);
    }
    health.consecutive_rejects = 0;
    ++health.resets;
    result.reset = true;
  }
  return result;
}

// Symmetrises P and keeps each diagonal element inside [floor^2, ceiling^2]. A floor adds to the diagonal
// (which also repairs a non-positive variance); a ceiling scales row and column i by
// k = sqrt(ceiling^2 / d), a congruence: both keep P positive semi-definite. Sets the flags when a
// variance was not positive or hit its ceiling.
template <int N>
void condition(Matrix<N>& P, const Vector<N>& sigma_floor, const Vector<N>& sigma_ceiling,
               bool& non_positive_variance, bool& ceiling_hit) noexcept {
  P = 0.5 * (P + P.transpose()).eval();
  for (int i = 0; i < N; ++i) {
    const double d = P(i, i);
    if (!(d > 0.0)) non_positive_variance = true;
    const double floor2 = sigma_floor(i) * sigma_floor(i);
    const double ceiling2 = sigma_ceiling(i) * sigma_ceiling(i);
    if (!(d >= floor2)) {
      P(i, i) = floor2;
    } else if (d > ceiling2) {
      const double k = std::sqrt(ceiling2 / d);
      P.row(i) *= k;
      P.col(i) *= k;
      ceiling_hit = true;
    }
  }
}

}  // namespace kalman
}  // namespace navgw::nav
