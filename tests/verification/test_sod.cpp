/// \file
/// Sod shock tube (Toro; VALIDATION.md section 5) in a 3-D SPH slab, periodic across the tube
/// and particles held to motion along it: ideal gas through the linear polynomial EOS, equal
/// particle masses (the right gas at twice the spacing). L1 errors of density, velocity and
/// pressure at t = 0.2 at two resolutions, and the shock and contact positions.
///
/// The L1 error is the particle quadrature of the integral of |f_h - f| over [0, 1]: each
/// particle stands for its own length V_p / A of the tube (A the periodic cross-section), so
/// the measure resolves what the particles carry at any resolution. The 0.01-bin averages are
/// printed too but not asserted: a fixed bin that straddles a discontinuity compares the
/// particles on one side with the exact value on the other (up to jump x bin = 0.0016 per
/// discontinuity, whatever the resolution), so that measure has a floor and moves with where
/// the contact lands in its bin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr Real kGamma = 1.4;
/// Particles of the left gas across each periodic axis: the period must exceed twice the
/// largest interaction radius (right gas: 2 h + skin = 6.5 dx).
constexpr int kLateral = 14;

/// Exact solution at t = 0.2 (diaphragm at 0.5): star state and wave positions from
/// VALIDATION.md section 5 [seen / derived]; the fan is the centred rarefaction.
struct Exact {
  Real rho, u, p;
};
Exact sodExact(Real x) {
  const Real t = 0.2, x0 = 0.5;
  const Real pL = 1.0, rL = 1.0, pR = 0.1, rR = 0.125;
  const Real ps = 0.30313, us = 0.92745, rsL = 0.42632, rsR = 0.26557;
  const Real head = 0.2634, tail = 0.4859, contact = 0.6855, shock = 0.8504;
  if (x < head) return {rL, 0.0, pL};
  if (x < tail) {
    const Real cL = std::sqrt(kGamma * pL / rL);
    const Real u = 2.0 / (kGamma + 1.0) * (cL + (x - x0) / t);
    const Real c = cL - 0.5 * (kGamma - 1.0) * u;
    const Real rho = rL * std::pow(c / cL, 2.0 / (kGamma - 1.0));
    return {rho, u, pL * std::pow(rho / rL, kGamma)};
  }
  if (x < contact) return {rsL, us, ps};
  if (x < shock) return {rsR, us, ps};
  return {rR, 0.0, pR};
}

std::string sodDeck(int cells_per_unit) {
  const Real dx = 1.0 / cells_per_unit;
  const int nyz = kLateral;
  std::ostringstream d;
  d.precision(17);
  auto gas = [&](const char* name, Real rho, Real e0) {
    d << "[[material]]\nname = \"" << name << "\"\nmodel = \"null\"\ndensity = " << rho
      << "\ninitial_energy = " << e0
      << "\neos = { model = \"linear_polynomial\", C4 = 0.4, C5 = 0.4 }\n";
  };
  d << "[run]\nend_time = 0.2\n[output]\nhistory_interval = 0.01\n"
    << "[sph]\nperiodic = { y = [0, " << nyz * dx << "], z = [0, " << nyz * dx << "] }\n";
  gas("left_gas", 1.0, 1.0 / (kGamma - 1.0));
  gas("right_gas", 0.125, 0.1 / (kGamma - 1.0));
  // Default CSLH 1.2. Particles held to motion along the tube grow h with their 1-D volume
  // change, so h / dx stays 1.2 through the rarefaction; HMIN = 1 because the lateral lattice
  // spacing never shrinks (the shocked gas compresses only along the tube).
  d << "[[part]]\nname = \"left\"\nmaterial = \"left_gas\"\nsph = { hmin = 1.0 }\n"
    << "[[part]]\nname = \"right\"\nmaterial = \"right_gas\"\nsph = { hmin = 1.0 }\n";
  // The tube runs from -0.2 to 1.2, closed by 4 held layers at each end (no gas runs into
  // vacuum); no wave reaches them by t = 0.2.
  auto block = [&](const char* part, Real x0, Real x1, Real spacing, int ny, const char* fix) {
    d << "[[particles]]\npart = \"" << part << "\"\ngenerator = \"box\"\nmin = [" << x0
      << ", 0, 0]\nmax = [" << x1 << ", " << nyz * dx << ", " << nyz * dx << "]\ncells = ["
      << std::lround((x1 - x0) / spacing) << ", " << ny << ", " << ny << "]\nfix = " << fix << "\n";
  };
  const char* held = "[\"x\", \"y\", \"z\"]";
  const char* along = "[\"y\", \"z\"]";
  block("left", -0.2, -0.2 + 4 * dx, dx, nyz, held);
  block("left", -0.2 + 4 * dx, 0.5, dx, nyz, along);
  block("right", 0.5, 1.2 - 8 * dx, 2 * dx, nyz / 2, along);
  block("right", 1.2 - 8 * dx, 1.2, 2 * dx, nyz / 2, held);
  return d.str();
}

struct SodResult {
  Real l1_rho, l1_u, l1_p;     ///< particle quadrature
  Real bin_rho, bin_u, bin_p;  ///< 0.01-bin averages against the bin centres
  Real l1_fan_rho;             ///< density L1 over the rarefaction fan only, [0.2634, 0.4859]
  Real shock, contact;
};

SodResult runSod(int cells_per_unit) {
  const scene::Scene s = test::sceneFromString(sodDeck(cells_per_unit));
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  const ParticleState& P = solver->particles();
  // Bins of 0.01 over [0, 1], averaging the particles in each.
  constexpr int kBins = 100;
  std::vector<Real> rho(kBins, 0), u(kBins, 0), p(kBins, 0);
  std::vector<int> n(kBins, 0);
  for (Index i = 0; i < P.size(); ++i) {
    const Real x = P.position()[3 * i];
    if (x < 0.0 || x >= 1.0) continue;
    const int b = static_cast<int>(x * kBins);
    rho[b] += P.density()[i];
    u[b] += P.velocity()[3 * i];
    const Real* sg = &P.stress()[6 * i];
    p[b] += -(sg[0] + sg[1] + sg[2]) / 3.0;
    ++n[b];
  }
  SodResult r{0, 0, 0, 0, 0, 0, 0, -1, -1};
  const Real side = Real(kLateral) / cells_per_unit;
  const Real section = side * side;  // A
  for (Index i = 0; i < P.size(); ++i) {
    const Real x = P.position()[3 * i];
    if (x < 0.0 || x >= 1.0) continue;
    const Exact e = sodExact(x);
    const Real* sg = &P.stress()[6 * i];
    const Real w = P.mass()[i] / P.density()[i] / section;  // the particle's length
    r.l1_rho += w * std::fabs(P.density()[i] - e.rho);
    r.l1_u += w * std::fabs(P.velocity()[3 * i] - e.u);
    r.l1_p += w * std::fabs(-(sg[0] + sg[1] + sg[2]) / 3.0 - e.p);
    if (x > 0.2634 && x < 0.4859) r.l1_fan_rho += w * std::fabs(P.density()[i] - e.rho);
  }
  if (std::getenv("SOD_PROFILE"))
    for (int b = 0; b < kBins; ++b)
      if (n[b] > 0)
        std::printf("%.3f %.4f %.4f %.4f | %.4f %.4f %.4f\n", (b + 0.5) / kBins, rho[b] / n[b],
                    u[b] / n[b], p[b] / n[b], sodExact((b + 0.5) / kBins).rho,
                    sodExact((b + 0.5) / kBins).u, sodExact((b + 0.5) / kBins).p);
  for (int b = 0; b < kBins; ++b) {
    if (n[b] == 0) continue;
    const Real xc = (b + 0.5) / kBins;
    const Exact e = sodExact(xc);
    r.bin_rho += std::fabs(rho[b] / n[b] - e.rho) / kBins;
    r.bin_u += std::fabs(u[b] / n[b] - e.u) / kBins;
    r.bin_p += std::fabs(p[b] / n[b] - e.p) / kBins;
  }
  // Shock: last bin (from the right) whose density exceeds the midpoint of the jump; contact:
  // last bin left of the shock above the midpoint of the contact jump.
  const Real shock_level = 0.5 * (0.26557 + 0.125), contact_level = 0.5 * (0.42632 + 0.26557);
  // Crossing positions interpolated between the centres of adjacent non-empty bins.
  auto crossing = [&](int from, Real level) {
    int right = -1;
    for (int b = from; b >= 0; --b) {
      if (n[b] == 0) continue;
      if (rho[b] / n[b] > level && right >= 0) {
        const Real r0 = rho[b] / n[b], r1 = rho[right] / n[right];
        const Real x0 = (b + 0.5) / kBins, x1 = (right + 0.5) / kBins;
        return x0 + (r0 - level) / (r0 - r1) * (x1 - x0);
      }
      right = b;
    }
    return Real(-1);
  };
  r.shock = crossing(kBins - 1, shock_level);
  r.contact = crossing(static_cast<int>(r.shock * kBins) - 1, contact_level);
  return r;
}

TEST(Sod, ShockTubeConvergesToTheExactSolution) {
  if (const char* res = std::getenv("SOD_PROFILE")) {  // diagnostics: one profile, no checks
    runSod(std::atoi(res));
    return;
  }
  // Fast tier: dx = 1/50 and 1/100; the slow tier (test_sod_slow) repeats the checks at 1/100
  // and 1/200.
#if defined(EJECTA_SOD_SLOW)
  const int n_coarse = 100;
#else
  const int n_coarse = 50;
#endif
  const SodResult coarse = runSod(n_coarse);
  const SodResult fine = runSod(2 * n_coarse);
  for (const auto& [n, r] : {std::pair{n_coarse, coarse}, std::pair{2 * n_coarse, fine}})
    std::printf(
        "Sod dx = 1/%d: L1 rho %.4f u %.4f p %.4f (fan rho %.4f; 0.01 bins: %.4f %.4f %.4f); shock "
        "%.4f (0.8504), contact %.4f (0.6855)\n",
        n, r.l1_rho, r.l1_u, r.l1_p, r.l1_fan_rho, r.bin_rho, r.bin_u, r.bin_p, r.shock, r.contact);
  // Halving the spacing must cut every L1 error by at least 20 % (observed order >= 0.32).
  // Measured 0.63, 0.55, 0.59 (1/50 -> 1/100) and 0.68, 0.57, 0.68 (1/100 -> 1/200) for
  // density, velocity, pressure (order 0.6-0.8): a scheme with
  // first-order errors at its discontinuities converges there at order 1/2 to 1 in L1, and the
  // contact's start-up layer (a fixed number of particles) at order 1.
  EXPECT_LT(fine.l1_rho, 0.8 * coarse.l1_rho);
  EXPECT_LT(fine.l1_u, 0.8 * coarse.l1_u);
  EXPECT_LT(fine.l1_p, 0.8 * coarse.l1_p);
  // 2 % of the tube length: the bound (the bins are 1 %).
  for (const SodResult& r : {coarse, fine}) {
    EXPECT_NEAR(r.shock, 0.8504, 0.02);
    EXPECT_NEAR(r.contact, 0.6855, 0.02);
  }
}

}  // namespace
}  // namespace ejecta
