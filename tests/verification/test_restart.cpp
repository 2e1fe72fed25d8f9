/// \file
/// Restart: N cycles + checkpoint + restart + N cycles equals 2N cycles bit for bit (state_hash)
/// for FEM, SPH (with particle re-sorting across the restart) and contact scenes, on every
/// backend; corrupt, truncated and mismatched restart files are rejected with exit code 2; a
/// STOP file ends a run with a checkpoint that continues to the same result.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
  const fs::path file = fs::temp_directory_path() / ("ejecta_restart_" + deck + ".h5");
  {
    auto half = test::makeTestSolver(s);
    for (int k = 0; k < n; ++k) half->step();
    half->writeCheckpoint(file.string(), s.deck_hash);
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

TEST(Restart, ContactContinuesBitForBit) {
  expectRestartIsExact("contact_plate.toml", {}, 60);
}

TEST(Restart, BadRestartFilesAreRejected) {
  const scene::Scene s = loadDeck("taylor_bar.toml", {});
  const fs::path dir = fs::temp_directory_path() / "ejecta_bad_restart";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path good = dir / "good.h5";
  {
    auto solver = test::makeTestSolver(s);
    solver->step();
    solver->writeCheckpoint(good.string(), s.deck_hash);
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
  const fs::path dir = fs::temp_directory_path() / "ejecta_stop_test";
  fs::remove_all(dir);
  const std::string deck = test::sourceDir() + "/inputs/verification/contact_plate.toml";
  const auto full = test::runCli({"run", deck, "--out", (dir / "full").string(), "--quiet"});
  ASSERT_EQ(full.code, 0) << full.err;
  fs::create_directories(dir / "stopped");
  std::ofstream(dir / "stopped" / "STOP") << "";
  const auto st = test::runCli({"run", deck, "--out", (dir / "stopped").string(), "--quiet"});
  EXPECT_EQ(st.code, driver::kStoppedExitCode) << st.err;
  ASSERT_TRUE(fs::exists(dir / "stopped" / "restart_0000.h5"));
  EXPECT_FALSE(fs::exists(dir / "stopped" / "STOP"));
  const auto cont = test::runCli({"run", deck, "--out", (dir / "cont").string(), "--quiet",
                                  "--restart", (dir / "stopped" / "restart_0000.h5").string()});
  ASSERT_EQ(cont.code, 0) << cont.err;
  auto hash = [&](const fs::path& p) {
    std::ifstream f(p / "summary.json");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string t = ss.str();
    const auto k = t.find("\"state_hash\"");
    return t.substr(k, 40);
  };
  EXPECT_EQ(hash(dir / "cont"), hash(dir / "full"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ejecta
