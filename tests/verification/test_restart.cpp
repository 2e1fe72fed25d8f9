/// \file
/// Restart: N cycles + checkpoint + restart + N cycles equals 2N cycles bit for bit (state_hash)
/// for FEM, SPH (with particle re-sorting across the restart) and contact scenes, on every
/// backend; corrupt, truncated and mismatched restart files are rejected with exit code 2; a
/// STOP file ends a run with a checkpoint that continues to the same result.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/driver/run.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

scene::Scene loadDeck(const std::string& name, const std::vector<std::string>& sets) {
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + "/inputs/verification/" + name);
  for (const auto& s : sets) deck.applyOverride(s);
  return scene::buildScene(deck);
}

void expectRestartIsExact(const std::string& deck, const std::vector<std::string>& sets, int n) {
  const scene::Scene s = loadDeck(deck, sets);
  auto full = test::makeTestSolver(s);
  for (int k = 0; k < 2 * n; ++k) full->step();
  const fs::path file = test::scratchPath("ejecta_restart_" + deck + ".h5");
  {
    auto half = test::makeTestSolver(s);
    for (int k = 0; k < n; ++k) half->step();
    half->writeCheckpoint(file.string());
  }
  auto cont = test::makeTestSolver(s);
  cont->readCheckpoint(file.string());
  EXPECT_EQ(cont->cycle(), n);
  for (int k = 0; k < n; ++k) cont->step();
  EXPECT_EQ(cont->stateHash(), full->stateHash()) << deck;
  EXPECT_EQ(cont->time(), full->time()) << deck;
  EXPECT_EQ(cont->energies().total, full->energies().total) << deck;
  fs::remove(file);
}

TEST(Restart, TaylorBarContinuesBitForBit) {
  expectRestartIsExact("taylor_bar.toml", {}, 150);
}

TEST(Restart, BlastMaterialsContinueBitForBit) {
  expectRestartIsExact("blast_materials.toml", {}, 60);
}

TEST(Restart, SphWithResortingContinuesBitForBit) {
  // Re-sorted at every list build: the restart lands between permutations.
  expectRestartIsExact("sph_impact.toml", {"sph.reorder_interval=1"}, 40);
}

// Conversion at 4 us (cycle 20): a restart from before it (the continued run converts) and
// from after it (the file holds the births).
TEST(Restart, ConversionContinuesBitForBit) {
  expectRestartIsExact("charge_conversion.toml", {}, 12);
  expectRestartIsExact("charge_conversion.toml", {}, 24);
}

// h = "auto": ellipsoidal h made at the births and at the releases, evolved and archived with
// the shapes of the last list build (the lists' ellipsoidal test).
TEST(Restart, EllipsoidalSmoothingContinuesBitForBit) {
  expectRestartIsExact("charge_conversion.toml",
                       {"part.charge.conversion.h=\"auto\"", "part.charge.sph.cslh=1.2"}, 24);
  expectRestartIsExact("bonded_impact.toml", {"part.plate.conversion.h=\"auto\""}, 50);
}

// Bonded particles released by strain from about cycle 35 on: restarts among the releases,
// one with the particles re-sorted at every list build.
TEST(Restart, BondedParticlesContinueBitForBit) {
  expectRestartIsExact("bonded_impact.toml", {}, 50);
  expectRestartIsExact("bonded_impact.toml", {"sph.reorder_interval=1"}, 70);
}

TEST(Restart, ContactContinuesBitForBit) {
  expectRestartIsExact("contact_plate.toml", {}, 60);
}

TEST(Restart, BadRestartFilesAreRejected) {
  const scene::Scene s = loadDeck("taylor_bar.toml", {});
  const fs::path dir = test::scratchPath("ejecta_bad_restart");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path good = dir / "good.h5";
  {
    auto solver = test::makeTestSolver(s);
    solver->step();
    solver->writeCheckpoint(good.string());
  }
  // Truncated to half, and plain garbage.
  const auto size = fs::file_size(good);
  {
    std::ifstream in(good, std::ios::binary);
    std::vector<char> bytes(size);
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    std::ofstream(dir / "truncated.h5", std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(size / 2));
  }
  std::ofstream(dir / "garbage.h5") << "not an HDF5 file\n";
  for (const char* f : {"truncated.h5", "garbage.h5", "missing.h5"}) {
    auto solver = test::makeTestSolver(s);
    EXPECT_THROW(solver->readCheckpoint((dir / f).string()), io::DeckError) << f;
  }
  // Another scene (different counts).
  const scene::Scene other = loadDeck("sph_impact.toml", {});
  auto solver = test::makeTestSolver(other);
  try {
    solver->readCheckpoint(good.string());
    ADD_FAILURE() << "a restart of another scene was accepted";
  } catch (const io::DeckError& e) {
    EXPECT_NE(std::string(e.what()).find("counts differ"), std::string::npos) << e.what();
  }
  // The same counts from a changed deck (density 8.96 -> 2 g/cm^3): refused, naming the line,
  // unless the change is declared (it was accepted silently).
  {
    const scene::Scene changed =
        loadDeck("taylor_bar.toml", {"material.ofhc_copper.density=\"2 g/cm^3\""});
    auto c = test::makeTestSolver(changed);
    try {
      c->readCheckpoint(good.string());
      ADD_FAILURE() << "a restart from a changed deck was accepted";
    } catch (const io::DeckError& e) {
      EXPECT_NE(std::string(e.what()).find("written by a different deck"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("density"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--restart-changed-deck"), std::string::npos);
    }
    EXPECT_NO_THROW(c->readCheckpoint(good.string(), true));
    EXPECT_EQ(c->cycle(), 1);
  }
  // Through the CLI: exit code 2, one message, no output folder.
  const fs::path out = dir / "out";
  const auto r =
      test::runCli({"run", test::sourceDir() + "/inputs/verification/taylor_bar.toml", "--out",
                    out.string(), "--restart", (dir / "truncated.h5").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot restart from this file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(Restart, StopFileEndsWithACheckpointThatContinues) {
  const fs::path dir = test::scratchPath("ejecta_stop_test");
  fs::remove_all(dir);
  const std::string deck = test::sourceDir() + "/inputs/verification/contact_plate.toml";
  const std::string fields = "output.field_interval=\"5 us\"";
  const auto full =
      test::runCli({"run", deck, "--out", (dir / "full").string(), "--quiet", "--set", fields});
  ASSERT_EQ(full.code, 0) << full.err;
  fs::create_directories(dir / "stopped");
  std::ofstream(dir / "stopped" / "STOP") << "";
  const auto st =
      test::runCli({"run", deck, "--out", (dir / "stopped").string(), "--quiet", "--set", fields});
  EXPECT_EQ(st.code, driver::kStoppedExitCode) << st.err;
  ASSERT_TRUE(fs::exists(dir / "stopped" / "restart_0000.h5"));
  EXPECT_FALSE(fs::exists(dir / "stopped" / "STOP"));
  // Continue into the same folder, with field output: the histories and the series go on.
  const auto cont =
      test::runCli({"run", deck, "--out", (dir / "stopped").string(), "--quiet", "--set", fields,
                    "--restart", (dir / "stopped" / "restart_0000.h5").string()});
  ASSERT_EQ(cont.code, 0) << cont.err;
  EXPECT_TRUE(fs::exists(dir / "stopped" / "restart_0001.h5"));  // numbering continues
  auto times = [&](const fs::path& csv) {
    std::ifstream f(csv);
    std::string line;
    std::getline(f, line);
    std::vector<double> t;
    while (std::getline(f, line)) t.push_back(std::stod(line));
    return t;
  };
  const auto t_full = times(dir / "full" / "glstat.csv"),
             t_cont = times(dir / "stopped" / "glstat.csv");
  ASSERT_EQ(t_cont.size(), t_full.size());  // the same rows, none lost or doubled
  for (std::size_t k = 0; k < t_full.size(); ++k) EXPECT_EQ(t_cont[k], t_full[k]) << k;
  // The field series goes on: every snapshot time of the uninterrupted run is in the continued
  // index (plus the stop-time snapshot). Each block of the index lists its own times (the
  // snapshot times are the distinct ones; test_field_output checks each block's increase).
  auto snapshotTimes = [&](const fs::path& xdmf) {
    std::ifstream f(xdmf);
    std::stringstream ss;
    ss << f.rdbuf();
    std::set<double> t;
    const std::string x = ss.str(), tag = "<Time Value=\"";
    for (auto k = x.find(tag); k != std::string::npos; k = x.find(tag, k + 1))
      t.insert(std::stod(x.substr(k + tag.size())));
    return std::vector<double>(t.begin(), t.end());
  };
  const auto f_full = snapshotTimes(dir / "full" / "fields.xdmf");
  const auto f_cont = snapshotTimes(dir / "stopped" / "fields.xdmf");
  EXPECT_EQ(f_cont.size(), f_full.size() + 1);
  for (std::size_t k = 1; k < f_cont.size(); ++k) EXPECT_GT(f_cont[k], f_cont[k - 1]);
  for (double t : f_full) EXPECT_NE(std::find(f_cont.begin(), f_cont.end(), t), f_cont.end()) << t;
  auto hash = [&](const fs::path& p) {
    std::ifstream f(p / "summary.json");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string t = ss.str();
    const auto k = t.find("\"state_hash\"");
    return t.substr(k, 40);
  };
  EXPECT_EQ(hash(dir / "stopped"), hash(dir / "full"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ejecta
