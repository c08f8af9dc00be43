#pragma once
// Deterministic standard-normal numbers for tests: std::mt19937_64's output sequence is fixed by the C++
// standard, std::normal_distribution's is not (it differs between standard libraries), so the Gaussian
// transform (Box-Muller) is done here. Tests print the seed they use.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "navgw/nav/types.hpp"

namespace navgw::nav::testing {

class GaussianRng {
 public:
  explicit GaussianRng(std::uint64_t seed) : engine_(seed), seed_(seed) {}

  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // Uniforms in (0, 1] and [0, 1) from the top 53 bits.
    const double u1 = (static_cast<double>(engine_() >> 11U) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11U) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }
  // Three draws in x, y, z order (function arguments have no evaluation order, so never Vec3(g(), g(), g())).
  Vec3 vec3() {
    const double x = (*this)();
    const double y = (*this)();
    const double z = (*this)();
    return {x, y, z};
  }
  double uniform() { return static_cast<double>(engine_() >> 11U) * 0x1.0p-53; }
  std::uint64_t seed() const { return seed_; }

 private:
  std::mt19937_64 engine_;
  std::uint64_t seed_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace navgw::nav::testing
