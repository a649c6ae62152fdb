// The PCC arc integrals and their derivatives, with series expansions near zero bend.
// With x = theta * s:  int_0^s sin(theta u) du = s F(x),  int_0^s cos(theta u) du = s G(x),
// F(x) = (1 - cos x)/x and G(x) = sin x / x (4.2.1 erratum: singular closed forms at theta = 0).
#pragma once

#include <cmath>

namespace teleop::model {

// F, G and their first two derivatives in x.
struct ArcFunctions {
  double F, dF, ddF;
  double G, dG, ddG;
};

// Below this |x| the closed forms lose ~eps/x^3 of relative accuracy; the series
// (truncated after x^7 / x^8) is accurate to ~1e-14 there.
inline constexpr double kArcSeriesThreshold = 0.1;

[[nodiscard]] inline ArcFunctions arc_functions(double x) noexcept {
  ArcFunctions r{};
  if (std::abs(x) < kArcSeriesThreshold) {
    const double x2 = x * x, x4 = x2 * x2, x6 = x4 * x2, x8 = x4 * x4;
    r.F = x * (0.5 - x2 / 24.0 + x4 / 720.0 - x6 / 40320.0);
    r.dF = 0.5 - x2 / 8.0 + x4 / 144.0 - x6 / 5760.0;
    r.ddF = x * (-0.25 + x2 / 36.0 - x4 / 960.0 + x6 / 50400.0);
    r.G = 1.0 - x2 / 6.0 + x4 / 120.0 - x6 / 5040.0 + x8 / 362880.0;
    r.dG = x * (-1.0 / 3.0 + x2 / 30.0 - x4 / 840.0 + x6 / 45360.0);
    r.ddG = -1.0 / 3.0 + x2 / 10.0 - x4 / 168.0 + x6 / 6480.0;
    return r;
  }
  const double s = std::sin(x), c = std::cos(x);
  const double ix = 1.0 / x, ix2 = ix * ix, ix3 = ix2 * ix;
  r.F = (1.0 - c) * ix;
  r.dF = (x * s - 1.0 + c) * ix2;
  r.ddF = (x * x * c - 2.0 * x * s + 2.0 * (1.0 - c)) * ix3;
  r.G = s * ix;
  r.dG = (x * c - s) * ix2;
  r.ddG = (-x * x * s - 2.0 * x * c + 2.0 * s) * ix3;
  return r;
}

}  // namespace teleop::model
