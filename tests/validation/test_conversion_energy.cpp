/// \file
/// The explosive's energy across FEM -> SPH conversion (issue 15; the finding of the hybrid
/// method's paper, its Figures 11 and 13): a C-4 charge buried in sand converts at 10.5 us,
/// at about 8x its initial volume (inputs/verification/charge_in_sand.toml). Ejecta hands each
/// particle its element's specific energy and density, so the internal energy is continuous at
/// the conversion itself for every h rule (checked); what the smoothing length decides is what
/// the particles do next. Measured against the same deck run all-FEM (run.method = "fem"): the
/// charge's internal energy 1 us after conversion, relative to its value just before.
///  - CSLH 1.2 x the undeformed spacing (LS-DYNA's rule at its default): the particles, two
///    undeformed spacings apart with h = 1.2 of one, barely see each other; the run fails
///    2.97 us (nq = 1) and 1.37 us (nq = 2) after the conversion (non-finite particle state).
///  - CSLH 8, 10, 12 (nq = 1): +1.71 / +2.03 / +2.22 % of the pre-conversion value against the
///    all-FEM continuation 1 us after (+4.2 / +5.1 / +5.7 % after 3 us; nq = 2, CSLH 8: +1.53 /
///    +3.55 %): within 3 % at 1 us, the paper's CSLH 8 finding; the particles expand a little
///    slower than the elements, the more so the larger h.
///  - h = "current" (CSLH 1.2 x the spacing of the parent's current volume): -0.11 % (nq = 1),
///    -0.46 % (nq = 2) after 1 us (-2.5 / -4.3 % after 3 us) without any CSLH tuning.
///  - h = "auto" (CSLH 1.2, the ellipsoid of the parent's stretched lattice; the charge's
///    elements are 5:1 at conversion, held to the default axis ratio 4): +1.04 % (nq = 1),
///    +0.05 % (nq = 2) after 1 us (+1.8 / -2.1 % after 3 us).
/// The tolerance, 3 % of the pre-conversion energy 1 us after, is the continuity bound.
/// The histories go to a CSV (scratch) for the plot in docs/figures/ (scripts/
/// plot_conversion_energy.py).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "core/diagnostics/numerical_failure.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"
#include "kernels/math/sym_tensor.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr Real kConversion = 10.5e-6, kEnd = 13.6e-6, kSample = 0.25e-6;

struct Variant {
  std::string name;
  std::vector<std::string> sets;
};

struct History {
  std::vector<Real> t, internal;
  bool failed = false;
  Real failed_at = 0.0;
  Real before = 0.0, after = 0.0;  ///< internal energy either side of the converting step
  Real conversion = 0.0;           ///< kinetic energy removed (J)
  /// h = "auto": the charge particles' mean and largest axis ratio of h just after conversion
  Real aspect_mean = 1.0, aspect_max = 1.0;
};

/// The mean and largest ratio of the longest to the shortest semi-axis of h over the particles
/// of `part` (1 where h is isotropic).
void aspects(const ParticleState& P, Index part, Real& mean, Real& max) {
  mean = max = 1.0;
  if (P.smoothingShape().size() == 0) return;
  Real sum = 0.0;
  Index n = 0;
  for (Index i = 0; i < P.size(); ++i) {
    if (P.part()[i] != part) continue;
    math::Sym S;
    for (int k = 0; k < 6; ++k) S.c[k] = P.smoothingShape()[6 * i + k];
    Real w[3];
    math::eigenvalues(S, w);
    sum += w[0] / w[2], ++n;
    max = std::max(max, w[0] / w[2]);
  }
  if (n > 0) mean = sum / static_cast<Real>(n);
}

History run(const Variant& v) {
  io::Deck deck =
      io::Deck::fromFile(test::sourceDir() + "/inputs/verification/charge_in_sand.toml");
  for (const std::string& s : v.sets) deck.applyOverride(s);
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  const Index charge = 1;
  History h;
  Real next = 0.0;
  try {
    while (solver->time() < kEnd) {
      const Real ie = solver->partSums()[charge].internal;
      const bool converting = solver->time() < kConversion;
      solver->step();
      if (converting && solver->time() >= kConversion) {
        h.before = ie;
        h.after = solver->partSums()[charge].internal;
        aspects(solver->particles(), charge, h.aspect_mean, h.aspect_max);
      }
      if (solver->time() >= next) {
        h.t.push_back(solver->time());
        h.internal.push_back(solver->partSums()[charge].internal);
        next += kSample;
      }
    }
  } catch (const NumericalFailure& e) {
    h.failed = true;
    h.failed_at = solver->time();
  }
  h.conversion = solver->partSums()[charge].conversion;
  return h;
}

/// Internal energy at time t by linear interpolation of the samples.
Real at(const History& h, Real t) {
  for (std::size_t k = 1; k < h.t.size(); ++k)
    if (h.t[k] >= t) {
      const Real w = (t - h.t[k - 1]) / (h.t[k] - h.t[k - 1]);
      return (1 - w) * h.internal[k - 1] + w * h.internal[k];
    }
  return h.internal.back();
}

TEST(ConversionEnergy, SmoothingLengthDecidesWhatTheParticlesDoNext) {
  const std::vector<Variant> variants = {
      {"fem", {"run.method=\"fem\""}},
      {"nq1_cslh1.2", {}},
      {"nq1_cslh8", {"part.charge.sph.cslh=8"}},
      {"nq1_cslh10", {"part.charge.sph.cslh=10"}},
      {"nq1_cslh12", {"part.charge.sph.cslh=12"}},
      {"nq1_current", {"part.charge.conversion.h=\"current\""}},
      {"nq2_cslh1.2", {"part.charge.conversion.nq=2"}},
      {"nq2_cslh8", {"part.charge.conversion.nq=2", "part.charge.sph.cslh=8"}},
      {"nq2_current", {"part.charge.conversion.nq=2", "part.charge.conversion.h=\"current\""}},
      {"nq1_auto", {"part.charge.conversion.h=\"auto\""}},
      {"nq2_auto", {"part.charge.conversion.nq=2", "part.charge.conversion.h=\"auto\""}}};
  std::map<std::string, History> out;
  for (const Variant& v : variants) out[v.name] = run(v);
  const History& fem = out["fem"];
  ASSERT_FALSE(fem.failed);
  const Real t1 = kConversion + 1e-6;
  std::ofstream csv(test::scratchPath("conversion_energy.csv"));
  csv << "variant,time_s,charge_internal_energy_J\n";
  for (const Variant& v : variants) {
    const History& h = out[v.name];
    for (std::size_t k = 0; k < h.t.size(); ++k)
      csv << v.name << ',' << h.t[k] << ',' << h.internal[k] << '\n';
    if (v.name == "fem") continue;
    // Continuous at the conversion itself, whatever the rule: the particles take the elements'
    // specific energy and mass (the step's own work is the only change: < 1 % here).
    EXPECT_NEAR(h.after, h.before, 0.01 * h.before) << v.name;
    if (h.failed) {
      std::printf(
          "%-12s  failed at t = %.3f us (%.2f us after conversion); conversion energy "
          "%.1f J\n",
          v.name.c_str(), 1e6 * h.failed_at, 1e6 * (h.failed_at - kConversion), h.conversion);
      continue;
    }
    const Real dev1 = (at(h, t1) - at(fem, t1)) / h.before;
    const Real dev3 = (at(h, kEnd - 0.1e-6) - at(fem, kEnd - 0.1e-6)) / h.before;
    std::printf(
        "%-12s  IE before %.1f J; after 1 us %+.2f %% of it against all-FEM, after 3 us "
        "%+.2f %%; conversion energy %.1f J; h axis ratio mean %.2f, largest %.2f\n",
        v.name.c_str(), h.before, 100 * dev1, 100 * dev3, h.conversion, h.aspect_mean,
        h.aspect_max);
    if (v.name.find("cslh1.2") == std::string::npos) {
      EXPECT_LT(std::fabs(dev1), 0.03) << v.name;
    }
  }
  // LS-DYNA's rule at its default CSLH does not survive an explosive converted at 8x volume.
  EXPECT_TRUE(out["nq1_cslh1.2"].failed);
  EXPECT_TRUE(out["nq2_cslh1.2"].failed);
  for (const char* name : {"nq1_cslh8", "nq1_cslh10", "nq1_cslh12", "nq1_current", "nq2_cslh8",
                           "nq2_current", "nq1_auto", "nq2_auto"})
    EXPECT_FALSE(out[name].failed) << name;
}

}  // namespace
}  // namespace ejecta
