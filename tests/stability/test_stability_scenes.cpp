/// \file
/// Issue 16's stability cases on the land mine scenes' hard corners (slow tier): the coarsest
/// bed, sand at 2 km/s onto a thin plate, a particle with no neighbours, a bed run ten times
/// longer than its event, and all-SPH at NQ = 3. Each run must end at its end time with finite
/// energies (checked every 20 cycles, so a NaN is caught where it appears) and an energy ratio
/// within the band stated at the case; a run that cannot go on must stop with a
/// NumericalFailure naming what failed (exit code 3 from the CLI, tests/stability/
/// test_inversion.cpp). The inversion hard case itself is test_inversion (fast tier).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct Outcome {
  Real ratio = 0, time = 0, total = 0;
  std::int64_t cycles = 0;
};

/// Runs to the end, failing the test at the first cycle whose energies are not finite.
Outcome runChecked(driver::Solver& solver) {
  while (!solver.done()) {
    solver.step();
    if (solver.cycle() % 20 == 0) {
      const auto e = solver.energies();
      if (!std::isfinite(e.total) || !std::isfinite(e.kinetic) || !std::isfinite(e.internal)) {
        ADD_FAILURE() << "non-finite energy at cycle " << solver.cycle()
                      << ", t = " << solver.time();
        break;
      }
    }
  }
  const auto e = solver.energies();
  return {e.ratio, solver.time(), e.total, solver.cycle()};
}

Outcome runDeck(const std::string& path, const std::vector<std::string>& overrides) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/" + path);
  for (const auto& o : overrides) deck.applyOverride(o);
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  const Outcome r = runChecked(*solver);
  std::printf("%s: %lld cycles to t = %.4e s, energy ratio %.6f\n", path.c_str(),
              static_cast<long long>(r.cycles), r.time, r.ratio);
  return r;
}

const char* kBed = "inputs/landmine/small_flat_plate.toml";
const std::vector<std::string> kFast = {
    "particles.0.velocity=[\"0 m/s\", \"0 m/s\", \"-2000 m/s\"]", "run.end_time=\"10 us\""};

struct CliRun {
  test::CliResult cli;
  nlohmann::json summary;  ///< null where the run wrote none
  std::filesystem::path out;
};

/// contact_plate.toml's sand block at 2 km/s (kFast) through the CLI, with more overrides.
CliRun runPlateAt2kms(const std::string& tag, const std::vector<std::string>& extra) {
  namespace fs = std::filesystem;
  CliRun r;
  r.out = test::scratchPath(tag);
  fs::remove_all(r.out);
  std::vector<std::string> args = {"run",
                                   test::sourceDir() + "/inputs/verification/contact_plate.toml",
                                   "--out", r.out.string(), "--quiet"};
  for (const std::string& o : kFast) args.insert(args.end(), {"--set", o});
  for (const std::string& o : extra) args.insert(args.end(), {"--set", o});
  r.cli = test::runCli(args);
  if (std::ifstream in(r.out / "summary.json"); in) r.summary = nlohmann::json::parse(in);
  return r;
}

// The coarsest bed the generator allows for this charge: 8 mm core cells (one element through
// the charge's height, one through the cap, the charge's radius one cell). The explosive's
// particles (CSLH 8: h = 64 mm, 2 000 kg/m^3 expanded to ~200) meet soil particles with h of
// 10 mm: the scenes' largest density and h ratios at the coarsest spacing. Band 1 %: the
// 4 mm deck ends at 0.9977 (the burn phase's -0.23 %).
TEST(StabilityScenes, CoarsestLandMineBed) {
  const Outcome r = runDeck(kBed, {"mesh.1.core_size=\"8 mm\"", "mesh.1.max_size=\"16 mm\"",
                                   "mesh.1.core_half_width=\"24 mm\"", "mesh.0.cells=[8, 8, 1]"});
  EXPECT_NEAR(r.time, 100e-6, 1e-12);
  EXPECT_NEAR(r.ratio, 1.0, 0.01);
}

// Sand particles at 2 km/s onto the clamped 2 mm steel plate (contact_plate.toml's block,
// 300 m/s there): the contact's step limit and stiffness at 7x the speed. Until D-75 a plate
// element inverted at 9.5 us and the run stopped with a NumericalFailure naming it. With the
// contact's rest depth (a spring is compressed only by motion) the plate folds (16 elements
// with a negative corner Jacobian by 6 us) but none inverts, and the run reaches its 10 us
// with the balance held (measured: energy ratio 1.000010, no slave punched through, the sand
// giving the plate 4.86 N s). Band 1 %: the 300 m/s deck ends within 0.6 %.
TEST(StabilityScenes, SandAt2kmPerSecondOntoAThinPlate) {
  const CliRun r = runPlateAt2kms("ejecta_stability_2kms", {});
  ASSERT_EQ(r.cli.code, 0) << r.cli.err;
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_NEAR(r.summary["energies_J"]["energy_ratio"].get<double>(), 1.0, 0.01);
  EXPECT_EQ(r.summary["contacts"]["sand_on_plate"]["punched_through"].get<int>(), 0);
  std::filesystem::remove_all(r.out);
}

// The same impact with the plate eroding (erode_on_failure, and erosion at a step below 1 % of
// the first: a crushed element stops the run by its step before it inverts). Until D-75 the
// eroding contact then made energy (the sand-on-plate contact -1.0e7 J by 9 us, the energy
// ratio 3.8) and, with energy_ratio_stop at 0.5, the run had to stop with exit code 3 naming
// energy_ratio_runaway; this test said the assertion flips once that is fixed. With the rest
// depth no plate element is crushed to the erosion step (none erodes) and the run completes
// exactly as without erosion (energy ratio 1.000010). So this case no longer exercises the
// eroding contact (Inversion.ErodingImpactWithAStrainLimitPerforates and
// Contact.ErosionRebuildsTheMasterSurface do); it stays to hold the 5 % band the issue asks of
// an eroding 2 km/s impact, with nothing non-finite in its history.
TEST(StabilityScenes, ErodingPlateUnder2kmPerSecondSandCompletes) {
  const CliRun r =
      runPlateAt2kms("ejecta_stability_eroding", {"part.plate.erode_on_failure=true",
                                                  "part.plate.erosion={min_time_step=\"1.5 ns\"}",
                                                  "health.energy_ratio_stop=0.5"});
  std::printf("eroding plate: exit %d: %s\n", r.cli.code, r.cli.err.c_str());
  EXPECT_EQ(r.cli.code, 0);
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_NEAR(r.summary["energies_J"]["energy_ratio"].get<double>(), 1.0, 0.05);
  std::ifstream glstat(r.out / "glstat.csv");
  std::string line;
  int rows = 0;
  while (std::getline(glstat, line)) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
    EXPECT_EQ(line.find("inf"), std::string::npos) << line;
  }
  EXPECT_GT(rows, 5);
  std::filesystem::remove_all(r.out);
}

// One SPH particle in vacuum: no neighbour, its own kernel the only term in its density. It
// must fly at constant velocity with its density and energy unchanged (exact: nothing acts on
// it), and the step must stay finite (its own sound speed and h bound it).
TEST(StabilityScenes, ParticleWithNoNeighbours) {
  const scene::Scene s = test::sceneFromString(
      test::oneParticleDeck("100 us", "100 MPa", "1 mm", "\"10 m/s\", \"0 m/s\", \"-20 m/s\""));
  auto solver = test::makeTestSolver(s);
  const Real rho0 = solver->particles().density()[0];
  const Outcome r = runChecked(*solver);
  std::printf("lone particle: %lld cycles, v = (%.6g, %.6g), rho %.6g of %.6g\n",
              static_cast<long long>(r.cycles), solver->particles().velocity()[0],
              solver->particles().velocity()[2], solver->particles().density()[0], rho0);
  EXPECT_NEAR(r.time, 100e-6, 1e-12);
  EXPECT_EQ(solver->particles().velocity()[0], 10.0);
  EXPECT_EQ(solver->particles().velocity()[2], -20.0);
  EXPECT_EQ(solver->particles().density()[0], rho0);
  EXPECT_EQ(r.ratio, 1.0);
}

// The bed run to 1 ms, ten times its 100 us event, for energy drift: the gas vents and the
// ejecta fly (phase 3 per particle by expansion, as the study's runs). Band 1 %, the same as
// at 100 us: drift beyond it would be growth, not the burn phase.
TEST(StabilityScenes, LandMineBedTenTimesItsEvent) {
  const Outcome r = runDeck(kBed, {"run.end_time=\"1 ms\"", "sph.dead={expansion=1000}",
                                   "output.field_interval=\"0 s\""});
  EXPECT_NEAR(r.time, 1e-3, 1e-12);
  EXPECT_NEAR(r.ratio, 1.0, 0.01);
}

// All-SPH at NQ = 3: every element of the bed and charge is 27 particles from t = 0 (the
// densest particle packing the schema makes; 29,592 particles), to 10 us. With the deck's
// neighbour budget (memory 2000) the run drops 5.2 million pairs at its first build, and the
// dropped pairs are one-sided: energy ratio 1.0339 by 6 us and 1.0385 by 30 us. With
// memory 8000 (max 7,346 listed) it is 0.9984 at 6 us: the budget, not the method. So the case
// runs with 8000; band 1 %, the hybrid deck's (its burn phase alone takes 0.23 %). Generating
// 27 particles in each distorted element of the butterfly bed also puts 507 pairs closer than
// half their spacing (the coincident_particles warning), which the run survives.
TEST(StabilityScenes, AllSphAtNq3) {
  const Outcome r =
      runDeck(kBed, {"run.method=\"sph\"", "run.end_time=\"10 us\"",
                     "part.soil.conversion={nq = 3, principal_strain = 0.25}",
                     "part.charge.conversion={nq = 3, failure_time = \"10.5 us\"}",
                     "part.soil.sph={gradient_correction = true, memory = 8000}",
                     "part.charge.sph={cslh = 8, gradient_correction = true, memory = 8000}"});
  EXPECT_NEAR(r.time, 10e-6, 1e-12);
  EXPECT_NEAR(r.ratio, 1.0, 0.01);
}

}  // namespace
}  // namespace ejecta
