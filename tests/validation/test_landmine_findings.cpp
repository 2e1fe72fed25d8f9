/// \file
/// The hybrid method's findings (issue 16), reproduced on the small land mine bed
/// (inputs/landmine/small_flat_plate.toml, a quarter model; impulses are the full plate's, at
/// 100 us). These are orderings the method reports, not matches to a shot: the bed's dimensions
/// are representative (no published shot table is available, ../shared/VALIDATION.md §1). Each
/// margin is well under the measured difference, so that a change of formulation that keeps the
/// finding passes and one that reverses it fails.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct Outcome {
  Real impulse;  ///< N s along z, the full plate's
  Real ratio;    ///< energy ratio
};

Outcome run(const std::string& deck_name, const std::vector<std::string>& overrides) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/landmine/" + deck_name);
  for (const std::string& o : overrides) deck.applyOverride(o);
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  return {4.0 * test::partMomentum(*solver, s, "plate", 2), solver->energies().ratio};
}

#ifndef EJECTA_FINDINGS_SLOW
TEST(LandMineFindings, HybridAgainstAllSphDampingAndTheVPlate) {
  const Outcome hybrid = run("small_flat_plate.toml", {});
  // (1) All-SPH, the method's baseline: every convertible element a particle from t = 0, with
  // plain SPH (LS-DYNA's: CSLH 1.2, no gradient correction).
  const Outcome all_sph =
      run("small_flat_plate.toml",
          {"run.method=\"sph\"", "part.charge.sph.cslh=1.2",
           "part.charge.sph.gradient_correction=false", "part.soil.sph.gradient_correction=false"});
  // (3) Contact damping off (the method's 20 % at NQ = 1 sets the soil's rebound).
  const Outcome undamped = run("small_flat_plate.toml", {"contact.ejecta_on_plate.damping=0"});
  // (5) The 90-degree V-plate with every other setting unchanged.
  const Outcome vee = run("small_v_plate.toml", {});
  std::printf(
      "hybrid %.4f N s (energy ratio %.5f); all-SPH %.4f (%.4f); undamped %.4f (%.5f); "
      "V-plate %.4f (%.5f)\n",
      hybrid.impulse, hybrid.ratio, all_sph.impulse, all_sph.ratio, undamped.impulse,
      undamped.ratio, vee.impulse, vee.ratio);
  // Measured: 4.009 N s; all-SPH 2.129 (-47 %); undamped 4.467 (+11 %); V-plate 1.009 (-75 %)
  // (D-73; before it 3.999; 2.203; 4.465; 1.010; before D-58's contact 3.988; 2.203; 4.468; 1.002)
  // (before D-50's SPH energy fix: 3.954; 1.234; 4.476; 0.990).
  EXPECT_LT(all_sph.impulse, 0.8 * hybrid.impulse) << "(1) all-SPH under-predicts";
  EXPECT_GT(undamped.impulse, 1.05 * hybrid.impulse) << "(3) damping lowers the impulse";
  EXPECT_LT(vee.impulse, 0.8 * hybrid.impulse) << "(5) the V-plate takes less";
  // The hybrid runs: 0.99776, 0.99778, 0.99775 (the charge's burn phase, all FEM, leaves
  // -0.23 % by 5 us); plain all-SPH through the detonation 0.9996 (0.9964 before D-73, 1.013 before
  // D-50).
  for (const Outcome* o : {&hybrid, &undamped, &vee}) EXPECT_NEAR(o->ratio, 1.0, 0.005);
  EXPECT_NEAR(all_sph.ratio, 1.0, 0.03);
}
#endif

#ifdef EJECTA_FINDINGS_SLOW
// (3) at both NQ: with the explosive's energy kept at conversion, the impulse without contact
// damping exceeds the damped one by more at NQ = 1 than at NQ = 2 (the method's 20 % and 10 %
// damping). The settings of the speed-against-error study (perf/speed_vs_error.py: vented gas
// dead below 1/1000 of its density, without which the NQ = 2 runs take several times longer).
// Slow tier: the NQ = 2 bed has eight particles per converted element (about 2 and 4 minutes
// on 2 cores for the damped and the undamped run).
TEST(LandMineFindings, UndampedExcessIsLargerAtNq1ThanAtNq2) {
  const std::vector<std::string> one = {"sph.dead={expansion=1000}"};
  std::vector<std::string> two = one;
  two.push_back("part.soil.conversion={nq = 2, principal_strain = 0.25}");
  two.push_back("part.charge.conversion={nq = 2, failure_time = \"10.5 us\"}");
  auto with = [&](std::vector<std::string> o, const std::string& damping) {
    o.push_back("contact.ejecta_on_plate.damping=" + damping);
    return o;
  };
  const Outcome nq1 = run("small_flat_plate.toml", one);
  const Outcome nq1_free = run("small_flat_plate.toml", with(one, "0"));
  const Outcome nq2 = run("small_flat_plate.toml", with(two, "10"));
  const Outcome nq2_free = run("small_flat_plate.toml", with(two, "0"));
  const Real excess1 = nq1_free.impulse / nq1.impulse - 1.0;
  const Real excess2 = nq2_free.impulse / nq2.impulse - 1.0;
  std::printf(
      "NQ 1: %.4f N s damped 20 %%, %.4f undamped (%+.2f %%); NQ 2: %.4f damped 10 %%, %.4f "
      "undamped (%+.2f %%); energy ratios %.5f %.5f %.5f %.5f\n",
      nq1.impulse, nq1_free.impulse, 100 * excess1, nq2.impulse, nq2_free.impulse, 100 * excess2,
      nq1.ratio, nq1_free.ratio, nq2.ratio, nq2_free.ratio);
  // Measured (the CLI, 2 threads, 9e94b78): NQ 1 3.9417 -> 4.4827 N s (+13.7 %), NQ 2 3.7328 ->
  // 3.9134 (+4.8 %); energy errors 1.8e-3 to 2.2e-3.
  EXPECT_GT(excess2, 0.0) << "(3) damping lowers the NQ = 2 impulse too";
  EXPECT_LT(excess2, excess1) << "(3) the undamped excess is larger at NQ = 1";
  for (const Outcome* o : {&nq1, &nq1_free, &nq2, &nq2_free}) EXPECT_NEAR(o->ratio, 1.0, 0.005);
}
#endif

}  // namespace
}  // namespace ejecta
