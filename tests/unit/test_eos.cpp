/// \file
/// Equations of state and the hydrodynamic material updates at one material point: JWL CJ state
/// against the handbook, sound speeds against isentropic finite differences, the implicit energy
/// update against the exact ideal-gas isentrope, the compaction load/unload/reload cycle, the
/// pressure-dependent strength, and programmed burn.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "kernels/materials/eos.hpp"
#include "kernels/materials/high_explosive.hpp"
#include "kernels/materials/null_eos.hpp"
#include "kernels/materials/soil.hpp"

namespace ejecta::materials {
namespace {

struct JwlCase {
  const char* name;
  Real rho0, A, B, R1, R2, omega, E0, D, P_cj;
};
// ../shared/VALIDATION.md section 3 (LLNL Explosives Handbook) [seen].
const JwlCase kJwl[] = {
    {"TNT", 1630, 373.8e9, 3.747e9, 4.15, 0.90, 0.35, 6.0e9, 6930, 21.0e9},
    {"C-4", 1601, 609.77e9, 12.95e9, 4.5, 1.4, 0.25, 9.0e9, 8193, 28.0e9},
    {"Comp B", 1717, 524.2e9, 7.678e9, 4.2, 1.1, 0.34, 8.5e9, 7980, 29.5e9},
};

/// Products Hugoniot centred on the unreacted state (V = 1, p = 0, E = E0):
/// E - E0 = p (1 - V) / 2 with p = A(V) + w E / V, solved for p.
Real jwlHugoniot(const JwlEos& j, Real E0, Real V) {
  const EosCoefficients k = j.coefficients(V, nullptr);
  return (k.A + k.B * E0) / (1.0 - 0.5 * k.B * (1.0 - V));
}

// The CJ state is where the Rayleigh line p = rho0 D^2 (1 - V) touches the products Hugoniot:
// the minimum over V of D^2(V) = p_H(V) / (rho0 (1 - V)). Golden-section search on V.
TEST(Jwl, ChapmanJouguetStateMatchesTheHandbook) {
  for (const JwlCase& c : kJwl) {
    const JwlEos j{c.A, c.B, c.R1, c.R2, c.omega};
    auto d2 = [&](Real V) { return jwlHugoniot(j, c.E0, V) / (c.rho0 * (1.0 - V)); };
    Real lo = 0.5, hi = 0.95;
    const Real g = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 200; ++it) {
      const Real a = hi - g * (hi - lo), b = lo + g * (hi - lo);
      if (d2(a) < d2(b))
        hi = b;
      else
        lo = a;
    }
    const Real V = 0.5 * (lo + hi);
    const Real D = std::sqrt(d2(V)), P = jwlHugoniot(j, c.E0, V);
    // 0.5 %: the bound; the handbook's constants are fitted to D and P_CJ to ~3 digits.
    EXPECT_NEAR(D / c.D, 1.0, 5e-3) << c.name << " D = " << D;
    EXPECT_NEAR(P / c.P_cj, 1.0, 5e-3) << c.name << " P_CJ = " << P;
  }
}

/// c^2 = dp/drho along the isentrope de = (p / rho^2) drho, by central differences.
template <class Eos>
Real isentropicSoundSpeedFd(const Eos& eos, Real rho0, Real rho, Real e) {
  auto p = [&](Real r, Real en) {
    const EosCoefficients k = eos.coefficients(rho0 / r, nullptr);
    return k.A + k.B * rho0 * en;
  };
  const Real h = 1e-5 * rho;
  const Real p0 = p(rho, e);
  const Real de = p0 / (rho * rho) * h;
  return std::sqrt((p(rho + h, e + de) - p(rho - h, e - de)) / (2.0 * h));
}

template <class Eos>
Real formulaSoundSpeed(const Eos& eos, Real rho0, Real rho, Real e) {
  const Real V = rho0 / rho;
  const EosCoefficients k = eos.coefficients(V, nullptr);
  return eosSoundSpeed(k, 1.0, V, rho, rho0, e, k.A + k.B * rho0 * e, 0.0);
}

TEST(Eos, SoundSpeedsMatchIsentropicDifferences) {
  // Water, Grueneisen (VALIDATION.md section 4), compressed and in tension.
  const GruneisenEos water{1000, 1500, 1.75, 0, 0, 0.28, 0};
  // (Not at rho0 itself: the branches meet there with different curvature, which the central
  // difference would straddle.)
  for (Real rho : {900.0, 1010.0, 1100.0, 1300.0})
    EXPECT_NEAR(
        formulaSoundSpeed(water, 1000, rho, 1e5) / isentropicSoundSpeedFd(water, 1000, rho, 1e5),
        1.0, 1e-6)
        << rho;
  // The same with a nonzero volume coefficient a and S2, S3 (all the derivative terms).
  const GruneisenEos general{1000, 1500, 1.9, -0.2, 0.05, 0.5, 0.3};
  for (Real rho : {1050.0, 1300.0})
    EXPECT_NEAR(formulaSoundSpeed(general, 1000, rho, 2e5) /
                    isentropicSoundSpeedFd(general, 1000, rho, 2e5),
                1.0, 1e-6);
  // Water as a linear polynomial (VALIDATION.md section 4).
  const LinearPolynomialEos poly{{0, 2.19e9, 9.224e9, 8.767e9, 0.4934, 0.4934, 1.3937}};
  for (Real rho : {950.0, 1100.0})
    EXPECT_NEAR(
        formulaSoundSpeed(poly, 1000, rho, 1e5) / isentropicSoundSpeedFd(poly, 1000, rho, 1e5), 1.0,
        1e-6);
  // C-4 products.
  const JwlCase& c = kJwl[1];
  const JwlEos jwl{c.A, c.B, c.R1, c.R2, c.omega};
  for (Real V : {0.75, 1.0, 2.0, 8.0}) {
    const Real rho = c.rho0 / V, e = c.E0 / c.rho0 / V;
    EXPECT_NEAR(
        formulaSoundSpeed(jwl, c.rho0, rho, e) / isentropicSoundSpeedFd(jwl, c.rho0, rho, e), 1.0,
        1e-6)
        << V;
  }
  // Ideal gas, gamma = 1.4: c = sqrt(gamma p / rho).
  const LinearPolynomialEos gas{{0, 0, 0, 0, 0.4, 0.4, 0}};
  EXPECT_NEAR(formulaSoundSpeed(gas, 1.0, 1.0, 2.5), std::sqrt(1.4 * 1.0 / 1.0), 1e-12);
}

// Uniform compression of an ideal gas in many small steps: the implicit trapezoidal energy update
// follows p rho^-gamma = const (the exact adiabat) to second order in the step.
TEST(Eos, IdealGasCompressionFollowsTheAdiabat) {
  const Real gamma = 1.4, rho0 = 1.0, e0 = 2.5;  // p0 = 1
  NullModel<LinearPolynomialEos> gas{
      {{0, 0, 0, 0, gamma - 1, gamma - 1, 0}}, rho0, -std::numeric_limits<Real>::infinity(), 1e-3};
  MaterialPoint mp{math::Sym{{-1, -1, -1, 0, 0, 0}}, 0, nullptr, e0};
  // Volume V(t) = exp(-r t): tr D = -r, specific volume v = V / rho0.
  const Real r = 1.0, dt = 1e-3;
  Real t = 0.0;
  for (int n = 0; n < 1000; ++n) {
    StrainIncrement inc{};
    inc.D = math::Sym{{-r / 3, -r / 3, -r / 3, 0, 0, 0}};
    inc.dt = dt;
    const Real v_mid = std::exp(-r * (t + 0.5 * dt)) / rho0;
    t += dt;
    inc.rho = rho0 * std::exp(r * t);
    inc.vdt = v_mid * dt;
    gas.update(inc, mp);
  }
  const Real rho = rho0 * std::exp(r * t);
  const Real p_exact = std::pow(rho / rho0, gamma);
  // 1e-6: the trapezoidal rule's error at this step, (r dt)^2 ~ 1e-6 relative over the run.
  EXPECT_NEAR(-mp.sigma.c[0] / p_exact, 1.0, 1e-6);
}

/// Soil with a three-point curve, for the cycle and strength tests.
SoilModel testSoil(Real nu = 0.25) {
  SoilModel s{};
  s.eos.pressure = {3, Table::Extend::Slope, {0, 0.1, 0.3}, {0, 10e6, 100e6}};
  s.eos.bulk = {3, Table::Extend::Hold, {0, 0.1, 0.3}, {200e6, 1e9, 3e9}};
  s.eos.gamma.n = 0;
  s.yield = {3, Table::Extend::Hold, {0, 10e6, 50e6}, {0.1e6, 8e6, 20e6}};
  s.G = 0;
  s.nu = nu;
  s.rho0 = 1700;
  s.p_min = -0.0;
  s.c_floor = 1.0;
  return s;
}

/// Applies volumetric strain rate so that x = -ln V goes to x_target in one step.
Real driveTo(const SoilModel& s, MaterialPoint& mp, Real& x, Real x_target, Real shear = 0.0) {
  const Real dt = 1e-6;
  const Real trD = -(x_target - x) / dt;
  StrainIncrement inc{};
  inc.D = math::Sym{{trD / 3, trD / 3, trD / 3, shear, 0, 0}};
  inc.dt = dt;
  x = x_target;
  inc.rho = s.rho0 * std::exp(x);
  inc.vdt = dt / inc.rho;
  return s.update(inc, mp);
}

TEST(Soil, LoadUnloadReloadFollowsCurveModulusAndRejoins) {
  const SoilModel s = testSoil();
  Real hist[1] = {0.0};
  MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, hist, 0};
  Real x = 0.0;
  auto p = [&] { return pressureOf(mp.sigma); };
  // Loading along P(x).
  for (Real xt : {0.05, 0.1, 0.2}) {
    driveTo(s, mp, x, xt);
    EXPECT_NEAR(p(), s.eos.pressure.eval(xt), 1e-6 * 100e6) << xt;
  }
  const Real p_max = p();  // at x = 0.2: 55 MPa; K(0.2) = 2 GPa
  // Unloading along K(x_max) from the most compacted state.
  driveTo(s, mp, x, 0.19);
  EXPECT_NEAR(p(), p_max - 2e9 * 0.01, 1e-6 * 100e6);
  // Tension cutoff (cohesionless): p stops at 0 and the deviator vanishes.
  driveTo(s, mp, x, 0.1, 1e3);
  EXPECT_NEAR(p(), 0.0, 1e-9);
  EXPECT_EQ(math::vonMises(mp.sigma), 0.0);
  // Reloading follows the same line back up, then rejoins the loading curve past x_max.
  driveTo(s, mp, x, 0.195);
  EXPECT_NEAR(p(), p_max - 2e9 * 0.005, 1e-6 * 100e6);
  driveTo(s, mp, x, 0.25);
  EXPECT_NEAR(p(), s.eos.pressure.eval(0.25), 1e-6 * 100e6);
  EXPECT_NEAR(hist[0], 0.25, 1e-15);
}

// Soil expanded far below its reference density (grains apart, at the tension cutoff): the
// sound speed stays that of the reference state instead of growing as 1/rho. Regression: SPH
// soil ejecta at 1/4000 of their density had c = 7e5 m/s and stopped a land mine run at the step
// floor.
TEST(Soil, SeparatedGrainsKeepTheReferenceSoundSpeed) {
  const SoilModel s = testSoil();
  Real hist[1] = {0.0};
  MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, hist, 0};
  Real x = 0.0;
  const Real c_ref = driveTo(s, mp, x, 0.0);
  // sqrt((K + 4 G / 3) / rho0) with K = 200 MPa, nu = 0.25 (G = 0.6 K).
  EXPECT_NEAR(c_ref, std::sqrt((200e6 + 0.8 * 200e6) / 1700.0), 1e-6 * c_ref);
  for (Real xt : {-0.5, -3.0, -8.3}) {  // 1.6x, 20x, 4000x the reference volume
    const Real c = driveTo(s, mp, x, xt);
    EXPECT_NEAR(pressureOf(mp.sigma), 0.0, 1e-9);
    EXPECT_NEAR(c, c_ref, 1e-9 * c_ref) << xt;
  }
}

// Triaxial-style path: compress to a confining pressure, then shear at constant volume. The
// deviatoric stress grows elastically and then stays on sigma_y(p), for pressures on the friction
// branch and on the plateau.
TEST(Soil, ShearAtConstantPressureStaysOnTheYieldCurve) {
  const SoilModel s = testSoil();
  for (Real x_conf : {0.03, 0.1, 0.25}) {
    Real hist[1] = {0.0};
    MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, hist, 0};
    Real x = 0.0;
    driveTo(s, mp, x, x_conf);
    const Real p = pressureOf(mp.sigma);
    const Real sy = s.yield.eval(p);
    Real seq_prev = 0.0;
    bool yielded = false;
    for (int n = 0; n < 400; ++n) {
      driveTo(s, mp, x, x, 20.0);  // shear 2e-5 per step
      const Real seq = math::vonMises(mp.sigma);
      EXPECT_LE(seq, sy * (1 + 1e-12));
      if (seq < sy * (1 - 1e-12)) {
        EXPECT_GT(seq, seq_prev);  // elastic branch: still rising
      } else {
        yielded = true;
      }
      seq_prev = seq;
      EXPECT_NEAR(pressureOf(mp.sigma), p, 1e-9 * p);  // shear does not change the pressure
    }
    EXPECT_TRUE(yielded) << x_conf;
    EXPECT_NEAR(math::vonMises(mp.sigma) / sy, 1.0, 1e-12) << x_conf;
    EXPECT_GT(mp.eps_p, 0.0);
  }
}

// Programmed burn: unlit explosive carries no pressure; F rises linearly from the lighting time
// over 1.5 l / D; a fully burnt element at V = 1 has p_JWL(1, E0).
TEST(HighExplosive, ProgrammedBurnFraction) {
  const JwlCase& c = kJwl[1];
  HighExplosiveModel he{
      {c.A, c.B, c.R1, c.R2, c.omega},     c.rho0, c.D, 1.0 - c.P_cj / (c.rho0 * c.D * c.D),
      HighExplosiveModel::kProgrammedBeta, 1.0};
  Real hist[2] = {1e-6, 0.0};
  const Real l = 1e-3;
  MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, hist, c.E0 / c.rho0};
  StrainIncrement inc{};
  inc.rho = c.rho0;
  inc.length = l;
  inc.time = 0.5e-6;
  he.update(inc, mp);
  EXPECT_EQ(pressureOf(mp.sigma), 0.0);
  const Real t_burn = 1.5 * l / c.D;
  inc.time = 1e-6 + 0.5 * t_burn;
  he.update(inc, mp);
  EXPECT_NEAR(hist[1], 0.5, 1e-12);
  const Real p_full = he.jwl.pressure(1.0, c.E0);
  EXPECT_NEAR(pressureOf(mp.sigma), 0.5 * p_full, 1e-6 * p_full);
  inc.time = 1e-6 + 2 * t_burn;
  he.update(inc, mp);
  EXPECT_EQ(hist[1], 1.0);
  EXPECT_NEAR(pressureOf(mp.sigma), p_full, 1e-9 * p_full);
  // Beta burn: compression to the CJ volume burns an unlit element completely.
  Real hist2[2] = {std::numeric_limits<Real>::infinity(), 0.0};
  MaterialPoint mp2{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, hist2, c.E0 / c.rho0};
  inc.rho = c.rho0 / he.V_cj;
  he.update(inc, mp2);
  EXPECT_NEAR(hist2[1], 1.0, 1e-12);
}

}  // namespace
}  // namespace ejecta::materials
