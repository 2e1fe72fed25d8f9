/// \file
/// Material point updates: elastic increment, J2 radial return onto a piecewise-linear
/// hardening curve, Cowper-Symonds scaling, Johnson-Cook flow stress and adiabatic heating.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/materials/elastic.hpp"
#include "kernels/materials/j2_plastic.hpp"
#include "kernels/materials/johnson_cook.hpp"

namespace ejecta::materials {
namespace {

constexpr Real kE = 200e9, kNu = 0.3;
constexpr Real kK = kE / (3 * (1 - 2 * kNu)), kG = kE / (2 * (1 + kNu));

StrainIncrement shearIncrement(Real rate, Real dt) {
  StrainIncrement inc{};
  inc.D = math::Sym{{0.2 * rate, -0.1 * rate, 0.05 * rate, rate, 0.3 * rate, -0.2 * rate}};
  inc.W = math::Skew{{0, 0, 0}};
  inc.dt = dt;
  inc.rho = 7850;
  return inc;
}

TEST(Materials, ElasticIncrementIsHookesLaw) {
  ElasticModel m{kK, kG};
  MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, nullptr, 0};
  const StrainIncrement inc = shearIncrement(1.0, 1e-6);
  const Real c = m.update(inc, mp);
  const Real lam = kK - 2 * kG / 3, tr = math::trace(inc.D) * inc.dt;
  EXPECT_NEAR(mp.sigma.c[0], lam * tr + 2 * kG * inc.D.c[0] * inc.dt, 1e-6);
  EXPECT_NEAR(mp.sigma.c[3], 2 * kG * inc.D.c[3] * inc.dt, 1e-6);
  EXPECT_NEAR(c, std::sqrt((kK + 4 * kG / 3) / 7850), 1e-9);
}

J2PlasticModel steel(Real cs_C = 0, Real cs_p = 1) {
  J2PlasticModel m{};
  m.K = kK;
  m.G = kG;
  m.curve.n = 3;
  m.curve.extend = Table::Extend::Slope;
  m.curve.x[0] = 0;
  m.curve.y[0] = 300e6;
  m.curve.x[1] = 0.01;
  m.curve.y[1] = 350e6;
  m.curve.x[2] = 0.1;
  m.curve.y[2] = 400e6;
  m.cs_C = cs_C;
  m.cs_p = cs_p;
  return m;
}

TEST(Materials, J2ReturnLandsOnTheHardeningCurve) {
  const J2PlasticModel m = steel();
  for (Real strain : {0.002, 0.01, 0.05, 0.3}) {  // crosses each segment and extrapolates
    MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, nullptr, 0};
    const StrainIncrement inc = shearIncrement(strain, 1.0);
    const math::Sym trial = elasticTrialStress(mp.sigma, inc, kK, kG);
    m.update(inc, mp);
    Real slope;
    const Real sy = m.curve.eval(mp.eps_p, slope);
    const Real seq = math::vonMises(mp.sigma);
    if (math::vonMises(trial) <= 300e6) {
      EXPECT_EQ(mp.eps_p, 0.0);
      continue;
    }
    EXPECT_NEAR(seq, sy, 1e-9 * sy) << "strain " << strain;  // on the yield surface
    // Consistency of the radial return: sigma_eq,trial - sigma_eq = 3 G d eps_p.
    EXPECT_NEAR(math::vonMises(trial) - seq, 3 * kG * mp.eps_p, 1e-8 * seq);
    // Pressure is untouched by plastic flow (J2 is pressure-independent).
    EXPECT_NEAR(math::trace(mp.sigma), math::trace(trial), 1e-6);
  }
}

TEST(Materials, CowperSymondsScalesTheYieldStress) {
  const Real C = 40.4, p = 5;  // mild-steel constants often quoted for Cowper-Symonds
  const J2PlasticModel m = steel(C, p);
  MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, nullptr, 0};
  const Real rate = 500;
  const StrainIncrement inc = shearIncrement(rate, 0.01 / rate);
  m.update(inc, mp);
  const Real factor = 1 + std::pow(effectiveStrainRate(inc.D) / C, 1 / p);
  Real slope;
  EXPECT_NEAR(math::vonMises(mp.sigma), factor * m.curve.eval(mp.eps_p, slope),
              1e-9 * math::vonMises(mp.sigma));
}

JohnsonCookModel copper() {
  // OFHC copper, Johnson & Cook (1983), ../shared/VALIDATION.md §6.
  const Real E = 124e9, nu = 0.34;
  return JohnsonCookModel{E / (3 * (1 - 2 * nu)),
                          E / (2 * (1 + nu)),
                          90e6,
                          292e6,
                          0.31,
                          0.025,
                          1.09,
                          1356,
                          293,
                          1.0,
                          383,
                          0.9};
}

TEST(Materials, JohnsonCookFlowStressFormula) {
  const JohnsonCookModel m = copper();
  Real slope;
  // Independent evaluation of (A + B ep^n)(1 + C ln rate*)(1 - T*^m).
  const Real ep = 0.2, rate = 1000, T = 500;
  const Real expect = (90e6 + 292e6 * std::pow(0.2, 0.31)) * (1 + 0.025 * std::log(1000.0)) *
                      (1 - std::pow((500.0 - 293) / (1356.0 - 293), 1.09));
  EXPECT_NEAR(m.flowStress(ep, rate, T, slope), expect, 1e-6);
  // Below the reference rate the rate term does not soften; at the melt the strength vanishes.
  EXPECT_NEAR(m.flowStress(ep, 1e-3, 293, slope), 90e6 + 292e6 * std::pow(0.2, 0.31), 1e-6);
  EXPECT_EQ(m.flowStress(ep, rate, 1400, slope), 0.0);
}

TEST(Materials, JohnsonCookReturnAndAdiabaticHeating) {
  const JohnsonCookModel m = copper();
  Real T = 293;
  MaterialPoint mp{math::Sym{{0, 0, 0, 0, 0, 0}}, 0, &T, 0};
  const Real rho = 8960;
  for (int k = 0; k < 50; ++k) {
    StrainIncrement inc = shearIncrement(1e4, 1e-6);
    inc.rho = rho;
    const Real ep0 = mp.eps_p, T0 = T;
    m.update(inc, mp);
    Real slope;
    const Real sy = m.flowStress(mp.eps_p, effectiveStrainRate(inc.D), T0, slope);
    if (mp.eps_p > ep0) {
      EXPECT_NEAR(math::vonMises(mp.sigma), sy, 1e-8 * sy);
      EXPECT_NEAR(T - T0, 0.9 * sy * (mp.eps_p - ep0) / (rho * 383), 1e-10);
    }
  }
  EXPECT_GT(mp.eps_p, 0.1);
  EXPECT_GT(T, 293.0);
}

}  // namespace
}  // namespace ejecta::materials
