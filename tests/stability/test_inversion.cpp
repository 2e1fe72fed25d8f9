/// \file
/// Hard case: an element crushed through zero volume. Without erosion the run stops with exit
/// code 3 and a message naming the element, part and time; with erode_on_failure the element
/// erodes and the run finishes. No NaN reaches the outputs either way.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

// One 1 mm steel cube; the top face is driven down at 20 km/s while the base is fixed, so the
// element passes through zero volume within two steps.
std::string crushDeck(bool erode, const std::string& speed = "20 km/s",
                      const std::string& run_extra = "") {
  std::ostringstream d;
  d << "[run]\nend_time = \"1 us\"\n"
    << run_extra
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"crushed\"\nmaterial = \"steel\"\nerode_on_failure = "
    << (erode ? "true" : "false") << "\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"crushed\"\nmin = [0, 0, 0]\n"
    << "max = [\"1 mm\", \"1 mm\", \"1 mm\"]\ncells = [1, 1, 1]\n"
    << "[[node_set]]\nname = \"base\"\nplane = { axis = \"z\", at = \"0 mm\" }\n"
    << "[[node_set]]\nname = \"top\"\nplane = { axis = \"z\", at = \"1 mm\" }\n"
    << "[[boundary]]\nnode_set = \"base\"\nfix = [\"all\"]\n"
    << "[[boundary]]\nnode_set = \"top\"\nvelocity = { z = \"-" << speed << "\" }\n";
  return d.str();
}

struct CrushRun {
  int code;
  std::string err;
  nlohmann::json summary;
};

CrushRun runCrush(const std::string& deck_text, const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / ("ejecta_inversion_" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path deck = dir / "crush.toml";
  std::ofstream(deck) << deck_text;
  const test::CliResult cli =
      test::runCli({"run", deck.string(), "--out", (dir / "out").string(), "--quiet"});
  CrushRun r{cli.code, cli.err, {}};
  std::ifstream js(dir / "out" / "summary.json");
  if (js) r.summary = nlohmann::json::parse(js);
  fs::remove_all(dir);
  return r;
}

TEST(Inversion, StopsWithExitCode3NamingTheElement) {
  const CrushRun r = runCrush(crushDeck(false), "stop");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("element 0 of part 'crushed' inverted"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at t = "), std::string::npos) << r.err;
  ASSERT_FALSE(r.summary.is_null()) << "a failed run still writes its summary for inspection";
  EXPECT_EQ(r.summary["status"], "numerical_failure");
  // The last state is finite: the failure was caught before any NaN travelled.
  EXPECT_TRUE(std::isfinite(r.summary["energies_J"]["total"].get<double>()));
}

TEST(Inversion, ErodesWhereThePartAllowsIt) {
  const CrushRun r = runCrush(crushDeck(true), "erode");
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_EQ(r.summary["counts"]["eroded_elements"], 1);
  EXPECT_TRUE(std::isfinite(r.summary["energies_J"]["total"].get<double>()));
  // Nothing is left to integrate once the only element has eroded: the run ends there with
  // its reason (it used to cycle on at the last step, and with a collapsed step forever).
  EXPECT_NE(r.summary.value("end_reason", "").find("nothing left to integrate"), std::string::npos)
      << r.summary.dump();
  EXPECT_LT(r.summary["cycles"].get<int>(), 100);
  EXPECT_LT(r.summary["end_time_s"].get<double>(), 1e-6);
}

// A step below the stated floor is a numerical failure naming what limits it. Crushed at
// 500 m/s the element shortens and its bulk viscosity grows, so the step falls steadily; a
// floor of 0.9 of the initial step trips well before the element inverts.
TEST(Inversion, StepBelowTheFloorIsANumericalFailure) {
  const CrushRun r = runCrush(crushDeck(false, "500 m/s", "min_time_step_ratio = 0.9\n"), "floor");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("below 0.9 of the initial step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("element 0 of part 'crushed'"), std::string::npos) << r.err;
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_EQ(r.summary["status"], "numerical_failure");
}

// A non-finite state is a failure, never a result (it was reported as "completed" with energy
// ratio nan): a 1e100 m SPH "grain" (1.6e303 kg) thrown at 2 km/s has an infinite kinetic
// energy from the start (m v^2 overflows; m and v^2 do not). Speeds beyond light's are refused
// by the reader, so the overflow comes from the mass here.
TEST(Inversion, NonFiniteEnergyIsANumericalFailure) {
  const std::string deck = test::oneParticleDeck(
      "1 us", "200 MPa", "1e100 m", "\"2 km/s\", \"0 m/s\", \"0 m/s\"", "max_cycles = 100000\n");
  const CrushRun r = runCrush(deck, "nonfinite");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("the kinetic energy is inf"), std::string::npos) << r.err;
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_EQ(r.summary["status"], "numerical_failure");
  EXPECT_LE(r.summary["cycles"].get<int>(), 256) << "caught within 256 cycles";
}

const char* kErodingImpactDeck = R"deck([run]
title = "eroding projectile on plate"
end_time = "20 us"
[output]
history_interval = "0.5 us"
[[material]]
name = "jc"
model = "johnson_cook"
density = "7850 kg/m^3"
youngs_modulus = "200 GPa"
poisson_ratio = 0.3
A = "350 MPa"
B = "275 MPa"
n = 0.36
C = 0.022
m = 1.0
melt_temperature = "1800 K"
specific_heat = "477 J/(kg K)"
[[part]]
name = "plate"
material = "jc"
erode_on_failure = true
[[part]]
name = "proj"
material = "jc"
erode_on_failure = true
[[mesh]]
generator = "box"
part = "plate"
min = ["-10 mm", "-10 mm", "-1 mm"]
max = ["10 mm", "10 mm", "0 mm"]
cells = [20, 20, 2]
[[mesh]]
generator = "box"
part = "proj"
min = ["-2 mm", "-2 mm", "0.1 mm"]
max = ["2 mm", "2 mm", "4.1 mm"]
cells = [4, 4, 4]
[[initial_velocity]]
part = "proj"
velocity = ["0 m/s", "0 m/s", "-2000 m/s"]
[[node_set]]
name = "proj_nodes"
part = "proj"
all = true
[[node_set]]
name = "plate_nodes"
part = "plate"
all = true
[[contact]]
name = "p_on_plate"
surface = "plate"
node_sets = ["proj_nodes"]
[[contact]]
name = "plate_on_p"
surface = "proj"
node_sets = ["plate_nodes"]
)deck";

// Issue 14, item 1 (the minimal deck): a 4 mm Johnson-Cook steel cube at 2 km/s on a 1 mm plate,
// both parts eroding, two-way node-to-surface contact. It used to segfault in the contact pass
// after the first erosion (the eroded faces stayed master segments; Contact.ErosionRebuildsThe-
// MasterSurface checks the rebuild, and the next test erodes 168 elements under this contact).
// Until D-75 the two-element plate folded, a few elements inverted and eroded, and the run
// stopped at the step floor near 2.6 us (exit 3). With the contact's rest depth (a spring is
// compressed only by motion) no spring appears compressed as the plate folds, no element
// inverts far enough to erode, and the run reaches its 20 us with the energy balance held
// (measured: energy ratio 1.00007, no element eroded, the cube keeping 57 % of its kinetic
// energy). It is still not a physical perforation: at the default stiffness the cube's nodes
// pass through the plate (the contact_punch_through warning says so); the next test is the
// physical one. Bound: 1e-3 on the energy ratio, ten times the measured error.
TEST(Inversion, ErodingImpactOnAPlateEndsWithoutACrash) {
  const std::string deck = kErodingImpactDeck;
  const CrushRun r = runCrush(deck, "eroding_impact");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_NEAR(r.summary["energies_J"]["energy_ratio"].get<double>(), 1.0, 1e-3);
}

// The same impact with *MAT_ADD_EROSION-like limits (plastic strain 0.3 in both parts) and the
// contact at full stiffness: elements erode before they fold, the projectile perforates and
// the run ends at its end time with the energy balance held. Measured: 168 elements eroded,
// energy ratio 1.0007, the projectile keeps 66 % of its kinetic energy (about 1630 m/s).
// No experiment backs the residual speed (the bounds only say it perforated and lost energy).
TEST(Inversion, ErodingImpactWithAStrainLimitPerforates) {
  std::string deck = kErodingImpactDeck;
  for (const char* part : {"name = \"plate\"\nmaterial = \"jc\"\nerode_on_failure = true",
                           "name = \"proj\"\nmaterial = \"jc\"\nerode_on_failure = true"}) {
    const std::size_t at = deck.find(part);
    ASSERT_NE(at, std::string::npos);
    std::string name(part);
    name = name.substr(0, name.find("erode_on_failure"));
    deck.replace(at, std::strlen(part), name + "erosion = { plastic_strain = 0.3 }");
  }
  for (const char* c : {"name = \"p_on_plate\"", "name = \"plate_on_p\""}) {
    const std::size_t at = deck.find(c);
    ASSERT_NE(at, std::string::npos);
    deck.insert(at + std::strlen(c), "\nstiffness_scale = 1");
  }
  const CrushRun r = runCrush(deck, "eroding_limit");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(r.summary.is_null());
  EXPECT_GT(r.summary["counts"]["eroded_elements"].get<int>(), 0);
  EXPECT_NEAR(r.summary["energies_J"]["energy_ratio"].get<double>(), 1.0, 0.01);
  const double ke0 = 0.5 * 7850 * 64e-9 * 2000.0 * 2000.0;  // 4 mm cube at 2 km/s: 1004.8 J
  const double ke = r.summary["parts"]["proj"]["kinetic_J"].get<double>();
  EXPECT_GT(ke, 0.3 * ke0) << "the projectile should perforate";
  EXPECT_LT(ke, 0.95 * ke0) << "perforating costs energy";
}

}  // namespace
}  // namespace ejecta
