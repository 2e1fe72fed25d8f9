/// \file
/// The command line and the output folder contract: --version, check, and a run's
/// summary.json / glstat.csv / matsum.csv / log.txt contents.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/io/histories.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

const char* kDeck = R"([run]
title = "cli contract"
end_time = "20 us"
[output]
history_interval = "2 us"
[[material]]
name = "steel"
model = "elastic"
density = "8000 kg/m^3"
youngs_modulus = "200 GPa"
poisson_ratio = 0.3
[[part]]
name = "left"
material = "steel"
[[part]]
name = "right"
material = "steel"
[[mesh]]
generator = "box"
part = "left"
min = [0, 0, 0]
max = ["10 mm", "10 mm", "10 mm"]
cells = [2, 2, 2]
[[mesh]]
generator = "box"
part = "right"
min = ["20 mm", 0, 0]
max = ["30 mm", "10 mm", "20 mm"]
cells = [2, 2, 4]
[[initial_velocity]]
part = "left"
velocity = ["5 m/s", "0 m/s", "0 m/s"]
)";

using test::runCli;

std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) rows.push_back(test::csvFields(line));
  return rows;
}

class CliContract : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ejecta_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    deck_ = (dir_ / "two_blocks.toml").string();
    std::ofstream(deck_) << kDeck;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string deck_;
};

TEST_F(CliContract, VersionAndCheck) {
  test::CliResult r = runCli({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("ejecta 0.", 0), 0u) << r.out;
  r = runCli({"check", deck_});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ok: 72 nodes, 24 hexahedra, 2 part(s)"), std::string::npos) << r.out;
  for (const char* line : {"particles: 0 (0 bonded)", "state: ", "initial dt limited by element",
                           "estimated cycles: >= ", "estimated wall time: "})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // A deck with particles prices them from a timed lattice of their own part: the land mine's
  // bonded soil particles (CSLH 1.2: 4/3 pi 2.4^3 = 58 neighbours) and its charge, which
  // converts one particle per element (54) and lists at most its budget of 2000.
  r = runCli({"check", test::sourceDir() + "/inputs/landmine/small_flat_plate.toml"});
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* line : {"635 of part 'soil' x 58 neighbours x ",
                           "54 of part 'charge' x 2000 neighbours x ", " ns per pair"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
}

TEST_F(CliContract, RunWritesTheOutputFolder) {
  const fs::path out = dir_ / "out";
  const test::CliResult r = runCli({"run", deck_, "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;

  std::ifstream js(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["counts"]["elements"], 24);
  EXPECT_EQ(j["state_hash"].get<std::string>().size(), 16u);
  EXPECT_NEAR(j["end_time_s"].get<double>(), 20e-6, 1e-18);
  // Kinetic energy of the moving block at t = 0 is 1/2 m v^2 = 0.5 * 8 g * 25 = 0.1 J and the
  // free blocks conserve it (elastic, no contact): the summary's balance is tight.
  EXPECT_LT(j["energy_balance_error"].get<double>(), 1e-3);
  EXPECT_NEAR(j["parts"]["left"]["mass_kg"].get<double>(), 8000 * 1e-6, 1e-12);
  EXPECT_NEAR(j["parts"]["right"]["mass_kg"].get<double>(), 8000 * 2e-6, 1e-12);

  const auto gl = readCsv(out / "glstat.csv");
  ASSERT_GE(gl.size(), 11u);  // header + t = 0 + 10 samples at 2 us
  EXPECT_EQ(gl[0][0], "time [s]");
  EXPECT_EQ(gl[0][10], "energy_ratio");
  for (std::size_t k = 1; k < gl.size(); ++k) {
    ASSERT_EQ(gl[k].size(), gl[0].size());
    EXPECT_NEAR(std::stod(gl[k][10]), 1.0, 1e-3) << "row " << k;
    EXPECT_NEAR(std::stod(gl[k][9]), 0.1, 1e-4) << "total energy, row " << k;
  }
  const auto ms = readCsv(out / "matsum.csv");
  ASSERT_EQ(ms.size(), 1 + 2 * (gl.size() - 1));  // one row per part per sample
  const auto& last_left = ms[ms.size() - 2];
  EXPECT_EQ(last_left[1], "left");
  // Momentum of the isolated left block is conserved: m v = 8 g * 5 m/s.
  EXPECT_NEAR(std::stod(last_left[6]), 0.04, 1e-9);

  std::ifstream log(out / "log.txt");
  std::stringstream ss;
  ss << log.rdbuf();
  for (const char* expect :
       {"Ejecta ", "title:    cli contract", "part 'left': 8 elements", "part 'right': 16 elements",
        "initial dt ", "limited by element", "ns per element-cycle", "state_hash "})
    EXPECT_NE(ss.str().find(expect), std::string::npos) << expect << "\n" << ss.str();
}

/// PNG width and height from the IHDR chunk (bytes 16-23, big-endian).
std::pair<int, int> pngSize(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), 24);
  auto be = [&](int o) { return (b[o] << 24) | (b[o + 1] << 16) | (b[o + 2] << 8) | b[o + 3]; };
  return {be(16), be(20)};
}

// ejecta plot (issue 17): the figures an analyst reads, at their stated sizes, with the series
// the run's files hold. Skipped without /usr/bin/python3 and matplotlib.
TEST(Cli, PlotDrawsEnergiesPartsContactsAndNodeSets) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "needs /usr/bin/python3 with matplotlib";
  const fs::path out = test::scratchPath("ejecta_cli_plot");
  fs::remove_all(out);
  const std::string deck = test::sourceDir() + "/inputs/verification/contact_plate.toml";
  ASSERT_EQ(runCli({"run", deck, "--out", out.string(), "--quiet", "--set",
                    "run.end_time=\"15 us\"", "--set", "node_set.plate_bottom.history=true"})
                .code,
            0);
  const test::CliResult r = runCli({"plot", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  // figsize x 120 dpi: energies 7.5 x 5.5 in; parts 7.5 x (2.2 x 3 parts + 0.8); impulse
  // 9.5 x (2.6 x 2 contacts + 0.8); nodout 9.5 x 3.6.
  EXPECT_EQ(pngSize(out / "energies.png"), std::make_pair(900, 660));
  EXPECT_EQ(pngSize(out / "parts.png"), std::make_pair(900, 888));
  EXPECT_EQ(pngSize(out / "impulse.png"), std::make_pair(1140, 720));
  EXPECT_EQ(pngSize(out / "nodout.png"), std::make_pair(1140, 432));
  std::ifstream in(out / "plots.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  auto has = [&](const char* png, const std::string& series) {
    const auto& list = j.at(png);
    return std::find(list.begin(), list.end(), series) != list.end();
  };
  for (const char* s :
       {"kinetic_energy", "internal_energy", "contact_energy", "total_energy", "energy_ratio"})
    EXPECT_TRUE(has("energies.png", s)) << s;
  // The fixed edges' work is round-off (8.7e-7 J against 148 J): left out, not drawn as a
  // flat line at zero.
  EXPECT_FALSE(has("energies.png", "external_work"));
  for (const char* part : {"plate", "sand", "mass"})
    EXPECT_TRUE(has("parts.png", std::string(part) + ":kinetic_energy")) << part;
  // By component, not |I|: the contact's z force and impulse, its only components here.
  for (const char* c : {"sand_on_plate:", "plate_on_mass:"})
    for (const char* s : {"mean_force_z", "impulse_z", "impulse_x"})
      EXPECT_TRUE(has("impulse.png", std::string(c) + s)) << c << s;
  EXPECT_TRUE(has("nodout.png", "plate_bottom:displacement_z"));
  EXPECT_EQ(j.at("nodout.png").size() % 2, 0u);  // displacement and velocity together
  fs::remove_all(out);
}

// docs/user/outputs.md names every column every history file writes (it is the analyst's
// reference: a column added without its line fails here).
TEST(Cli, OutputsDocumentNamesEveryHistoryColumn) {
  std::ifstream in(test::sourceDir() + "/docs/user/outputs.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  for (const char* file : {"glstat", "matsum", "rcforc", "nodout", "elout"}) {
    const std::string header = io::historyHeader(file);
    ASSERT_FALSE(header.empty()) << file;
    for (const std::string& column : test::csvFields(header)) {
      const std::string bare = column.substr(0, column.find(" ["));
      EXPECT_NE(doc.find("`" + bare + "`"), std::string::npos) << file << ": " << bare;
    }
  }
}

// ejecta paraview without field output is bad input; without pvpython it says what to install
// and writes nothing (the views themselves: test_paraview, slow tier).
TEST(Cli, ParaviewCommandExplainsWhatItLacks) {
  const fs::path out = test::scratchPath("ejecta_cli_paraview");
  fs::remove_all(out);
  fs::create_directories(out);
  auto r = runCli({"paraview", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("holds no fields.xdmf"), std::string::npos) << r.err;
  std::ofstream(out / "fields.xdmf") << "<Xdmf/>";
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", "/nonexistent", 1);
  r = runCli({"paraview", out.string()});
  setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("apt-get install paraview"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "view_structure.png"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace ejecta
