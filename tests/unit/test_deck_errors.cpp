/// \file
/// Bad input: every malformed deck gets exit code 2, one "file:line:col: error: ..." message
/// naming the key and what was expected, and leaves no output folder behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

const char* kBase = R"([run]
title = "bad deck test"
end_time = "1 us"

[[material]]
name = "steel"
model = "elastic"
density = "7.85 g/cm^3"
youngs_modulus = "200 GPa"
poisson_ratio = 0.3

[[part]]
name = "block"
material = "steel"

[[mesh]]
generator = "box"
part = "block"
min = ["0 mm", "0 mm", "0 mm"]
max = ["10 mm", "10 mm", "10 mm"]
cells = [2, 2, 2]

[[node_set]]
name = "bottom"
plane = { axis = "z", at = "0 mm" }

[[boundary]]
node_set = "bottom"
fix = ["z"]

[[initial_velocity]]
part = "block"
velocity = ["0 m/s", "0 m/s", "1 m/s"]
)";

struct BadDeck {
  int replace_line;  ///< 1-based line to replace; 0 appends `text` instead
  std::string text;
  int error_line;        ///< line the message must point at
  std::string fragment;  ///< what the message must say
};

std::string makeDeck(const BadDeck& c) {
  std::istringstream in(kBase);
  std::string line, out;
  for (int n = 1; std::getline(in, line); ++n) out += (n == c.replace_line ? c.text : line) + "\n";
  if (c.replace_line == 0) out += c.text + "\n";
  return out;
}

using test::runCli;
using Outcome = test::CliResult;

const std::string kChargeMesh =
    "[[mesh]]\ngenerator = \"box\"\npart = \"charge\"\nmin = [0, 0, 0]\n"
    "max = [\"1 mm\", \"1 mm\", \"1 mm\"]\ncells = [1, 1, 1]";

const std::vector<BadDeck> kCases = {
    {3, R"(end_time = "10 mm")", 3,
     "'end_time' = \"10 mm\" has units of length (m), expected time (s)"},
    {3, R"(end_time = "-1 us")", 3, "'end_time' must be positive"},
    {3, "", 1, "missing required key 'end_time'"},
    {2, R"(titel = "x")", 2, "unknown key 'titel' (did you mean 'title'?)"},
    {8, R"(density = "-7.85 g/cm^3")", 8, "'density' must be positive"},
    {10, "poisson_ratio = 0.5", 10, "must lie in (-1, 0.5)"},
    {9, R"(youngs_modulus = "200 furlongs")", 9, "unknown unit 'furlongs'"},
    {9, R"(youngs_modulus = "200")", 9, "has no unit; expected pressure or stress (Pa)"},
    {7, R"(model = "elastik")", 7, "(did you mean \"elastic\"?)"},
    {14, R"(material = "stel")", 14, "undefined material 'stel' (did you mean 'steel'?)"},
    {18, R"(part = "blok")", 18, "undefined part 'blok'"},
    {21, "cells = [2, 0, 2]", 21, "'cells' must be between 1 and 100000"},
    {20, R"(max = ["10 mm", "0 mm", "10 mm"])", 20, "zero-size box"},
    {28, R"(node_set = "top")", 28, "undefined node set 'top'"},
    {29, R"(fix = ["w"])", 29, "unknown axis \"w\""},
    {25, R"(plane = { axis = "z", at = "50 mm" })", 23, "node set 'bottom' selects no nodes"},
    {25, R"(plane = { axis = "q", at = "0 mm" })", 25, "'axis' has unknown value \"q\""},
    {33, R"(velocity = ["0 m/s", "1 m/s"])", 33, "must be an array of 3 values"},
    {33, R"(velocity = ["0 m/s", "0 m/s", "1 s"])", 33, "has units of time (s), expected velocity"},
    {32, "part = 5", 32, "'part' must be a string, got an integer"},
    {3, R"(end_time = "1 us)", 3, "error:"},
    {10, R"(poisson_ratio = "abc")", 10, "expected a number followed by a unit"},
    {21, "cells = [2, 2]", 21, "must be an array of 3 integers"},
    {21, "cells = [2.5, 2, 2]", 21, "must be an array of 3 integers"},
    {17, R"(generator = "sphere")", 17, "'generator' has unknown value \"sphere\""},
    {0,
     "[[mesh]]\ngenerator = \"cylinder\"\npart = \"block\"\nradius = \"0 mm\"\nlength = \"1 mm\"\n"
     "cells = { radial = 4, axial = 2 }",
     37, "'radius' must be positive"},
    {0, "[[part]]\nname = \"block\"\nmaterial = \"steel\"", 35, "'block' is defined twice"},
    {0, "[outputs]\nhistory_interval = \"1 us\"", 34,
     "unknown key 'outputs' (did you mean 'output'?)"},
    {0, "[output]\nhistory_interval = \"1 kg\"", 35, "has units of mass (kg), expected time (s)"},
    {29, "fix = [\"z\"]\nvelocity = { z = \"1 m/s\" }", 30,
     "conflicts with 'fix' on the same axis"},
    {0,
     "[[material]]\nname = \"cu\"\nmodel = \"johnson_cook\"\ndensity = \"8.96 g/cm^3\"\n"
     "youngs_modulus = \"124 GPa\"\npoisson_ratio = 0.34\nA = \"90 MPa\"\nB = \"292 MPa\"\n"
     "n = 0.31\nm = 1.09\nmelt_temperature = \"100 K\"\nspecific_heat = \"383 J/(kg K)\"",
     44, "'melt_temperature' must exceed room_temperature"},
    {0,
     "[[material]]\nname = \"s2\"\nmodel = \"elastic_plastic\"\ndensity = \"7.8 g/cm^3\"\n"
     "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\nhardening = { plastic_strain = "
     "[0.0, 0.1, 0.05], stress = [\"300 MPa\", \"350 MPa\", \"400 MPa\"] }",
     40, "'plastic_strain' must increase strictly"},
    {3, "end_time = \"1 us\"\ntime_step_scale = 1.5", 4, "'time_step_scale' must lie in (0, 1]"},
    {3, "end_time = \"1 us\"\nbulk_viscosity = { limiter = \"tensor\" }", 4,
     "'limiter' has unknown value \"tensor\"; expected one of \"none\", \"monotonic\""},
    {0, "[[initial_velocity]]\npart = \"block\"\ncenter = [0, 0, 0]", 36, "unknown key 'center'"},
    {0, "[[energy_deposit]]\npart = \"block\"\ncenter = [0, 0, 0]\nenergy = \"1 J\"\nparticles = 5",
     38, "'particles' must lie in [1, 0] (the particles of part 'block'"},
    {14, "material = \"steel\"\nsph = { conductivity = 3 }", 15,
     "'conductivity' must lie in [0, 2]"},
    {0, "[[initial_velocity]]\nvelocity = [\"0 m/s\", \"0 m/s\", \"0 m/s\"]", 34,
     "exactly one of 'part' or 'node_set'"},
    {3, R"(end_time = ["1 us"])", 3, "must be a number or a string with units, got an array"},
    {14, "material = \"steel\"\nhourglass = { form = \"viscous\", coefficient = 2.0 }", 15,
     "'coefficient' must lie in [0, 0.5]"},
    {14, "material = \"steel\"\nhourglass = { form = \"stiff\" }", 15,
     "did you mean \"stiffness\"?"},
    {10, "poisson_ratio = 0.3\nyield_stress = \"1 MPa\"", 11, "unknown key 'yield_stress'"},
    {0, "[[boundary]]\nnode_set = \"bottom\"", 34,
     "needs 'fix', 'velocity' and/or 'non_reflecting'"},
    // Scenes larger than the machine (std::bad_alloc escaped before: rc 134).
    {21, "cells = [1291, 1291, 1291]", 21,
     "'cells' asks for 2.15e+09 hexahedra, which need at least 1.2e+03 GiB"},
    {0,
     "[[part]]\nname = \"grains\"\nmaterial = \"steel\"\n[[particles]]\npart = \"grains\"\n"
     "generator = \"box\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\ncells = [2000, 2000, 1500]",
     42, "'cells' asks for 6e+09 particle cells"},
    // Numbers the floating-point range cannot hold (UB before: *value<double>() was empty).
    {3, "end_time = \"1 us\"\ntime_step_scale = 9007199254740993", 4, "is an integer beyond 2^53"},
    {8, "density = -9223372036854775808", 8, "is an integer beyond 2^53"},
    {9, R"(youngs_modulus = "1e308 GPa")", 9,
     "= \"1e308 GPa\" overflows a floating-point number in SI units"},
    {8, R"(density = "1e-320 g/cm^3")", 8, "underflows below 2.2e-308 in SI units"},
    {10, "poisson_ratio = inf", 10, "'poisson_ratio' must be a finite number"},
    {10, "poisson_ratio = nan", 10, "'poisson_ratio' must be a finite number"},
    // Output intervals below what the run can resolve (the schedule used to loop forever).
    {0, "[output]\nhistory_interval = \"1e-20 s\"", 35,
     "'history_interval' gives more than 1e8 samples over end_time (1e-06 s)"},
    {0, "[output]\nfield_interval = \"1e-30 s\"", 35,
     "'field_interval' gives more than 1e8 samples"},
    {3, "end_time = \"1 us\"\nmin_time_step_ratio = 1.5", 4,
     "'min_time_step_ratio' must lie in [0, 1)"},
    // Phases.
    {0, "[[phase]]\nname = \"a\"\nstart = \"1 ns\"\nsystems = [\"hex\"]", 36,
     "the first phase starts at 0 s"},
    {0, "[[phase]]\nname = \"a\"\nsystems = [\"fem\"]", 36,
     "unknown system 'fem' (hex, sph, contact)"},
    {0, "[[phase]]\nname = \"a\"\nsystems = [\"sph\"]", 36,
     "system 'sph' needs SPH particles, which the scene lacks"},
    {0, "[[phase]]\nname = \"a\"\nsystems = [\"hex\", \"hex\"]", 36, "lists 'hex' twice"},
    {0,
     "[[phase]]\nname = \"a\"\nsystems = [\"hex\"]\n[[phase]]\nname = \"b\"\n"
     "start = \"0 s\"\nsystems = []",
     39, "must be later than the previous phase's start"},
    {0,
     "[[phase]]\nname = \"a\"\nsystems = [\"hex\"]\n[[phase]]\nname = \"b\"\n"
     "start = \"5 us\"\nsystems = []",
     39, "must be earlier than the run's end_time"},
    {0,
     "[[phase]]\nname = \"a\"\nsystems = [\"hex\"]\n[[phase]]\nname = \"a\"\n"
     "start = \"0.5 us\"\nsystems = []",
     38, "a phase named 'a' already exists"},
    // SPH parameters.
    {14, "material = \"steel\"\nsph = { cslh = 0 }", 15, "'cslh' must be positive"},
    {14, "material = \"steel\"\nsph = { hmin = 2.0, hmax = 1.5 }", 15,
     "'hmax' must not be below hmin"},
    {14, "material = \"steel\"\nsph = { memory = 0 }", 15, "'memory' must be between 1 and"},
    {14, "material = \"steel\"\nsph = { kernel = \"quintic\" }", 15,
     "'kernel' has unknown value \"quintic\""},
    {0, "[sph]\ncfl = 1.5", 35, "'cfl' must lie in (0, 1]"},
    {0, "[[symmetry]]\naxis = \"x\"\nat = \"2 mm\"", 34, "needs a node plane there"},
    {0, "[[symmetry]]\naxis = \"w\"", 35, "axis"},
    {0, "[[symmetry]]\naxis = \"z\"\n[[symmetry]]\naxis = \"z\"", 37, "one per axis"},
    {0, "[sph]\nperiodic = { z = [\"0 mm\", \"10 mm\"] }\n[[symmetry]]\naxis = \"z\"", 37,
     "is periodic"},
    {0,
     "[[particles]]\npart = \"block\"\ngenerator = \"box\"\nmin = [0, 0, 0]\n"
     "max = [\"1 mm\", \"1 mm\", \"1 mm\"]\nspacing = \"-1 mm\"",
     39, "'spacing' must be positive"},
    // Blast materials.
    {0,
     "[[material]]\nname = \"sand\"\nmodel = \"soil\"\ndensity = \"1.7 g/cm^3\"\n"
     "compaction = { volumetric_strain = [0, -0.1, -0.05], pressure = [\"0 MPa\", \"1 MPa\", \"2 "
     "MPa\"], "
     "unloading_bulk_modulus = [\"1 GPa\", \"1 GPa\", \"1 GPa\"] }\n"
     "yield = { pressure = [\"0 MPa\", \"10 MPa\"], stress = [\"0 MPa\", \"5 MPa\"] }\n"
     "poisson_ratio = 0.3",
     38, "'volumetric_strain' must be monotonic (entry 2"},
    {0,
     "[[material]]\nname = \"sand\"\nmodel = \"soil\"\ndensity = \"1.7 g/cm^3\"\n"
     "compaction = { volumetric_strain = [0, -0.1, -0.2], pressure = [\"0 MPa\", \"1 MPa\", \"2 "
     "MPa\"], "
     "unloading_bulk_modulus = [\"1 GPa\", \"-1 GPa\", \"1 GPa\"] }\n"
     "yield = { pressure = [\"0 MPa\", \"10 MPa\"], stress = [\"0 MPa\", \"5 MPa\"] }\n"
     "poisson_ratio = 0.3",
     38, "'unloading_bulk_modulus' must be positive everywhere"},
    {0,
     "[[material]]\nname = \"sand\"\nmodel = \"soil\"\ndensity = \"1.7 g/cm^3\"\n"
     "compaction = { volumetric_strain = [0], pressure = [\"0 MPa\"], "
     "unloading_bulk_modulus = [\"1 GPa\"] }\n"
     "yield = { pressure = [\"0 MPa\", \"10 MPa\"], stress = [\"0 MPa\", \"5 MPa\"] }\n"
     "poisson_ratio = 0.3",
     38, "'volumetric_strain' must have between 2 and 48 points, got 1"},
    {0,
     "[[material]]\nname = \"sand\"\nmodel = \"soil\"\ndensity = \"1.7 g/cm^3\"\n"
     "compaction = { volumetric_strain = [0, -0.1, -0.2], pressure = [\"0 MPa\", \"2 MPa\", \"1 "
     "MPa\"], "
     "unloading_bulk_modulus = [\"1 GPa\", \"1 GPa\", \"1 GPa\"] }\n"
     "yield = { pressure = [\"0 MPa\", \"10 MPa\"], stress = [\"0 MPa\", \"5 MPa\"] }\n"
     "poisson_ratio = 0.3",
     38, "'pressure' must not decrease with compaction"},
    {0,
     "[[material]]\nname = \"sand\"\nmodel = \"three_spring_soil\"\n"
     "dry_density = \"1.6 g/cm^3\"\nmoisture = 0.3",
     38, "moisture 0.3 exceeds the saturation moisture 0.2476"},
    {0, "[[material]]\nname = \"c4\"\nmodel = \"high_explosive\"\npreset = \"C4\"", 37,
     "did you mean \"C-4\"?"},
    {0,
     "[[material]]\nname = \"c4\"\nmodel = \"high_explosive\"\npreset = \"C-4\"\n"
     "[[part]]\nname = \"charge\"\nmaterial = \"c4\"\n" +
         kChargeMesh,
     40, "no [[detonation]] lights part 'charge'"},
    {0,
     "[[material]]\nname = \"c4\"\nmodel = \"high_explosive\"\npreset = \"C-4\"\n"
     "[[part]]\nname = \"charge\"\nmaterial = \"c4\"\n" +
         kChargeMesh +
         "\n[[detonation]]\npoint = [0, 0, 0]\nplane = { point = [0, 0, 0], normal = [0, 0, 1] }",
     47, "exactly one of 'point' or 'plane'"},
    {0,
     "[[material]]\nname = \"water\"\nmodel = \"null\"\ndensity = \"1 g/cm^3\"\n"
     "eos = { model = \"gruneisen\", sound_speed = \"-1500 m/s\", S1 = 1.75 }",
     38, "'sound_speed' must be positive"},
    // A cold gas (pressure from heating alone) may start with no sound speed; this has none and
    // never will (no energy term).
    {0,
     "[[material]]\nname = \"gas\"\nmodel = \"null\"\ndensity = 1.0\n"
     "eos = { model = \"linear_polynomial\", C6 = 0.4 }",
     38, "'eos' gives no positive sound speed at the initial state"},
    // Contact.
    {0, "[[contact]]\nname = \"c\"\nsurface = \"blok\"\nnode_sets = [\"bottom\"]", 36,
     "did you mean 'block'"},
    {0, "[[contact]]\nname = \"c\"\nsurface = \"block\"\nnode_sets = [\"botom\"]", 37,
     "unknown node set 'botom'"},
    {0, "[[contact]]\nname = \"c\"\nsurface = \"block\"\nnode_sets = [\"bottom\"]\ndamping = -5",
     38, "'damping' must lie in [0, 100]"},
    {0, "[[contact]]\nname = \"c\"\nsurface = \"block\"", 34, "has no slaves"},
    {0,
     "[[contact]]\nname = \"c\"\nsurface = \"block\"\nnode_sets = [\"bottom\"]\nfaces = \"plane\"",
     38, "did you mean \"plain\""},
    {0, "[[contact]]\nname = \"c\"\nsurface = \"block\"\nparticles = [\"block\"]", 37,
     "part 'block' has no particles and does not convert to any"},
    {0,
     "[[part]]\nname = \"grains\"\nmaterial = \"steel\"\n[[particles]]\npart = \"grains\"\n"
     "generator = \"box\"\nmin = [0, 0, 0.02]\nmax = [0.001, 0.001, 0.021]\ncells = [1, 1, 1]\n"
     "[[contact]]\nname = \"c\"\nsurface = \"grains\"\nparticles = [\"grains\"]",
     45, "has no elements: a contact surface is made of solid faces"},
    {0, "[[target]]\npart = \"block\"", 35, "is not rigid"},
    {0, "[sph]\ndead = { expansion = 0.5 }", 35, "'expansion' must exceed 1"},
    {0, "[[tied]]\nname = \"t\"\nnode_set = \"bottom\"\nsurface = \"block\"", 1,
     "holds nodes of the surface part 'block' itself"},
    {0, "[[load]]\nnode_set = \"bottom\"\nforce = [\"1 N\", \"2 N\", \"3 Pa\"]", 36, "force"},
    // Issue 14, item 3: particles at 1e155 m (their volume overflowed and the neighbour grid
    // crashed in `check`, rc 139); any coordinate beyond 1e100 m is refused at its key.
    {0,
     "[[part]]\nname = \"grains\"\nmaterial = \"steel\"\n[[particles]]\npart = \"grains\"\n"
     "generator = \"box\"\nmin = [\"1e155 m\", \"1e155 m\", \"1e155 m\"]\n"
     "max = [\"2e155 m\", \"2e155 m\", \"2e155 m\"]\ncells = [1, 1, 1]",
     40, "'min' lies outside +-1e100 m"},
    {19, R"(min = ["0 m", "0 m", "-1e101 m"])", 19, "'min' lies outside +-1e100 m"},
    // A cell volume that underflows (1e-110 m cells: 1e-330 m^3) or a mass that overflows.
    {20, R"(max = ["1e-110 m", "1e-110 m", "1e-110 m"])", 20, "outside the representable range"},
    {0,
     "[[material]]\nname = \"dense\"\nmodel = \"elastic\"\ndensity = \"1e10 kg/m^3\"\n"
     "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n[[part]]\nname = \"huge\"\n"
     "material = \"dense\"\n[[mesh]]\ngenerator = \"box\"\npart = \"huge\"\nmin = [0, 0, 1]\n"
     "max = [\"1e100 m\", \"1e100 m\", \"1e100 m\"]\ncells = [1, 1, 1]",
     1, "of part 'huge' has mass inf kg"},
    // Issue 14, item 7: 1e308 m/s passed the range check; its kinetic energy is infinite.
    {33, R"(velocity = ["0 m/s", "0 m/s", "1e308 m/s"])", 33, "exceeds the speed of light"},
};

class DeckErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ejecta_bad_decks_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DeckErrors, EveryBadDeckIsRejectedWithLocationAndLeavesNothingBehind) {
  ASSERT_GE(kCases.size(), 30u);
  for (std::size_t i = 0; i < kCases.size(); ++i) {
    const BadDeck& c = kCases[i];
    const fs::path deck = dir_ / ("case" + std::to_string(i) + ".toml");
    std::ofstream(deck) << makeDeck(c);
    const fs::path out = dir_ / ("out" + std::to_string(i));
    const Outcome r = runCli({"run", deck.string(), "--out", out.string()});
    const std::string where = deck.string() + ":" + std::to_string(c.error_line) + ":";
    EXPECT_EQ(r.code, 2) << "case " << i << ": " << r.err;
    EXPECT_EQ(r.err.rfind(where, 0), 0u)
        << "case " << i << " expected " << where << " got: " << r.err;
    EXPECT_NE(r.err.find(": error: "), std::string::npos) << "case " << i << ": " << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos)
        << "case " << i << " expected '" << c.fragment << "' in: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << "case " << i << " left an output folder";
    // `ejecta check` agrees with `ejecta run`.
    EXPECT_EQ(runCli({"check", deck.string()}).code, 2) << "case " << i;
  }
}

TEST_F(DeckErrors, MissingFileAndBadOverrides) {
  Outcome r = runCli({"run", (dir_ / "nope.toml").string(), "--out", (dir_ / "o").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cannot open the deck file"), std::string::npos) << r.err;

  const fs::path deck = dir_ / "good.toml";
  std::ofstream(deck) << kBase;
  r = runCli(
      {"run", deck.string(), "--out", (dir_ / "o").string(), "--set", "run.end_time=\"5 kg\""});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("--set run.end_time=\"5 kg\":1:", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("has units of mass"), std::string::npos) << r.err;
  r = runCli(
      {"run", deck.string(), "--out", (dir_ / "o").string(), "--set", "part.nope.material=\"x\""});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no [[part]] named or numbered 'nope'"), std::string::npos) << r.err;
  // An index beyond every integer type (std::out_of_range escaped before: rc 134).
  r = runCli({"run", deck.string(), "--out", (dir_ / "o").string(), "--set",
              "mesh.99999999999999999999999.cells=[1,1,1]"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no [[mesh]] named or numbered '99999999999999999999999'"),
            std::string::npos)
      << r.err;
  // Issue 14, item 9: an error inside an inline table given by --set names the option (it
  // said deck:0:0).
  r = runCli({"run", deck.string(), "--out", (dir_ / "o").string(), "--set",
              "boundary.0.velocity={ w = \"1 m/s\" }"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("--set boundary.0.velocity={ w = \"1 m/s\" }:1:1: error: ", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("unknown key 'w'"), std::string::npos) << r.err;
  // One element of a plain array: an index it does not have.
  r = runCli({"run", deck.string(), "--out", (dir_ / "o").string(), "--set", "mesh.0.cells.3=4"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("--set mesh.0.cells.3=4:1:1: error: 'cells' has 3 elements; '3' is not "
                        "one of 0..2",
                        0),
            0u)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  r = runCli({"run", deck.string(), "--threads", "0"});
  EXPECT_EQ(r.code, 2);
}

TEST_F(DeckErrors, TheGoodDeckRunsAndOverridesApply) {
  const fs::path deck = dir_ / "good.toml";
  std::ofstream(deck) << kBase;
  const fs::path out = dir_ / "good_out";
  const Outcome r = runCli({"run", deck.string(), "--out", out.string(), "--quiet", "--set",
                            "run.end_time=\"2 us\"", "--set", "material.steel.poisson_ratio=0.25"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"summary.json", "glstat.csv", "matsum.csv", "log.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream log(out / "log.txt");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_NE(ss.str().find("t = 2.000000e-06 s"), std::string::npos) << ss.str();
}

// --set of one array element (issue 13's schema pieces): mesh.0.cells.1=4 makes the 2 x 2 x 2
// block 2 x 4 x 2, and the other elements stay.
TEST(DeckOverrides, OneElementOfAnArray) {
  io::Deck deck = io::Deck::fromString(kBase, "base.toml");
  deck.applyOverride("mesh.0.cells.1=4");
  const scene::Scene s = scene::buildScene(deck);
  EXPECT_EQ(s.mesh.elementCount(), 16);
  EXPECT_NE(s.deck_text.find("# --set mesh.0.cells.1=4"), std::string::npos);  // in the hash
}

}  // namespace
}  // namespace ejecta
