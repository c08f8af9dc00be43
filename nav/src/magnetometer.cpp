#include "navgw/nav/magnetometer.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "navgw/nav/heading.hpp"

namespace navgw::nav {
namespace {

// Hard/soft-iron fit in N = 2 or 3 dimensions.
template <int N>
struct EllipsoidFit {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  static constexpr int kQuadratic = N * (N + 1) / 2;
  static constexpr int kQuadric = kQuadratic + N + 1;  // quadric coefficients
  static constexpr int kParams = N + kQuadratic;       // b and the symmetric S^-1 in Gauss-Newton
  using VecQ = Eigen::Matrix<double, kQuadric, 1>;
  using MatQ = Eigen::Matrix<double, kQuadric, kQuadric>;
  using VecP = Eigen::Matrix<double, kParams, 1>;
  using MatP = Eigen::Matrix<double, kParams, kParams>;

  static VecN take(const Vec3& m) noexcept { return m.template head<N>(); }

  static MatN symmetric_sqrt(const MatN& A) noexcept {
    const Eigen::SelfAdjointEigenSolver<MatN> es(A);
    return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
           es.eigenvectors().transpose();
  }

  // Symmetric matrix from its upper-triangle parameters (row-major j <= k) and back.
  static MatN unpack(const Eigen::Matrix<double, kQuadratic, 1>& p) noexcept {
    MatN W;
    int idx = 0;
    for (int j = 0; j < N; ++j) {
      for (int k = j; k < N; ++k) {
        W(j, k) = p(idx);
        W(k, j) = p(idx);
        ++idx;
      }
    }
    return W;
  }
  static Eigen::Matrix<double, kQuadratic, 1> pack(const MatN& W) noexcept {
    Eigen::Matrix<double, kQuadratic, 1> p;
    int idx = 0;
    for (int j = 0; j < N; ++j) {
      for (int k = j; k < N; ++k)
        p(idx++) = W(j, k);
    }
    return p;
  }

  static double cost(std::span<const Vec3> m, const VecN& b, const MatN& W, double B) noexcept {
    double c = 0.0;
    for (const Vec3& mi : m) {
      const double r = (W * (take(mi) - b)).norm() - B;
      c += r * r;
    }
    return c;
  }

  // Normal equations of r_i = |W (m_i - b)| - B over b and the upper triangle of W (B fixed).
  static void normal_equations(std::span<const Vec3> m, const VecN& b, const MatN& W, double B, MatP& JtJ,
                               VecP& Jtr) noexcept {
    JtJ.setZero();
    Jtr.setZero();
    for (const Vec3& mi : m) {
      const VecN d = take(mi) - b;
      const VecN u = W * d;
      const double rho = u.norm();
      if (!(rho > 0.0)) continue;
      VecP J;
      J.template head<N>() = -(W.transpose() * u) / rho;  // d rho / d b
      int idx = N;
      for (int j = 0; j < N; ++j) {
        for (int k = j; k < N; ++k) {  // d rho / d W_jk with W_jk = W_kj
          J(idx++) = (j == k) ? u(j) * d(j) / rho : (u(j) * d(k) + u(k) * d(j)) / rho;
        }
      }
      JtJ += J * J.transpose();
      Jtr += J * (rho - B);
    }
  }

  // Gauss-Newton from the algebraic fit; returns the normal matrix at the solution (for the covariance).
  static MatP refine(std::span<const Vec3> m, VecN& b, MatN& W, double B) noexcept {
    MatP JtJ;
    VecP Jtr;
    double c = cost(m, b, W, B);
    for (int iter = 0; iter < 20; ++iter) {
      normal_equations(m, b, W, B, JtJ, Jtr);
      const VecP step = JtJ.ldlt().solve(-Jtr);
      const VecN b_new = b + step.template head<N>();
      const MatN W_new = unpack(pack(W) + step.template tail<kQuadratic>());
      const double c_new = cost(m, b_new, W_new, B);
      if (!(c_new < c)) break;  // converged (or a step that would not help)
      const bool small = step.norm() < 1e-12 * (1.0 + b.norm() + W.norm());
      b = b_new;
      W = W_new;
      c = c_new;
      if (small) break;
    }
    normal_equations(m, b, W, B, JtJ, Jtr);
    return JtJ;
  }

  struct Fit {
    MagCalStatus status = MagCalStatus::kTooFewSamples;
    VecN b = VecN::Zero();
    MatN W = MatN::Identity();
    double B = 0.0;
    double residual_rms_rel = 0.0;
    double coverage = 0.0;
    VecN b_sigma = VecN::Zero();
  };

  static Fit run(std::span<const Vec3> m, const MagCalibrationConfig& config) noexcept {
    Fit fit;
    if (m.size() < static_cast<std::size_t>(2 * kQuadric)) return fit;
    const double n = static_cast<double>(m.size());

    // Centre and scale for conditioning; the sample covariance gives the coverage figure.
    VecN c = VecN::Zero();
    for (const Vec3& mi : m)
      c += take(mi);
    c /= n;
    MatN cov = MatN::Zero();
    for (const Vec3& mi : m)
      cov += (take(mi) - c) * (take(mi) - c).transpose();
    cov /= n;
    const Eigen::SelfAdjointEigenSolver<MatN> cov_es(cov);
    const double lmax = cov_es.eigenvalues()(N - 1);
    fit.coverage = lmax > 0.0 ? cov_es.eigenvalues()(0) / lmax : 0.0;
    if (fit.coverage < config.min_coverage) {
      fit.status = MagCalStatus::kPoorCoverage;
      return fit;
    }
    const double s = std::sqrt(cov.trace());

    // Algebraic fit x^T M x + 2 n^T x + d = 0 on x = (m - c) / s: the coefficient vector minimising the sum
    // of squared algebraic residuals under |v| = 1 is the smallest eigenvector of the normal matrix.
    MatQ normal = MatQ::Zero();
    for (const Vec3& mi : m) {
      const VecN x = (take(mi) - c) / s;
      VecQ phi;
      int idx = 0;
      for (int j = 0; j < N; ++j) {
        for (int k = j; k < N; ++k)
          phi(idx++) = (j == k) ? x(j) * x(j) : 2.0 * x(j) * x(k);
      }
      for (int j = 0; j < N; ++j)
        phi(idx++) = 2.0 * x(j);
      phi(idx) = 1.0;
      normal += phi * phi.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<MatQ> es(normal);
    VecQ v = es.eigenvectors().col(0);
    MatN M = unpack(v.template head<kQuadratic>());
    const Eigen::SelfAdjointEigenSolver<MatN> m_es(M);
    if (m_es.eigenvalues()(N - 1) < 0.0) {
      v = -v;
      M = -M;
    } else if (!(m_es.eigenvalues()(0) > 0.0)) {
      fit.status = MagCalStatus::kNotAnEllipsoid;
      return fit;
    }
    const VecN lin = v.template segment<N>(kQuadratic);
    const double d = v(kQuadric - 1);
    const VecN centre_x = -M.ldlt().solve(lin);
    const double k = centre_x.dot(M * centre_x) - d;
    if (!(k > 0.0)) {
      fit.status = MagCalStatus::kNotAnEllipsoid;
      return fit;
    }
    // Back to sensor units: (m - b)^T E (m - b) = 1 with b = c + s centre_x, E = M / (k s^2).
    fit.b = c + s * centre_x;
    const MatN E = M / (k * s * s);
    fit.B = config.field_strength ? *config.field_strength : std::pow(E.determinant(), -0.5 / N);
    fit.W = fit.B * symmetric_sqrt(E);

    const MatP JtJ = refine(m, fit.b, fit.W, fit.B);

    double ss = 0.0;
    for (const Vec3& mi : m) {
      const double r = (fit.W * (take(mi) - fit.b)).norm() / fit.B - 1.0;
      ss += r * r;
    }
    fit.residual_rms_rel = std::sqrt(ss / n);
    // Parameter covariance s^2 (J^T J)^-1 with the residual variance s^2 = sum r^2 / (n - P) in field units.
    const double s2 = ss * fit.B * fit.B / (n - kParams);
    const MatP param_cov = s2 * JtJ.ldlt().solve(MatP::Identity());
    fit.b_sigma = param_cov.diagonal().template head<N>().cwiseMax(0.0).cwiseSqrt();
    if (!config.field_strength) {  // keep det(S) = 1 after the refinement moved the scale (b unaffected)
      const double scale = std::pow(fit.W.determinant(), 1.0 / N);
      fit.W /= scale;
      fit.B /= scale;
    }
    fit.status = MagCalStatus::kOk;
    return fit;
  }
};

template <int N>
MagCalibrationResult calibrate(std::span<const Vec3> m_meas, const MagCalibrationConfig& config) noexcept {
  const typename EllipsoidFit<N>::Fit fit = EllipsoidFit<N>::run(m_meas, config);
  MagCalibrationResult r;
  r.status = fit.status;
  r.samples = m_meas.size();
  r.coverage = fit.coverage;
  if (fit.status != MagCalStatus::kOk) return r;
  r.calibration.hard_iron.template head<N>() = fit.b;
  r.calibration.soft_iron_inv.template topLeftCorner<N, N>() = fit.W;
  r.field_strength = fit.B;
  r.residual_rms_rel = fit.residual_rms_rel;
  r.hard_iron_sigma.template head<N>() = fit.b_sigma;
  return r;
}

}  // namespace

MagCalibrationResult calibrate_magnetometer(std::span<const Vec3> m_meas,
                                            const MagCalibrationConfig& config) noexcept {
  return calibrate<3>(m_meas, config);
}

MagCalibrationResult calibrate_magnetometer_planar(std::span<const Vec3> m_meas,
                                                   const MagCalibrationConfig& config) noexcept {
  return calibrate<2>(m_meas, config);
}

MagAnomalyResult check_magnetic_anomaly(const Vec3& m_b_calibrated, std::optional<LevelAttitude> level,
                                        const MagneticReference& reference,
                                        const MagAnomalyConfig& config) noexcept {
  MagAnomalyResult r;
  const double strength = m_b_calibrated.norm();
  r.strength_error_rel = (strength - reference.field_strength) / reference.field_strength;
  if (std::abs(r.strength_error_rel) > config.strength_tolerance_rel) {
    r.flags = static_cast<std::uint8_t>(r.flags | static_cast<std::uint8_t>(MagAnomaly::kStrength));
  }
  if (level) {
    const Vec3 m_h = level_magnetic_field(m_b_calibrated, level->roll_rad, level->pitch_rad);
    r.inclination_rad = std::atan2(m_h.z(), std::hypot(m_h.x(), m_h.y()));
    if (std::abs(*r.inclination_rad - reference.inclination_rad) > config.inclination_tolerance_rad) {
      r.flags = static_cast<std::uint8_t>(r.flags | static_cast<std::uint8_t>(MagAnomaly::kInclination));
    }
  }
  return r;
}

}  // namespace navgw::nav
