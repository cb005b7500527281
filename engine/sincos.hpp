#pragma once
/// \file sincos.hpp
/// sin and cos of one angle, inline: the kinematics' joint rotations (engine/kinematics.cpp).
/// glibc's sincos is a call that saves and restores the rounding mode (MXCSR) each time: 14 % of
/// the planner's right-hand side at 7 joints (perf, bench/README.md). This is FreeBSD's (fdlibm's)
/// algorithm: x reduced by n pi/2 with pi/2 in two parts (33 + 53 bits, Cody-Waite) to y0 + y1,
/// |y0| <= pi/4, then the kernels __kernel_sin and __kernel_cos with the tail y1. Error below
/// 1 ulp; about 2 % of results differ from glibc's in the last bit (spatial_test's SinCos tests
/// measure both). Where that reduction could lose accuracy (|x| > 2^19 pi/2, x within 2^-16 |x| of
/// a nonzero multiple of pi/2) and for NaN and infinities it calls std::sin and std::cos.
#include <cmath>

namespace rnsim {

namespace detail {

// __kernel_sin(x, y, 1) and __kernel_cos(x, y) of FreeBSD msun (k_sin.c, k_cos.c), |x| <= pi/4
inline double kernelSin(double x, double y) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, w = z * z;
  const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const double v = z * x;
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

inline double kernelCos(double x, double y) {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z;
  const double u = 1.0 - hz;
  return u + (((1.0 - u) - hz) + (z * r - x * y));
}

}  // namespace detail

/// s = sin(x), c = cos(x) (see the file comment).
inline void sinCos(double x, double& s, double& c) {
#if defined(__FAST_MATH__)
  // -ffast-math folds (x invpio2 + shifter) - shifter below, so the reduction would fall back to
  // std::sin and std::cos for almost every angle anyway: call them directly
  s = std::sin(x);
  c = std::cos(x);
  return;
#endif
  const double ax = std::abs(x);
  if (ax <= 0.78539816339744827900) {  // pi/4 (rounded down): no reduction
    if (ax < 0x1p-27) {                // sin x = x, cos x = 1 to rounding
      s = x;
      c = 1.0;
      return;
    }
    s = detail::kernelSin(x, 0.0);
    c = detail::kernelCos(x, 0.0);
    return;
  }
  if (ax <= 0x1p19 * 1.57079632679489655800) {  // |n| <= 2^19: fn pio2_1 is exact
    constexpr double invpio2 = 6.36619772367581382433e-01;
    constexpr double pio2_1 = 1.57079632673412561417e+00;   // the first 33 bits of pi/2
    constexpr double pio2_1t = 6.07710050650619224932e-11;  // pi/2 - pio2_1
    constexpr double shifter = 0x1.8p52;                    // rounds to an integer (round to nearest)
    const double fn = (x * invpio2 + shifter) - shifter;
    const double r = x - fn * pio2_1;  // exact (Sterbenz)
    const double w = fn * pio2_1t;
    const double y0 = r - w;
    // at most 16 bits cancelled: y0 + y1 is x - n pi/2 to about 2^-69 relative
    if (std::abs(y0) >= 0x1p-16 * ax) {
      const double y1 = (r - y0) - w;
      const double ks = detail::kernelSin(y0, y1), kc = detail::kernelCos(y0, y1);
      switch (static_cast<int>(fn) & 3) {
        case 0: s = ks, c = kc; break;
        case 1: s = kc, c = -ks; break;
        case 2: s = -ks, c = -kc; break;
        default: s = -kc, c = ks; break;
      }
      return;
    }
  }
  s = std::sin(x);
  c = std::cos(x);
}

}  // namespace rnsim
