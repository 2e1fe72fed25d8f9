/// \file
/// SPH kernels: normalisation, compact support, gradient antisymmetry; particle sums of a
/// constant and of a linear field in the interior of a lattice.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/sph/kernel.hpp"

namespace ejecta::sph {
namespace {

TEST(SphKernel, NormalisedWithCompactSupport) {
  for (KernelKind k : {KernelKind::CubicSpline, KernelKind::WendlandC2}) {
    const Real h = 0.7;
    // Radial quadrature of 4 pi r^2 W (midpoint, 20000 intervals over [0, 2h]).
    Real sum = 0.0, dw;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const Real r = (i + 0.5) * 2.0 * h / n;
      sum += 4.0 * kPi * r * r * kernelValue(k, r, h, dw) * 2.0 * h / n;
    }
    EXPECT_NEAR(sum, 1.0, 1e-8);
    EXPECT_EQ(kernelValue(k, 2.0 * h, h, dw), 0.0);
    EXPECT_EQ(dw, 0.0);
    EXPECT_EQ(kernelValue(k, 3.0 * h, h, dw), 0.0);
    // dW/dr against a central difference.
    for (Real r : {0.1, 0.5, 0.9, 1.3, 1.9}) {
      Real d1, d2, d0;
      const Real e = 1e-6;
      kernelValue(k, r * h, h, d0);
      const Real fd =
          (kernelValue(k, r * h + e, h, d1) - kernelValue(k, r * h - e, h, d2)) / (2 * e);
      EXPECT_NEAR(d0, fd, 1e-6 * std::fabs(fd) + 1e-9);
    }
  }
}

// On a cubic lattice (spacing 1, unit volumes, h = 1.2): sum_j V_j W_ij = 1 and
// sum_j V_j (f_j - f_i) grad_i W = grad f for linear f, to the lattice's discretisation error;
// grad_i W_ij = -grad_j W_ji term by term.
TEST(SphKernel, GradientOverRadiusFormMatchesTheDerivative) {
  // The pair loops' (dW/dr)/r, from 1/h_ij = 2/(h_i + h_j) for h_i = 0.6, h_j = 0.8 and 1/r,
  // against a central finite difference of W divided by r, over both branches of the cubic
  // spline and the Wendland C2 (the difference's truncation and round-off: 1e-6 relative).
  const Real hi = 0.6, hj = 0.8, h = 0.7, e = 1e-6;
  for (KernelKind k : {KernelKind::CubicSpline, KernelKind::WendlandC2})
    for (int n = 1; n < 200; ++n) {
      const Real r = 2.0 * h * n / 200.0;
      if (std::fabs(r - h) < 2 * e) continue;  // the cubic's branch point
      Real dw_r, d1, d2;
      kernelValueGradInv(k, r, 2.0 / (hi + hj), 1.0 / r, dw_r);
      const Real fd = (kernelValue(k, r + e, h, d1) - kernelValue(k, r - e, h, d2)) / (2 * e);
      EXPECT_NEAR(dw_r, fd / r, 1e-6 * std::fabs(fd / r) + 1e-9) << r;
    }
}

TEST(SphKernel, LatticeSumsOfConstantAndLinearFields) {
  for (KernelKind k : {KernelKind::CubicSpline, KernelKind::WendlandC2}) {
    const Real h = 1.2;
    Real s0 = 0.0, G[3][3] = {};
    const Real g[3] = {0.3, -1.1, 2.0};  // f = g . x
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        for (int c = -3; c <= 3; ++c) {
          const Real d[3] = {Real(a), Real(b), Real(c)};  // x_j - x_i
          const Real r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
          Real dw;
          s0 += kernelValue(k, r, h, dw);
          if (r == 0.0) continue;
          const Real df = g[0] * d[0] + g[1] * d[1] + g[2] * d[2];
          for (int m = 0; m < 3; ++m) {
            const Real gi = dw * (-d[m]) / r;  // grad_i W: x_i - x_j = -d
            G[m][0] += df * gi;
            Real dwj;
            kernelValue(k, r, h, dwj);
            EXPECT_EQ(gi, -(dwj * d[m] / r));  // grad_j W_ji = -grad_i W_ij
          }
        }
    // 2 %: a lattice at h = 1.2 spacings resolves the kernel to about this (the continuum
    // identities are exact only as h / spacing grows).
    EXPECT_NEAR(s0, 1.0, 0.02) << static_cast<int>(k);
    for (int m = 0; m < 3; ++m)
      EXPECT_NEAR(G[m][0] / g[m], 1.0, 0.02) << static_cast<int>(k) << " component " << m;
  }
}

}  // namespace
}  // namespace ejecta::sph
