/// \file
/// SPH kernels: normalisation, compact support, gradient antisymmetry; particle sums of a
/// constant and of a linear field in the interior of a lattice.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/sph/kernel.hpp"
#include "kernels/sph/sph_update.hpp"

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

// The ellipsoidal h's step (stretchSmoothing): a uniaxial stretch lengthens one semi-axis by
// exactly 1 + dt L_zz; a spin turns the ellipsoid (an axis at 30 degrees from x after the turn
// is the long one; the in-plane lengths grow only by the first-order update's O(dt w)^2 per
// step, exactly as predicted); a compression past hmin scales
// the whole ellipsoid back to h = lo, keeping its shape; the axis ratio is capped.
TEST(SphKernel, EllipsoidalSmoothingFollowsTheVelocityGradient) {
  auto eig = [](const Real S[6], Real w[3]) {
    math::Sym s;
    for (int k = 0; k < 6; ++k) s.c[k] = S[k];
    math::eigenvalues(s, w);
  };
  {  // stretch along z of a 1:1:2 ellipsoid (long along z)
    Real h = 2.0, S[6] = {0.5, 0.5, 1.0, 0, 0, 0};
    const Real L[9] = {0, 0, 0, 0, 0, 0, 0, 0, 100.0};
    stretchSmoothing(L, 1e-3, 0.1, 10.0, 4.0, h, S);
    EXPECT_NEAR(h, 2.0 * 1.1, 1e-14);
    EXPECT_NEAR(S[0] * h, 1.0, 1e-14);
    EXPECT_NEAR(S[2], 1.0, 1e-14);
  }
  {  // spin about z at w for a turn of 30 degrees in n steps, long axis along x
    const int n = 2000;
    const Real w = 1.0, dt = (kPi / 6) / (w * n);
    Real h = 3.0, S[6] = {1.0, 1.0 / 3.0, 1.0 / 3.0, 0, 0, 0};
    const Real L[9] = {0, -w, 0, w, 0, 0, 0, 0, 0};  // v = w e_z x r
    for (int k = 0; k < n; ++k) stretchSmoothing(L, dt, 0.1, 10.0, 4.0, h, S);
    const Real a[3] = {std::cos(kPi / 6), std::sin(kPi / 6), 0.0};
    const Real Sa[3] = {S[0] * a[0] + S[3] * a[1], S[3] * a[0] + S[1] * a[1],
                        S[5] * a[0] + S[4] * a[1]};
    // (each step turns by atan(dt w): n (dt w)^3 / 3 = 1.2e-8 rad short of the turn)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(Sa[c], a[c], 1e-7) << c;
    // (I + dt W) is a turn times sqrt(1 + dt^2 w^2) in its plane: the in-plane axes grow by
    // (1 + dt^2 w^2)^(n/2), the z axis (1/3 of the long one) does not.
    const Real growth = std::pow(1.0 + dt * dt * w * w, 0.5 * n);
    Real e[3];
    eig(S, e);
    EXPECT_NEAR(h, 3.0 * growth, 1e-12);
    EXPECT_NEAR(e[2], 1.0 / (3.0 * growth), 1e-12);
  }
  {  // compression by 5 along x of an ellipsoid with h = 1: held at lo = 0.5, shape kept
    Real h = 1.0, S[6] = {1.0, 0.5, 0.5, 0, 0, 0};
    const Real L[9] = {-800.0, 0, 0, 0, -800.0, 0, 0, 0, -800.0};
    stretchSmoothing(L, 1e-3, 0.5, 10.0, 4.0, h, S);  // I + dt L = 0.2 I
    EXPECT_NEAR(h, 0.5, 1e-14);
    EXPECT_NEAR(S[0], 1.0, 1e-14);
    EXPECT_NEAR(S[1], 0.5, 1e-14);
  }
  {  // a stretch past the axis ratio: the short axes raised to a quarter of the long one
    Real h = 1.0, S[6] = {0.5, 0.5, 1.0, 0, 0, 0};
    const Real L[9] = {0, 0, 0, 0, 0, 0, 0, 0, 3000.0};  // long axis x 4: ratio 8 uncapped
    stretchSmoothing(L, 1e-3, 0.1, 10.0, 4.0, h, S);
    EXPECT_NEAR(h, 4.0, 1e-14);
    EXPECT_NEAR(S[0], 0.25, 1e-14);
    EXPECT_NEAR(S[1], 0.25, 1e-14);
  }
}

}  // namespace
}  // namespace ejecta::sph
