#pragma once
// Magnetometer calibration and anomaly detection (Groves (2013) §6.1.1).
//
// Error model: the sensor reads m_meas = S m_true + b, with b the hard-iron offset (fields of magnetised
// parts of the vehicle, fixed in the body frame) and S the soft-iron matrix (induced fields of soft
// ferrous parts plus scale-factor and cross-coupling errors), taken symmetric positive definite so that
// it is identifiable from field magnitudes alone. Rotating the sensor through many attitudes (a "swing")
// while the true field is constant makes m_meas trace the ellipsoid
//   (m - b)^T E (m - b) = 1,   E = S^-T S^-1 / B^2,
// which a least-squares quadric fit recovers; S^-1 = B sqrt(E) (symmetric square root).
// Works in any field unit (uT, nT, G); outputs are in the same unit.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "navgw/nav/alignment.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

struct MagnetometerCalibration {
  Vec3 hard_iron = Vec3::Zero();          // b, sensor units
  Mat3 soft_iron_inv = Mat3::Identity();  // S^-1 (symmetric)

  // The calibrated field, m_true = S^-1 (m_meas - b).
  [[nodiscard]] Vec3 apply(const Vec3& m_meas) const noexcept { return soft_iron_inv * (m_meas - hard_iron); }
};

enum class MagCalStatus : std::uint8_t {
  kOk,
  kTooFewSamples,   // fewer than the parameters to fit (plus margin)
  kNotAnEllipsoid,  // the fitted quadric is not an ellipsoid (data too noisy, or degenerate)
  kPoorCoverage,    // the swing spans too few directions (coverage < min_coverage): no fit attempted
};

struct MagCalibrationResult {
  MagCalStatus status = MagCalStatus::kTooFewSamples;
  MagnetometerCalibration calibration;
  double field_strength = 0.0;  // B that calibrated magnitudes are scaled to
  // Quality figure: RMS over the samples of (|calibrated| - B) / B. Sensor noise sigma_n alone gives about
  // sigma_n / B; a bad fit or a moving field gives more.
  double residual_rms_rel = 0.0;
  // Quality figure: min/max eigenvalue ratio of the covariance of the samples about their mean, checked
  // before fitting: about 1 for a swing spread evenly over the sphere (circle for the planar fit), ~0.18
  // for attitudes within +-30 deg of one plane, 0 for a single plane (line), where the fit is undefined.
  double coverage = 0.0;
  // Quality figure: 1-sigma uncertainty of each hard-iron component from the fit's covariance
  // s^2 (J^T J)^-1 (s^2 the residual variance), in field units; small only with good coverage.
  Vec3 hard_iron_sigma = Vec3::Zero();
  std::size_t samples = 0;
  bool ok() const noexcept { return status == MagCalStatus::kOk; }
};

struct MagCalibrationConfig {
  // Field magnitude to scale to (e.g. from a geomagnetic model; horizontal intensity for fit_planar). Without
  // it the scale is chosen so that det(S) = 1 (the mean sensor scale is kept).
  std::optional<double> field_strength;
  double min_coverage = 0.05;
};

// Full 3-D hard- and soft-iron calibration from a swing through attitudes that cover the sphere well
// (e.g. a handheld figure-eight, or a vehicle on varied slopes). Fits the 10-parameter quadric on centred,
// scaled data (smallest eigenvector of the normal matrix), then refines b and S^-1 by Gauss-Newton on the
// geometric residual |S^-1 (m - b)| - B. Allocation-free; O(n).
[[nodiscard]] MagCalibrationResult calibrate_magnetometer(std::span<const Vec3> m_meas,
                                                          const MagCalibrationConfig& config = {}) noexcept;

// Planar calibration from a level swing (the vehicle turning full circles on flat ground): fits an ellipse
// to the x/y components and returns a calibration whose x/y block and x/y offset are fitted and whose z
// row and column are the identity with zero offset. The constant vertical field coupled in by S_xz, S_yz
// ends up in the x/y offset, so the result is exact for headings on level ground only.
[[nodiscard]] MagCalibrationResult calibrate_magnetometer_planar(
    std::span<const Vec3> m_meas, const MagCalibrationConfig& config = {}) noexcept;

// ---- Anomaly detection -------------------------------------------------------------------------------

struct MagneticReference {
  double field_strength = 50.0;   // total intensity B at the site, same unit as the calibrated field
  double inclination_rad = 1.05;  // dip, positive downwards
  double declination_rad = 0.0;   // for heading (heading.hpp), not used by the check
};

struct MagAnomalyConfig {
  double strength_tolerance_rel = 0.10;      // | |m| - B | / B
  double inclination_tolerance_rad = 0.087;  // ~5 deg
};

enum class MagAnomaly : std::uint8_t {
  kStrength = 1U << 0,     // field magnitude off the expected
  kInclination = 1U << 1,  // dip angle off the expected (needs roll and pitch)
};

struct MagAnomalyResult {
  std::uint8_t flags = 0;
  double strength_error_rel = 0.0;        // (|m| - B) / B
  std::optional<double> inclination_rad;  // measured dip, when the attitude was given
  bool anomalous() const noexcept { return flags != 0U; }
  bool has(MagAnomaly a) const noexcept { return (flags & static_cast<std::uint8_t>(a)) != 0U; }
};

// Flags a disturbed field (steel structures, other vehicles, power lines, a changed magnetic state of the
// vehicle): measured intensity and, with the level attitude, the inclination atan2(m_h.z, |m_h.xy|) of the
// levelled field compared with the reference. A flagged sample should not update the heading.
[[nodiscard]] MagAnomalyResult check_magnetic_anomaly(const Vec3& m_b_calibrated,
                                                      std::optional<LevelAttitude> level,
                                                      const MagneticReference& reference,
                                                      const MagAnomalyConfig& config = {}) noexcept;

}  // namespace navgw::nav
