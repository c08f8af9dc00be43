#include "navgw/nav/baro.hpp"

#include <cmath>

namespace navgw::nav {
namespace {

double tropopause_pressure_pa() noexcept {
  return isa::kSeaLevelPressure_Pa *
         std::pow(isa::kTropopauseTemperature_K / isa::kSeaLevelTemperature_K, 1.0 / isa::kExponent);
}

// ISA temperature at a geopotential height in the troposphere.
double isa_temperature_k(double h_m) noexcept {
  return isa::kSeaLevelTemperature_K - isa::kLapseRate_Kpm * h_m;
}

}  // namespace

double isa_pressure_pa(double h_m) noexcept {
  if (h_m <= isa::kTropopauseHeight_m) {
    return isa::kSeaLevelPressure_Pa *
           std::pow(isa_temperature_k(h_m) / isa::kSeaLevelTemperature_K, 1.0 / isa::kExponent);
  }
  return tropopause_pressure_pa() * std::exp(-isa::kGravity_mps2 * (h_m - isa::kTropopauseHeight_m) /
                                             (isa::kGasConstant_JpkgK * isa::kTropopauseTemperature_K));
}

double isa_pressure_altitude_m(double pressure_pa) noexcept {
  const double p11 = tropopause_pressure_pa();
  if (pressure_pa >= p11) return baro_height_m(pressure_pa, BaroReference{});
  return isa::kTropopauseHeight_m - isa::kGasConstant_JpkgK * isa::kTropopauseTemperature_K /
                                        isa::kGravity_mps2 * std::log(pressure_pa / p11);
}

double geometric_from_geopotential_m(double geopotential_m) noexcept {
  return isa::kEarthRadius_m * geopotential_m / (isa::kEarthRadius_m - geopotential_m);
}

double baro_height_m(double pressure_pa, const BaroReference& reference) noexcept {
  return reference.height_m + reference.temperature_k / isa::kLapseRate_Kpm *
                                  (1.0 - std::pow(pressure_pa / reference.pressure_pa, isa::kExponent));
}

double qnh_from_reference_pa(double pressure_pa, double height_m) noexcept {
  return pressure_pa *
         std::pow(isa_temperature_k(height_m) / isa::kSeaLevelTemperature_K, -1.0 / isa::kExponent);
}

void BarometricAltimeter::use_standard() noexcept {
  mode_ = BaroMode::kStandard;
  reference_ = BaroReference{};
}

void BarometricAltimeter::set_qnh(double qnh_pa) noexcept {
  mode_ = BaroMode::kQnh;
  reference_ = BaroReference{qnh_pa, 0.0, isa::kSeaLevelTemperature_K};
}

void BarometricAltimeter::calibrate(double pressure_pa, double known_height_m,
                                    std::optional<double> temperature_k) noexcept {
  mode_ = BaroMode::kReference;
  reference_ =
      BaroReference{pressure_pa, known_height_m, temperature_k.value_or(isa_temperature_k(known_height_m))};
}

void BarometricAltimeter::start_height_change(double pressure_pa,
                                              std::optional<double> temperature_k) noexcept {
  mode_ = BaroMode::kHeightChange;
  reference_ = BaroReference{pressure_pa, 0.0,
                             temperature_k.value_or(isa_temperature_k(isa_pressure_altitude_m(pressure_pa)))};
}

BaroHeight BarometricAltimeter::height(double pressure_pa) const noexcept {
  BaroHeight out;
  out.mode = mode_;
  if (!(pressure_pa >= config_.min_pressure_pa && pressure_pa <= config_.max_pressure_pa)) {
    out.status = BaroStatus::kPressureOutOfRange;
    return out;
  }
  out.height_m = mode_ == BaroMode::kStandard ? isa_pressure_altitude_m(pressure_pa)
                                              : baro_height_m(pressure_pa, reference_);
  return out;
}

}  // namespace navgw::nav
