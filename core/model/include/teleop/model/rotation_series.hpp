// Scalar functions of a rotation by a vector phi of squared angle z = |phi|^2, for the bend-vector
// chart of the spatial PCC segment: R = I + S1 [phi]x + S2 [phi]x^2 and the left Jacobian
// (spatial angular velocity = J_l phidot) I + S2 [phi]x + S3 [phi]x^2, with
// S_m(z) = sum_k (-1)^k z^k / (2k + m)!  (S1 = sin x / x, S2 = (1 - cos x) / x^2,
// S3 = (x - sin x) / x^3, x = sqrt z). Power series near z = 0, so all are exact and smooth there.
#pragma once

#include <cmath>

namespace teleop::model {

// S1..S3 and the z-derivatives the segment's kinematics and their rates need.
struct RotationSeries {
  double s1, s2, s3;  // S_1, S_2, S_3
  double d1, d2, d3;  // dS_m/dz
  double dd1, dd2;    // d2S_m/dz2
};

// Below this z the series is used: truncated after z^9 it is accurate to ~1e-17 relative at
// z = 4, and above it the closed forms' upward recurrence S_{m+2} = (1/m! - S_m)/z has lost
// ~2e-15 relative (S_5, S_6 at z = 4; the error shrinks like 1/z^2 with z).
inline constexpr double kRotationSeriesThreshold = 4.0;

[[nodiscard]] inline RotationSeries rotation_series(double z) noexcept {
  double S1, S2, S3, S4, S5, S6;
  if (z < kRotationSeriesThreshold) {
    // S5 and S6 by Horner, then down with S_m = 1/m! - z S_{m+2}, stable for z < (m+1)(m+2).
    constexpr double c5[10] = {1.0 / 120.0,
                               -1.0 / 5040.0,
                               1.0 / 362880.0,
                               -1.0 / 39916800.0,
                               1.0 / 6227020800.0,
                               -1.0 / 1307674368000.0,
                               1.0 / 355687428096000.0,
                               -1.0 / 121645100408832000.0,
                               1.0 / 51090942171709440000.0,
                               -1.0 / 25852016738884976640000.0};
    constexpr double c6[10] = {1.0 / 720.0,
                               -1.0 / 40320.0,
                               1.0 / 3628800.0,
                               -1.0 / 479001600.0,
                               1.0 / 87178291200.0,
                               -1.0 / 20922789888000.0,
                               1.0 / 6402373705728000.0,
                               -1.0 / 2432902008176640000.0,
                               1.0 / 1124000727777607680000.0,
                               -1.0 / 620448401733239439360000.0};
    S5 = c5[9];
    S6 = c6[9];
    for (int k = 8; k >= 0; --k) {
      S5 = S5 * z + c5[k];
      S6 = S6 * z + c6[k];
    }
    S4 = 1.0 / 24.0 - z * S6;
    S3 = 1.0 / 6.0 - z * S5;
    S2 = 0.5 - z * S4;
    S1 = 1.0 - z * S3;
  } else {
    const double x = std::sqrt(z), iz = 1.0 / z;
    S1 = std::sin(x) / x;
    S2 = (1.0 - std::cos(x)) * iz;
    S3 = (1.0 - S1) * iz;
    S4 = (0.5 - S2) * iz;
    S5 = (1.0 / 6.0 - S3) * iz;
    S6 = (1.0 / 24.0 - S4) * iz;
  }
  // Division-free derivatives: dS_m/dz = (m S_{m+2} - S_{m+1}) / 2 (from S_m = 1/m! - z S_{m+2}
  // and 2 z dS_m/dz = S_{m-1} - m S_m), so nothing divides by a small z.
  RotationSeries r{};
  r.s1 = S1;
  r.s2 = S2;
  r.s3 = S3;
  r.d1 = 0.5 * (S3 - S2);
  r.d2 = 0.5 * (2.0 * S4 - S3);
  r.d3 = 0.5 * (3.0 * S5 - S4);
  r.dd1 = 0.25 * (3.0 * S5 - 3.0 * S4 + S3);
  r.dd2 = 0.25 * (8.0 * S6 - 5.0 * S5 + S4);
  return r;
}

}  // namespace teleop::model
