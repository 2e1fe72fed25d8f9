/// \file
/// The coefficient of restitution the land mine beds' contact damping gives their soil (issue
/// 16, the method's finding 4): a column of the small bed's sand (inputs/landmine/
/// sand_slug_cor.toml, 432 free SPH particles of the three-spring soil) strikes a rigid plate
/// end-on at 200 m/s through the beds' penalty contact. The method expects COR 0.45-0.55 for dry
/// soil caps at its 10-20 % damping and about 0.25 for saturated sand at 40 %; those figures are
/// the paper's expectations, not measurements seen in a source (../shared/VALIDATION.md §1), so
/// they are reported here and in docs/validation.md, not asserted. What is asserted is physics
/// that holds whatever the soil: a column cannot rebound faster than it arrived, damping only
/// takes rebound away, and no column rebounds more than one grain on the same contact does
/// (the damped oscillator's e = exp(-pi z / sqrt(1 - z^2)), which test_contact checks for a grain
/// to 0.05): the column's own compaction and spreading only lose more.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct Bounce {
  Real cor, inbound, ratio;
};

/// One run of the deck; `grain_at` >= 0: a single particle of the column's spacing in its
/// place, its lower face that far (m) above the plate.
Bounce bounce(Real damping, bool saturated, Real grain_at = -1.0) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/landmine/sand_slug_cor.toml");
  deck.applyOverride("contact.slug_on_plate.damping=" + std::to_string(damping));
  if (saturated) deck.applyOverride("part.slug.material=\"saturated_sand\"");
  if (grain_at >= 0.0) {
    char z[64];
    std::snprintf(z, sizeof z, "%.17g", grain_at);
    deck.applyOverride(std::string("particles.0.min=[-0.0005, -0.0005, ") + z + "]");
    std::snprintf(z, sizeof z, "%.17g", grain_at + 1e-3);
    deck.applyOverride(std::string("particles.0.max=[0.0005, 0.0005, ") + z + "]");
    deck.applyOverride("particles.0.cells=[1, 1, 1]");
  }
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  const auto& probe = solver->contact().probes().at(0);
  return {probe.cor(), probe.inbound, solver->energies().ratio};
}

/// The grain's restitution on a damped linear spring, z the fraction of critical damping.
Real oscillatorCor(Real z) {
  return std::exp(-M_PI * z / std::sqrt(1.0 - z * z));
}

/// A grain's COR over the phase at which it meets the spring: at the beds' stiffness (omega dt
/// = 1, six steps per period) where in a step a grain touches down moves its rebound, so the
/// grain starts at eight heights a step's travel apart over one step (200 m/s x 0.9 us).
struct GrainCor {
  Real mean = 0, min = 1e30, max = -1e30, worst_ratio_error = 0;
};
GrainCor grainCor(Real damping, bool saturated) {
  GrainCor g;
  constexpr int kPhases = 8;
  for (int k = 0; k < kPhases; ++k) {
    const Bounce b = bounce(damping, saturated, 1e-3 + k * 0.18e-3 / kPhases);
    EXPECT_NEAR(b.inbound, -200.0, 1.0) << "no contact before the gap closes";
    g.mean += b.cor / kPhases;
    g.min = std::min(g.min, b.cor), g.max = std::max(g.max, b.cor);
    g.worst_ratio_error = std::max(g.worst_ratio_error, std::abs(b.ratio - 1.0));
  }
  return g;
}

TEST(LandMineCor, DampingSetsAGrainsRestitutionAndTheColumnStagnates) {
  const std::vector<Real> damping = {0, 10, 20, 40};
  struct Row {
    GrainCor grain;
    Bounce column;
  };
  std::vector<Row> dry;
  for (Real d : damping) dry.push_back({grainCor(d, false), bounce(d, false)});
  const Row wet{grainCor(40, true), bounce(40, true)};
  auto print = [](const char* soil, Real d, const Row& r) {
    std::printf(
        "%s sand, damping %g %%: grain COR %.4f (%.4f .. %.4f over the entry phase; oscillator "
        "%.4f), column COR %.4f (inbound %.2f m/s); energy ratios within %.1e / %.5f\n",
        soil, d, r.grain.mean, r.grain.min, r.grain.max, oscillatorCor(d / 100.0), r.column.cor,
        r.column.inbound, r.grain.worst_ratio_error, r.column.ratio);
  };
  for (std::size_t k = 0; k < damping.size(); ++k) print("dry", damping[k], dry[k]);
  print("saturated", 40, wet);

  auto check = [](Real d, const Row& r) {
    SCOPED_TRACE(d);
    EXPECT_NEAR(r.column.inbound, -200.0, 1.0);
    // A lone grain on the penalty spring rebounds, on average over where it meets the spring,
    // as the damped oscillator does. 0.05: test_contact's bound for one elastic grain at a
    // tenth of this stiffness (its entry-phase spread); here the spread of single grains is
    // wider (printed), and the mean over eight phases is what a bed of grains feels.
    EXPECT_NEAR(r.grain.mean, oscillatorCor(d / 100.0), 0.05);
    // The column stagnates (Holloman et al. 2015, ../shared/VALIDATION.md §1: sand striking a
    // plate stagnates): its compaction and spreading take its rebound whatever the contact's
    // damping; 0.1 is a fifth of a grain's COR at the method's 20 %.
    EXPECT_LT(std::abs(r.column.cor), 0.1);
    // Energy: the contact's damping and the soil's compaction are booked, so the balance
    // closes; 1e-2 is the bound the land mine beds hold.
    EXPECT_LT(r.grain.worst_ratio_error, 1e-2);
    EXPECT_NEAR(r.column.ratio, 1.0, 1e-2);
  };
  for (std::size_t k = 0; k < damping.size(); ++k) check(damping[k], dry[k]);
  check(40, wet);
  for (std::size_t k = 1; k < damping.size(); ++k)
    EXPECT_LT(dry[k].grain.mean, dry[k - 1].grain.mean) << "damping takes a grain's rebound away";
}

}  // namespace
}  // namespace ejecta
