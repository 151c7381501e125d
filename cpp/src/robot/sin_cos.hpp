// Internal: sin and cos of one angle together, for the forward kinematics of joint angles.
#pragma once

#include <cmath>

namespace cmaplan::detail {

/// sin(x) and cos(x) within 2.3e-16 (one unit in the last place of 1) of the C library's for
/// |x| <= kSinCosRange, the C library's beyond it: x = j pi/2 + r with |r| <= pi/4 (Cody-Waite, pi/2
/// in three parts, so that r keeps double precision for any j up to 2^20), the minimax polynomials of
/// sin and cos on [-pi/4, pi/4] (Cephes, Moshier 1989), and the quadrant of j. No branch but the range
/// test and no table: joint angles are small, and the C library's sincos spends most of its time on
/// arguments that are not.
constexpr double kSinCosRange = 1.0e6;

inline void sinCos(double x, double& s, double& c) {
  if (!(std::abs(x) <= kSinCosRange)) {  // NaN too
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2High = 1.57079632673412561417e+00;   // the first 33 bits of pi/2: j times it is exact
  constexpr double kPio2Mid = 6.07710050630396597660e-11;    // the next 33
  constexpr double kPio2Low = 2.02226624879595063154e-21;    // the rest
  const double j = std::nearbyint(x * kTwoOverPi);
  const double r = ((x - j * kPio2High) - j * kPio2Mid) - j * kPio2Low;
  const double z = r * r;
  const double sin_r =
      r + r * z *
              (-1.66666666666666307295e-1 +
               z * (8.33333333332211858878e-3 +
                    z * (-1.98412698295895385996e-4 +
                         z * (2.75573136213857245213e-6 + z * (-2.50507477628578072866e-8 + z * 1.58962301576546568060e-10)))));
  const double cos_r =
      1.0 - 0.5 * z +
      z * z *
          (4.16666666666665929218e-2 +
           z * (-1.38888888888730564116e-3 +
                z * (2.48015872888517045348e-5 +
                     z * (-2.75573141792967388112e-7 + z * (2.08757008419747316778e-9 + z * -1.13585365213876817300e-11)))));
  const long quadrant = static_cast<long>(j) & 3;
  const double s0 = (quadrant & 1) ? cos_r : sin_r;
  const double c0 = (quadrant & 1) ? sin_r : cos_r;
  s = (quadrant & 2) ? -s0 : s0;
  c = ((quadrant + 1) & 2) ? -c0 : c0;
}

}  // namespace cmaplan::detail
