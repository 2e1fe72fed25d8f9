/// \file
/// Run-health warnings (issue 14): each deck here was accepted and ran to exit 0 with no
/// warning while its results were wrong. Each now names its check in the log and in
/// summary.json `warnings`, with the entity and part; [health] stop_on turns a check into a stop
/// (exit 3). The landed SPH deck stays free of warnings (no false alarm).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/driver/health.hpp"
#include "core/fields/initial_state.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

struct DeckRun {
  int code;
  std::string err;
  nlohmann::json summary;
  std::string log;
};

DeckRun runDeck(const std::string& deck, const std::vector<std::string>& sets,
                const std::string& tag) {
  const fs::path out = test::scratchPath("ejecta_health_" + tag);
  fs::remove_all(out);
  std::vector<std::string> args = {"run", test::sourceDir() + "/inputs/verification/" + deck,
                                   "--out", out.string(), "--quiet"};
  for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
  const test::CliResult r = test::runCli(args);
  DeckRun run{r.code, r.err, {}, {}};
  std::ifstream js(out / "summary.json");
  if (js) run.summary = nlohmann::json::parse(js);
  std::ifstream lg(out / "log.txt");
  run.log.assign(std::istreambuf_iterator<char>(lg), {});
  fs::remove_all(out);
  return run;
}

/// The summary's warning of that name (null when absent).
nlohmann::json warning(const DeckRun& r, const std::string& name) {
  for (const auto& w : r.summary["warnings"])
    if (w["name"] == name) return w;
  return nullptr;
}

TEST(Health, TheLandedSphDeckRaisesNoWarning) {
  const DeckRun r = runDeck("sph_impact.toml", {"run.end_time=\"5 us\""}, "clean");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.summary["warnings"].empty()) << r.summary["warnings"].dump();
}

// Two blocks generated over each other: every particle has a twin at distance 0.
TEST(Health, CoincidentParticleBlocks) {
  const DeckRun r =
      runDeck("sph_impact.toml",
              {"run.end_time=\"2 us\"", "particles.1.min=[\"0 mm\",\"0 mm\",\"0 mm\"]",
               "particles.1.max=[\"10 mm\",\"10 mm\",\"10 mm\"]"},
              "coincident");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto w = warning(r, "coincident_particles");
  ASSERT_FALSE(w.is_null()) << r.summary["warnings"].dump();
  EXPECT_NE(w["message"].get<std::string>().find("1000 particle pair(s)"), std::string::npos)
      << w.dump();  // 10 x 10 x 10 twins
  EXPECT_EQ(w["part"], "left");
  EXPECT_NE(r.log.find("WARNING [coincident_particles]"), std::string::npos);
}

// A neighbour budget of 1 drops most pairs (68,024 here): the energy ratio went to 2.4 unseen.
TEST(Health, DroppedNeighbourPairs) {
  const DeckRun r = runDeck("sph_impact.toml",
                            {"run.end_time=\"2 us\"", "part.left.sph={ memory = 1 }"}, "memory");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(warning(r, "dropped_neighbor_pairs").is_null()) << r.summary["warnings"].dump();
  // The warning names the budget that would have dropped nothing (the all-SPH NQ 3 land mine
  // dropped 5.2 M pairs with no hint of the 7,346 it wanted); that budget drops none.
  const std::string msg = warning(r, "dropped_neighbor_pairs")["message"];
  const std::string key = "the longest list wanted ";
  const std::size_t at = msg.find(key);
  ASSERT_NE(at, std::string::npos) << msg;
  const int wanted = std::stoi(msg.substr(at + key.size()));
  EXPECT_GT(wanted, 1);
  const DeckRun enough = runDeck(
      "sph_impact.toml",
      {"run.end_time=\"2 us\"", "part.left.sph={ memory = " + std::to_string(wanted) + " }"},
      "memory_enough");
  ASSERT_EQ(enough.code, 0) << enough.err;
  EXPECT_TRUE(warning(enough, "dropped_neighbor_pairs").is_null()) << msg;
}

TEST(Health, ParticlesOutsideThePeriodicBox) {
  const DeckRun r =
      runDeck("sph_impact.toml",
              {"run.end_time=\"2 us\"", "sph.periodic={ x = [\"0 mm\", \"15 mm\"] }"}, "periodic");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto w = warning(r, "particles_outside_periodic_box");
  ASSERT_FALSE(w.is_null()) << r.summary["warnings"].dump();
  EXPECT_EQ(w["part"], "right");
}

// The sand block generated inside the plate: every particle starts in an element and the
// check names them. The contact does not throw them out: a spring touches down no deeper than
// the slave's thickness (with the step limit on), so none of them gets one and the contact
// makes no energy (before D-58 it pushed them out with energy it never stored, and the
// negative-contact-energy warning fired).
TEST(Health, ParticlesInsideTheSolidAreNamedAndNotThrownOut) {
  const DeckRun r =
      runDeck("contact_plate.toml",
              {"run.end_time=\"2 us\"", "particles.0.min=[\"-8 mm\",\"-8 mm\",\"-1.8 mm\"]",
               "particles.0.max=[\"8 mm\",\"8 mm\",\"-0.2 mm\"]", "particles.0.spacing=\"0.4 mm\""},
              "inside");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto in = warning(r, "particles_in_solid");
  ASSERT_FALSE(in.is_null()) << r.summary["warnings"].dump();
  // 40 x 40 x 4 particles, all of them inside the 2 mm plate.
  EXPECT_NE(in["message"].get<std::string>().find("6400 particle(s)"), std::string::npos) << in;
  EXPECT_NE(in["message"].get<std::string>().find("of part 'plate'"), std::string::npos) << in;
  EXPECT_TRUE(warning(r, "negative_contact_energy").is_null()) << r.summary["warnings"].dump();
  EXPECT_GE(r.summary["contacts"].begin().value()["energy_J"].get<double>(), 0.0);
}

// A detonation point 1.7 m from the charge lights nothing before the end time; with stop_on
// the run stops at once with exit 3 and the warning as the failure.
TEST(Health, DetonationThatLightsNothingStopsWhenAsked) {
  const std::string far = "detonation.0.point=[\"0 mm\",\"0 mm\",\"1.7 m\"]";
  DeckRun r = runDeck("blast_materials.toml", {far}, "detonation");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(warning(r, "detonation_lights_nothing").is_null());
  EXPECT_EQ(warning(r, "detonation_lights_nothing")["part"], "charge");
  r = runDeck("blast_materials.toml", {far, "health.stop_on=[\"detonation_lights_nothing\"]"},
              "detonation_stop");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("health check 'detonation_lights_nothing' stops the run"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.summary["status"], "numerical_failure");
  EXPECT_EQ(r.summary["cycles"], 0);
  // Without that warning, the same stop_on changes nothing.
  r = runDeck("blast_materials.toml", {"health.stop_on=[\"detonation_lights_nothing\"]"},
              "detonation_lit");
  EXPECT_EQ(r.code, 0) << r.err;
}

// A lone hexahedron at the default step scale (0.9 > its own 0.577 bound) is named at the start
// and then inverts within a few cycles; at 0.5 it runs and nothing is said; two elements
// sharing a face are not lone.
TEST(Health, LoneElementAboveItsOwnStepBoundIsNamed) {
  const std::string deck = "../../tests/data/lone_element.toml";
  DeckRun r = runDeck(deck, {}, "lone");
  EXPECT_EQ(r.code, 3) << r.err;
  ASSERT_FALSE(warning(r, "lone_element_step").is_null()) << r.err;
  EXPECT_EQ(warning(r, "lone_element_step")["part"], "block");
  r = runDeck(deck, {"run.time_step_scale=0.5"}, "lone_small_step");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(warning(r, "lone_element_step").is_null());
  r = runDeck(deck, {"mesh.0.cells=[2, 1, 1]", "run.time_step_scale=0.5"}, "pair");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(warning(r, "lone_element_step").is_null());
}

// The thresholds are the deck's: a band of 1e-9 on the energy ratio fires on any run.
TEST(Health, ThresholdsComeFromTheDeck) {
  const DeckRun r = runDeck("sph_impact.toml",
                            {"run.end_time=\"2 us\"", "health.energy_ratio_band=1e-9",
                             "health.stop_on=[\"energy_ratio\"]"},
                            "band");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("health check 'energy_ratio'"), std::string::npos) << r.err;
}

// A folded element (one corner pushed through the opposite face, whatever the total volume
// says) has a negative corner Jacobian; the unfolded one has none.
TEST(Health, FoldedElementHasANegativeCornerJacobian) {
  const scene::Scene s = test::sceneFromString(
      "[run]\nend_time = 1e-6\n[[material]]\nname = \"steel\"\nmodel = \"elastic\"\n"
      "density = 7850\nyoungs_modulus = 2e11\npoisson_ratio = 0.3\n[[part]]\nname = \"cube\"\n"
      "material = \"steel\"\n[[mesh]]\ngenerator = \"box\"\npart = \"cube\"\nmin = [0, 0, 0]\n"
      "max = [1e-3, 1e-3, 1e-3]\ncells = [1, 1, 1]\n");
  State st;
  initializeState(s, st);
  Index first = -2;
  EXPECT_EQ(driver::countFoldedElements(st.hexes, st.nodes, &first), 0);
  EXPECT_EQ(first, -1);
  // The node at the origin moved to z = 1.2 mm, above the top face: corner 0 is inverted.
  Real* x0 = &st.nodes.position()[3 * st.hexes.connectivity()[0]];
  x0[0] = 0.4e-3, x0[1] = 0.4e-3, x0[2] = 1.2e-3;
  EXPECT_EQ(driver::countFoldedElements(st.hexes, st.nodes, &first), 1);
  EXPECT_EQ(first, 0);
}

}  // namespace
}  // namespace ejecta
