#pragma once
// Barometric height from static pressure with the ICAO/ISO standard atmosphere (ISA), calibrated against
// a reference (QNH or a point of known height), or as height change only (Groves (2013) §6.2.1).
//
// In the troposphere the temperature falls linearly with height, T = T_s - L (h - h_s), and hydrostatic
// balance gives
//   h = h_s + (T_s / L) [1 - (p / p_s)^(R L / g0)],                      (troposphere, lapse L > 0)
//   p = p_s exp(-g0 (h - h_s) / (R T_s))  <=>  h = h_s - (R T_s / g0) ln(p / p_s)   (isothermal layer),
// R = 287.05287 J/(kg K) the specific gas constant of dry air, g0 = 9.80665 m/s^2. Heights are
// geopotential metres (ISA's convention): geometric height exceeds them by ~h^2 / R_earth (0.16 m at
// 1 km); geometric_from_geopotential_m converts.
//
// Weather moves the pressure at a fixed height by up to ~+-3 kPa (~+-250 m) and by ~0.1-1 hPa per hour
// (~1-8 m/h), so an uncalibrated pressure altitude is only a coarse height; after calibration the error
// grows with the weather drift; height changes over minutes are accurate to decimetres.
#include <cstdint>
#include <optional>

namespace navgw::nav {

namespace isa {
inline constexpr double kSeaLevelPressure_Pa = 101325.0;
inline constexpr double kSeaLevelTemperature_K = 288.15;
inline constexpr double kLapseRate_Kpm = 0.0065;         // troposphere, 0-11 km
inline constexpr double kGasConstant_JpkgK = 287.05287;  // R* / M of dry air
inline constexpr double kGravity_mps2 = 9.80665;         // g0, defines geopotential metres
inline constexpr double kTropopauseHeight_m = 11000.0;
inline constexpr double kTropopauseTemperature_K = 216.65;
inline constexpr double kStratopauseLowerHeight_m = 20000.0;  // top of the isothermal layer modelled here
inline constexpr double kEarthRadius_m = 6356766.0;           // ISA's radius for geopotential height
// Exponent R L / g0 = 0.190263.
inline constexpr double kExponent = kGasConstant_JpkgK * kLapseRate_Kpm / kGravity_mps2;
}  // namespace isa

// ISA pressure at geopotential height h_m (valid -1 km .. 20 km), and its inverse, the pressure altitude.
[[nodiscard]] double isa_pressure_pa(double h_m) noexcept;
[[nodiscard]] double isa_pressure_altitude_m(double pressure_pa) noexcept;
// Geometric height from geopotential height, z = R H / (R - H) (ISA's Earth radius).
[[nodiscard]] double geometric_from_geopotential_m(double geopotential_m) noexcept;

// A point on the lapse-rate profile: pressure p_s and temperature T_s at height h_s.
struct BaroReference {
  double pressure_pa = isa::kSeaLevelPressure_Pa;
  double height_m = 0.0;
  double temperature_k = isa::kSeaLevelTemperature_K;
};

// Height from pressure by the troposphere formula above through the reference point.
[[nodiscard]] double baro_height_m(double pressure_pa, const BaroReference& reference) noexcept;

// QNH: the sea-level pressure of the ISA profile through (pressure_pa, height_m), i.e. the altimeter
// setting that makes the standard formula read height_m: QNH = p (1 - L h / T0)^(-g0 / (R L)).
[[nodiscard]] double qnh_from_reference_pa(double pressure_pa, double height_m) noexcept;

enum class BaroMode : std::uint8_t {
  kStandard,      // pressure altitude (QNE, 1013.25 hPa): no calibration
  kQnh,           // ISA profile with a given sea-level pressure (from a weather service or airfield)
  kReference,     // through a measured pressure at a known height (e.g. from GNSS or a survey mark)
  kHeightChange,  // height change relative to the pressure at the start: no absolute height
};

enum class BaroStatus : std::uint8_t {
  kOk,
  kPressureOutOfRange,  // not in [min_pressure_pa, max_pressure_pa]: sensor fault or unit error
};

struct BaroHeight {
  BaroStatus status = BaroStatus::kOk;
  BaroMode mode = BaroMode::kStandard;
  double height_m = 0.0;  // geopotential; a height change in kHeightChange mode
  bool ok() const noexcept { return status == BaroStatus::kOk; }
};

struct BaroConfig {
  double min_pressure_pa = 30000.0;   // ~9 km
  double max_pressure_pa = 110000.0;  // below the Dead Sea in a high
};

class BarometricAltimeter {
 public:
  explicit BarometricAltimeter(const BaroConfig& config = {}) noexcept : config_(config) {}

  void use_standard() noexcept;
  void set_qnh(double qnh_pa) noexcept;
  // Calibrates at a known height; temperature_k defaults to the ISA temperature at that height.
  void calibrate(double pressure_pa, double known_height_m,
                 std::optional<double> temperature_k = {}) noexcept;
  // Heights from now on are changes relative to this pressure.
  void start_height_change(double pressure_pa, std::optional<double> temperature_k = {}) noexcept;

  [[nodiscard]] BaroHeight height(double pressure_pa) const noexcept;
  BaroMode mode() const noexcept { return mode_; }
  const BaroReference& reference() const noexcept { return reference_; }

 private:
  BaroConfig config_;
  BaroMode mode_ = BaroMode::kStandard;
  BaroReference reference_;
};

}  // namespace navgw::nav
