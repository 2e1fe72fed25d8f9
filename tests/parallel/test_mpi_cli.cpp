/// \file
/// `mpirun -np 2 ejecta run` as a user types it: a hexahedron deck ends in the one-rank run's
/// state hash with summary.json saying 2 ranks, and writes the one-rank run's field series; a
/// deck the distributed layer cannot run yet
/// exits 2 with the reason and writes nothing; a numerical failure on a rank exits 3.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/h5.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

int shell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string mpirun(int ranks) {
  return std::string(EJECTA_MPIEXEC) + " --oversubscribe -np " + std::to_string(ranks) + " " +
         EJECTA_BINARY;
}

nlohmann::json summary(const fs::path& out) {
  std::ifstream f(out / "summary.json");
  return nlohmann::json::parse(f);
}

/// `ejecta run deck args` on one rank into `one` and on 2 ranks into `two` (both fresh); true
/// when both exit 0.
bool runOneAndTwoRanks(const std::string& deck, const std::string& args, const fs::path& one,
                       const fs::path& two) {
  fs::remove_all(one), fs::remove_all(two);
  const std::string tail = args + " > /dev/null";
  return shell(std::string(EJECTA_BINARY) + " run " + deck + " --out " + one.string() + tail) ==
             0 &&
         shell(mpirun(2) + " run " + deck + " --out " + two.string() + tail) == 0;
}

/// The restart files of runOneAndTwoRanks continued with `more`: the 2-rank one (in `two`) on 3
/// ranks into `on3`, the one-rank one (in `one`) on one rank into `on1` (both fresh); true when
/// both exit 0.
bool continueOnThreeAndOne(const std::string& deck, const std::string& more, const fs::path& one,
                           const fs::path& two, const fs::path& on3, const fs::path& on1) {
  fs::remove_all(on3), fs::remove_all(on1);
  return shell(mpirun(3) + " run " + deck + " --out " + on3.string() + more + " --restart " +
               (two / "restart_0000.h5").string() + " > /dev/null") == 0 &&
         shell(std::string(EJECTA_BINARY) + " run " + deck + " --out " + on1.string() + more +
               " --restart " + (one / "restart_0000.h5").string() + " > /dev/null") == 0;
}

TEST(DistributedCli, TwoRanksWriteTheOneRankRunsHashAndSayTwoRanks) {
  const std::string deck = test::sourceDir() + "/inputs/verification/taylor_bar.toml";
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"12 us\"' --set "
      "'output.field_interval=\"5 us\"'";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_1"),
                 two = test::scratchPath("ejecta_mpi_cli_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck, args, one, two));
  const nlohmann::json a = summary(one), b = summary(two);
  EXPECT_EQ(b["ranks"], 2);
  EXPECT_EQ(a["ranks"], 1);
  EXPECT_EQ(b["state_hash"], a["state_hash"]);
  EXPECT_EQ(b["counts"]["elements"], a["counts"]["elements"]);
  EXPECT_EQ(b["cycles"], a["cycles"]);
  EXPECT_GT(b["distributed"]["max_ghost_nodes"].get<int>(), 0);
  EXPECT_EQ(b["final_bounding_box_m"], a["final_bounding_box_m"]);  // the model's, not a piece's
  // Glstat of the whole model: the same rows, energies to round-off.
  std::ifstream ga(one / "glstat.csv"), gb(two / "glstat.csv");
  std::string la, lb;
  int rows = 0;
  while (std::getline(ga, la) && std::getline(gb, lb)) {
    if (rows++ == 0) {
      EXPECT_EQ(la, lb) << "header";
      continue;
    }
    const auto fa = test::csvFields(la), fb = test::csvFields(lb);
    ASSERT_EQ(fa.size(), fb.size());
    EXPECT_EQ(fa[0], fb[0]) << "time";
    EXPECT_EQ(fa[1], fb[1]) << "cycle";
    EXPECT_NEAR(std::stod(fa[9]), std::stod(fb[9]), 1e-12 * std::stod(fa[9])) << "total energy";
  }
  EXPECT_GT(rows, 10);
  // Fields: rank 0 writes the gathered model with the one-rank writer: the same series, the
  // same values (the last snapshot at 12 us), one ParaView dataset.
  EXPECT_EQ(b["fields"]["snapshots"], 4);
  EXPECT_EQ(a["fields"]["snapshots"], 4);
  const io::H5File fa = io::H5File::open((one / "fields_0003.h5").string());
  const io::H5File fb = io::H5File::open((two / "fields_0003.h5").string());
  for (const char* d :
       {"/structure/coordinates", "/structure/node/velocity", "/structure/cell/pressure",
        "/structure/cell/von_mises", "/structure/cell/plastic_strain"})
    EXPECT_EQ(fa.readDouble(d), fb.readDouble(d)) << d;
  const io::H5File ma = io::H5File::open((one / "fields_mesh.h5").string());
  const io::H5File mb = io::H5File::open((two / "fields_mesh.h5").string());
  EXPECT_EQ(ma.readInt32("/structure/connectivity"), mb.readInt32("/structure/connectivity"));
  EXPECT_EQ(test::readText(one / "fields.xdmf"), test::readText(two / "fields.xdmf"));
}

/// Every cell's (or particle's) value of a dataset by id over a series' files of snapshot k:
/// the gathered file, or every per-rank file (each owned entity once).
std::map<std::int64_t, std::vector<double>> byId(const fs::path& dir, int k, const char* ids,
                                                 const char* values) {
  std::map<std::int64_t, std::vector<double>> out;
  char one[32];
  std::snprintf(one, sizeof one, "fields_%04d.h5", k);
  std::vector<fs::path> files;
  if (fs::exists(dir / one)) files.push_back(dir / one);
  for (int r = 0;; ++r) {
    char name[40];
    std::snprintf(name, sizeof name, "fields_%04d_r%04d.h5", k, r);
    if (!fs::exists(dir / name)) break;
    files.push_back(dir / name);
  }
  for (const fs::path& f : files) {
    const io::H5File h = io::H5File::open(f.string());
    const io::H5File m =
        io::H5File::open((std::string(ids).find("structure") != std::string::npos &&
                          fs::exists(dir / "fields_mesh.h5") && files.size() == 1)
                             ? (dir / "fields_mesh.h5").string()
                             : f.string());
    const std::vector<std::int64_t> id = std::string(ids) == "/sph/id" ? h.readInt64(ids) : [&] {
      const std::vector<std::int32_t> v = m.readInt32(ids);
      return std::vector<std::int64_t>(v.begin(), v.end());
    }();
    const std::vector<double> v = h.readDouble(values);
    const std::size_t stride = id.empty() ? 0 : v.size() / id.size();
    for (std::size_t i = 0; i < id.size(); ++i) {
      EXPECT_EQ(out.count(id[i]), 0u) << "id " << id[i] << " twice in " << dir;
      out[id[i]] = std::vector<double>(v.begin() + stride * i, v.begin() + stride * (i + 1));
    }
  }
  return out;
}

// output.field_files = "per_rank": each rank writes its owned elements and particles, rank 0
// only the index. The Taylor bar on 3 ranks and the flying SPH blocks on 2 against the
// gathered series on 2: the same snapshots, every element and particle once, values by id
// bit for bit. A restart on 3 ranks continues a 2-rank per-rank series (each file stands
// alone) and leaves no file of a snapshot from another rank count behind.
TEST(DistributedCli, PerRankFieldFilesHoldTheGatheredSeries) {
  const std::string bar = test::sourceDir() + "/inputs/verification/taylor_bar.toml";
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"12 us\"' --set "
      "'output.field_interval=\"5 us\"'";
  const std::string per_rank = " --set 'output.field_files=\"per_rank\"'";
  const fs::path g = test::scratchPath("ejecta_mpi_cli_pr_g"),
                 p = test::scratchPath("ejecta_mpi_cli_pr_p");
  fs::remove_all(g), fs::remove_all(p);
  ASSERT_EQ(shell(mpirun(2) + " run " + bar + " --out " + g.string() + args + " > /dev/null"), 0);
  ASSERT_EQ(
      shell(mpirun(3) + " run " + bar + " --out " + p.string() + args + per_rank + " > /dev/null"),
      0);
  EXPECT_EQ(summary(p)["fields"]["snapshots"], 4);
  EXPECT_FALSE(fs::exists(p / "fields_mesh.h5"));
  EXPECT_TRUE(fs::exists(p / "fields_0003_r0002.h5"));
  for (const char* d : {"/structure/cell/pressure", "/structure/cell/plastic_strain"}) {
    const auto a = byId(g, 3, "/structure/element", d), b = byId(p, 3, "/structure/element", d);
    EXPECT_EQ(a.size(), 4320u);
    EXPECT_EQ(a, b) << d;
  }
  // The index joins the ranks' grids per snapshot.
  {
    const std::string text = test::readText(p / "fields.xdmf");
    EXPECT_NE(text.find("bar (rank 2)"), std::string::npos);
    EXPECT_NE(text.find("fields_0003_r0001.h5:/structure/connectivity"), std::string::npos);
  }
  // Continued on 2 ranks from a 3-rank series: the old snapshots stay in the index; a
  // snapshot rewritten by fewer ranks loses the other run's extra file.
  const std::string more =
      " --quiet --threads 1 --set 'run.end_time=\"22 us\"' --set "
      "'output.field_interval=\"5 us\"'" +
      per_rank + " --restart-changed-deck --restart " + (p / "restart_0000.h5").string();
  std::ofstream(p / "fields_0004_r0002.h5") << "stale";  // as if a 3-rank run had written it
  ASSERT_EQ(shell(mpirun(2) + " run " + bar + " --out " + p.string() + more + " > /dev/null"), 0);
  EXPECT_EQ(summary(p)["fields"]["snapshots"], 7);
  EXPECT_TRUE(fs::exists(p / "fields_0006_r0001.h5"));
  EXPECT_FALSE(fs::exists(p / "fields_0004_r0002.h5"));
  EXPECT_EQ(byId(p, 6, "/structure/element", "/structure/cell/pressure").size(), 4320u);

  // Particles.
  const std::string sph = test::sourceDir() + "/inputs/verification/sph_impact.toml";
  const std::string sargs =
      " --quiet --threads 1 --set 'run.end_time=\"8 us\"' --set "
      "'output.field_interval=\"4 us\"' --set 'particles.0.velocity=[\"1000 m/s\", 0, 0]'";
  const fs::path sg = test::scratchPath("ejecta_mpi_cli_pr_sg"),
                 sp = test::scratchPath("ejecta_mpi_cli_pr_sp");
  fs::remove_all(sg), fs::remove_all(sp);
  ASSERT_EQ(shell(mpirun(2) + " run " + sph + " --out " + sg.string() + sargs + " > /dev/null"), 0);
  ASSERT_EQ(shell(mpirun(2) + " run " + sph + " --out " + sp.string() + sargs + per_rank +
                  " > /dev/null"),
            0);
  const int last = summary(sg)["fields"]["snapshots"].get<int>() - 1;
  EXPECT_EQ(summary(sp)["state_hash"], summary(sg)["state_hash"]);
  for (const char* d : {"/sph/coordinates", "/sph/velocity", "/sph/density"}) {
    const auto a = byId(sg, last, "/sph/id", d), b = byId(sp, last, "/sph/id", d);
    EXPECT_GT(a.size(), 1000u);
    EXPECT_EQ(a, b) << d;
  }
}

// ParaView reads a per-rank series as one dataset: the Taylor bar on 3 ranks against its
// gathered series on 2, every cell's pressure by element id at the last time (pvpython under
// xvfb-run; skipped where they are not installed: packages paraview, python3-paraview, xvfb).
TEST(DistributedCli, PerRankSeriesOpensInParaViewAsOneDataset) {
  EJECTA_NEED_PARAVIEW();
  const std::string bar = test::sourceDir() + "/inputs/verification/taylor_bar.toml";
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"12 us\"' --set "
      "'output.field_interval=\"5 us\"'";
  const fs::path g = test::scratchPath("ejecta_mpi_cli_pv_g"),
                 p = test::scratchPath("ejecta_mpi_cli_pv_p");
  fs::remove_all(g), fs::remove_all(p);
  ASSERT_EQ(shell(mpirun(2) + " run " + bar + " --out " + g.string() + args + " > /dev/null"), 0);
  ASSERT_EQ(shell(mpirun(3) + " run " + bar + " --out " + p.string() + args +
                  " --set 'output.field_files=\"per_rank\"' > /dev/null"),
            0);
  const fs::path script = p / "check.py";
  std::ofstream(script) << R"py(import sys
from paraview.simple import *
from paraview import servermanager
def leaves(o, out):
    if o.IsA("vtkMultiBlockDataSet"):
        for i in range(o.GetNumberOfBlocks()):
            leaves(o.GetBlock(i), out)
    elif o is not None:
        out.append(o)
def cells(path):
    r = XDMFReader(FileNames=[path])
    r.UpdatePipelineInformation()
    times = list(r.TimestepValues)
    r.UpdatePipeline(times[-1])
    ls = []
    leaves(servermanager.Fetch(r), ls)
    vals = {}
    for b in ls:
        ids = b.GetCellData().GetArray("element")
        p = b.GetCellData().GetArray("pressure")
        for i in range(b.GetNumberOfCells()):
            vals[int(ids.GetValue(i))] = p.GetValue(i)
    return len(times), r.GetDataInformation().GetNumberOfCells(), len(ls), vals
a = cells(sys.argv[1])
b = cells(sys.argv[2])
print("TIMES", a[0], b[0], "CELLS", a[1], b[1], "LEAVES", a[2], b[2])
assert a[0] == b[0] == 4 and a[1] == b[1] == 4320 and b[2] == 3
assert a[3] == b[3]
print("OK")
)py";
  const fs::path log = p / "pv.log";
  const int rc =
      shell("xvfb-run -a pvpython '" + script.string() + "' '" + (g / "fields.xdmf").string() +
            "' '" + (p / "fields.xdmf").string() + "' > '" + log.string() + "' 2>&1");
  const std::string text = test::readText(log);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("OK"), std::string::npos) << text;
}

// The Taylor bar with what an analyst adds (a gauge in the bar, two node sets written to
// nodout.csv, a second phase in which the elements stop and the nodes coast, restart files by
// the wall clock) on 2 ranks: nodout.csv and elout.csv are the one-rank run's byte for byte
// (each set's sum is taken in the set's order on rank 0, the gauge sampled by its element's
// owner), the state hash is the one-rank run's, and the wall-clock restarts do not desynchronise
// the ranks (rank 0's clock decides for all).
TEST(DistributedCli, GaugesNodeSetHistoriesAndPhasesOnTwoRanksAreTheOneRankRuns) {
  std::string text = test::readText(test::sourceDir() + "/inputs/verification/taylor_bar.toml");
  text += R"(
[[node_set]]
name = "top"
plane = { axis = "z", at = "23.47 mm" }
history = true

[[node_set]]
name = "bar_nodes"
part = "bar"
all = true
history = true

[[gauge]]
name = "near_impact"
part = "bar"
point = ["1 mm", "0.5 mm", "2 mm"]

[[gauge]]
name = "middle"
part = "bar"
point = ["-2 mm", "1 mm", "12 mm"]

[[phase]]
name = "impact"
systems = ["hex"]

[[phase]]
name = "coast"
start = "9 us"
systems = []
)";
  const fs::path deck = test::scratchPath("ejecta_mpi_cli_outputs.toml");
  std::ofstream(deck) << text;
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"12 us\"' --set output.field_interval=0 "
      "--set 'output.checkpoint_wall_time=\"0.05 s\"'";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_out_1"),
                 two = test::scratchPath("ejecta_mpi_cli_out_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck.string(), args, one, two));
  const nlohmann::json a = summary(one), b = summary(two);
  EXPECT_EQ(b["ranks"], 2);
  EXPECT_EQ(b["state_hash"], a["state_hash"]);
  EXPECT_EQ(b["cycles"], a["cycles"]);
  EXPECT_GE(b["checkpoints"].size(), 1u);  // the final one at least; more as the clock says
  {
    const std::string banner = test::readText(two / "log.txt");
    EXPECT_NE(banner.find("phase    'coast' from 9.0000e-06 s: none"), std::string::npos);
  }
  for (const char* file : {"nodout.csv", "elout.csv"}) {
    const std::string ta = test::readText(one / file), tb = test::readText(two / file);
    EXPECT_GT(std::count(ta.begin(), ta.end(), '\n'), 20) << file;
    EXPECT_EQ(ta, tb) << file;
  }
  // The last restart file written on 2 ranks holds the one-rank layout: the one-rank run reads
  // it (its gauge keys included).
  const std::string last = b["checkpoints"].back().get<std::string>();
  const fs::path on1 = test::scratchPath("ejecta_mpi_cli_out_1b");
  fs::remove_all(on1);
  EXPECT_EQ(shell(std::string(EJECTA_BINARY) + " run " + deck.string() + " --out " + on1.string() +
                  " --quiet --threads 1 --set output.field_interval=0 --set "
                  "'run.end_time=\"14 us\"' --restart-changed-deck --restart " +
                  (two / last).string() + " > /dev/null"),
            0);
}

// SPH on 2 ranks (D-64): two aluminium blocks flying +x through the cut plane as they collide.
// The one-rank run's state hash, particle count and bounding box; the halo did work (ghosts,
// migrations); the last snapshot's particles, matched by id, are the one-rank run's bit for
// bit; the final restart file continued on 3 ranks ends where the one-rank chain ends.
TEST(DistributedCli, SphOnTwoRanksWritesTheOneRankRunsState) {
  const std::string deck = test::sourceDir() + "/inputs/verification/sph_impact.toml";
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"8 us\"' --set "
      "'output.field_interval=\"4 us\"' --set 'particles.0.velocity=[\"1000 m/s\", 0, 0]' "
      "--set 'particles.1.velocity=[\"500 m/s\", 0, 0]'";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_sph_1"),
                 two = test::scratchPath("ejecta_mpi_cli_sph_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck, args, one, two));
  const nlohmann::json a = summary(one), b = summary(two);
  EXPECT_EQ(b["ranks"], 2);
  EXPECT_EQ(b["state_hash"], a["state_hash"]);
  EXPECT_EQ(b["counts"]["particles"], a["counts"]["particles"]);
  EXPECT_EQ(b["cycles"], a["cycles"]);
  EXPECT_EQ(b["final_bounding_box_m"], a["final_bounding_box_m"]);
  EXPECT_GT(b["distributed"]["max_ghost_particles"].get<int>(), 0);
  EXPECT_GT(b["distributed"]["migrated_particles"].get<int>(), 0);
  EXPECT_EQ(b["checkpoints"], a["checkpoints"]);  // the final restart file, restart_0000.h5
  EXPECT_EQ(b["fields"]["snapshots"], a["fields"]["snapshots"]);
  const std::string last =
      "fields_000" + std::to_string(a["fields"]["snapshots"].get<int>() - 1) + ".h5";
  const io::H5File fa = io::H5File::open((one / last).string());
  const io::H5File fb = io::H5File::open((two / last).string());
  const std::vector<std::int64_t> ia = fa.readInt64("/sph/id"), ib = fb.readInt64("/sph/id");
  ASSERT_EQ(ia.size(), ib.size());
  for (const char* d : {"/sph/coordinates", "/sph/velocity", "/sph/pressure"}) {
    const std::vector<double> va = fa.readDouble(d), vb = fb.readDouble(d);
    const std::size_t stride = va.size() / ia.size();
    std::vector<double> by_id_a(va.size()), by_id_b(vb.size());
    for (std::size_t k = 0; k < ia.size(); ++k)
      for (std::size_t c = 0; c < stride; ++c) {
        by_id_a[stride * static_cast<std::size_t>(ia[k]) + c] = va[stride * k + c];
        by_id_b[stride * static_cast<std::size_t>(ib[k]) + c] = vb[stride * k + c];
      }
    EXPECT_EQ(by_id_a, by_id_b) << d;
  }
  // Each restart file continued to 12 us, the 2-rank one on 3 ranks, the one-rank one on one.
  const std::string more = args + " --set 'run.end_time=\"12 us\"' --restart-changed-deck";
  const fs::path on3 = test::scratchPath("ejecta_mpi_cli_sph_3"),
                 on1 = test::scratchPath("ejecta_mpi_cli_sph_1b");
  ASSERT_TRUE(continueOnThreeAndOne(deck, more, one, two, on3, on1));
  EXPECT_EQ(summary(on3)["state_hash"], summary(on1)["state_hash"]);
  EXPECT_EQ(summary(on3)["cycles"], summary(on1)["cycles"]);
}

// Contact on 2 ranks through the CLI (D-69): the one-rank state, rcforc.csv's rows to
// round-off (the ranks' shares summed in rank order), the contacts in summary.json, and the
// final restart file (the one-rank layout) continued on one rank.
TEST(DistributedCli, ContactOnTwoRanksWritesTheOneRankRunsContactRecords) {
  const std::string deck = test::sourceDir() + "/tests/data/contact_on_ranks.toml";
  const std::string args = " --quiet --threads 1 --set 'run.end_time=\"8 us\"'";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_contact_1"),
                 two = test::scratchPath("ejecta_mpi_cli_contact_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck, args, one, two));
  const nlohmann::json a = summary(one), b = summary(two);
  EXPECT_EQ(b["state_hash"], a["state_hash"]);
  // Of the plate's nodes that only contact brings to a rank (D-79), those of faces near the
  // rank's slaves travel: some (the sand and the block rest on the plate), not most (the
  // plate's area is six times their footprints').
  const nlohmann::json& ranks = b["distributed"];
  EXPECT_GT(ranks["max_contact_nodes_travelling"].get<int>(), 0) << ranks;
  EXPECT_LT(2 * ranks["max_contact_nodes_travelling"].get<int>(),
            ranks["max_contact_ghost_nodes"].get<int>())
      << ranks;
  ASSERT_EQ(b["contacts"].size(), 2u);
  for (const char* name : {"sand_on_plate", "block_on_plate"}) {
    const auto ia = a["contacts"][name]["impulse_Ns"].get<std::vector<double>>();
    const auto ib = b["contacts"][name]["impulse_Ns"].get<std::vector<double>>();
    ASSERT_EQ(ia.size(), 3u);
    EXPECT_GT(std::fabs(ia[2]), 0.1) << name << " carries load";
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(ib[d], ia[d], 1e-12 * std::fabs(ia[2])) << name;
  }
  // rcforc.csv: the same rows, every number to round-off.
  std::istringstream ra(test::readText(one / "rcforc.csv")), rb(test::readText(two / "rcforc.csv"));
  std::string la, lb;
  std::size_t rows = 0;
  while (std::getline(ra, la)) {
    ASSERT_TRUE(std::getline(rb, lb));
    if (rows++ == 0) {
      EXPECT_EQ(la, lb);  // the header
      continue;
    }
    std::istringstream ca(la), cb(lb);
    std::string fa, fb;
    while (std::getline(ca, fa, ',')) {
      ASSERT_TRUE(std::getline(cb, fb, ','));
      char* end = nullptr;
      const double va = std::strtod(fa.c_str(), &end);
      if (end == fa.c_str()) {
        EXPECT_EQ(fa, fb);  // the contact's name
        continue;
      }
      EXPECT_NEAR(std::strtod(fb.c_str(), nullptr), va, 1e-9 * std::max(1.0, std::fabs(va)))
          << "rcforc row " << rows;
    }
  }
  EXPECT_GT(rows, 10u);
  // The 2-rank restart file continued on one rank ends as the one-rank chain does.
  const std::string more = args + " --set 'run.end_time=\"12 us\"' --restart-changed-deck";
  const fs::path on1 = test::scratchPath("ejecta_mpi_cli_contact_1b"),
                 chain = test::scratchPath("ejecta_mpi_cli_contact_1c");
  fs::remove_all(on1), fs::remove_all(chain);
  for (const auto& [from, to] : {std::pair{two, on1}, std::pair{one, chain}})
    ASSERT_EQ(shell(std::string(EJECTA_BINARY) + " run " + deck + " --out " + to.string() + more +
                    " --restart " + (from / "restart_0000.h5").string() + " > /dev/null"),
              0);
  EXPECT_EQ(summary(on1)["state_hash"], summary(chain)["state_hash"]);
}

// Gauges in converting elements on ranks (D-70): each follows the particle born in its element
// nearest its tracer (chosen by one min-loc over the ranks), sampled by that particle's owner
// wherever it migrates: elout.csv is the one-rank file byte for byte, and the restart file
// carries which particle each gauge follows.
TEST(DistributedCli, GaugesFollowTheirConvertedElementsParticlesOnTwoRanks) {
  std::string text =
      test::readText(test::sourceDir() + "/inputs/verification/charge_conversion.toml");
  text += R"(
[[gauge]]
name = "charge_centre"
part = "charge"
point = ["0.5 mm", "0.5 mm", "-3 mm"]

[[gauge]]
name = "charge_corner"
part = "charge"
point = ["-5 mm", "4 mm", "-1 mm"]

[[gauge]]
name = "plate"
part = "plate"
point = ["2 mm", "1 mm", "2 mm"]
)";
  const fs::path deck = test::scratchPath("ejecta_mpi_cli_gauges.toml");
  std::ofstream(deck) << text;
  const std::string args = " --quiet --threads 1";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_gauges_1"),
                 two = test::scratchPath("ejecta_mpi_cli_gauges_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck.string(), args, one, two));
  EXPECT_EQ(summary(two)["state_hash"], summary(one)["state_hash"]);
  const std::string a = test::readText(one / "elout.csv"), b = test::readText(two / "elout.csv");
  EXPECT_EQ(b, a);
  // By the end the charge's gauges follow particles (status "particle", a particle id); the
  // plate's stays on its element.
  std::istringstream rows(a);
  std::map<std::string, std::string> last;
  for (std::string row; std::getline(rows, row);)
    if (const auto c = row.find(','); c != std::string::npos)
      last[row.substr(c + 1, row.find(',', c + 1) - c - 1)] = row;
  for (const char* g : {"charge_centre", "charge_corner"}) {
    EXPECT_NE(last[g].find(",particle,"), std::string::npos) << last[g];
    EXPECT_EQ(last[g].substr(last[g].rfind(',') + 1).find('-'), std::string::npos) << last[g];
  }
  EXPECT_NE(last["plate"].find(",active,"), std::string::npos) << last["plate"];
  // The 2-rank restart file, continued on one rank, follows the same particles.
  const std::string more = args + " --set 'run.end_time=\"14 us\"' --restart-changed-deck";
  const fs::path on1 = test::scratchPath("ejecta_mpi_cli_gauges_1b"),
                 chain = test::scratchPath("ejecta_mpi_cli_gauges_1c");
  fs::remove_all(on1), fs::remove_all(chain);
  for (const auto& [from, to] : {std::pair{two, on1}, std::pair{one, chain}})
    ASSERT_EQ(shell(std::string(EJECTA_BINARY) + " run " + deck.string() + " --out " + to.string() +
                    more + " --restart " + (from / "restart_0000.h5").string() + " > /dev/null"),
              0);
  EXPECT_EQ(test::readText(on1 / "elout.csv"), test::readText(chain / "elout.csv"));
}

// A restart written on 2 ranks continues on 3, and ends where the one-rank chain (the same
// restart on one rank) ends.
TEST(DistributedCli, ARestartWrittenOnTwoRanksContinuesOnThree) {
  const std::string deck = test::sourceDir() + "/inputs/verification/taylor_bar.toml";
  const std::string args = " --quiet --threads 1 --set output.field_interval=0";
  const fs::path a = test::scratchPath("ejecta_mpi_cli_rs_a"),
                 b = test::scratchPath("ejecta_mpi_cli_rs_b");
  const fs::path c = test::scratchPath("ejecta_mpi_cli_rs_c"),
                 d = test::scratchPath("ejecta_mpi_cli_rs_d");
  for (const fs::path& p : {a, b, c, d}) fs::remove_all(p);
  const std::string first = " --set 'run.end_time=\"12 us\"'";
  const std::string second = " --set 'run.end_time=\"25 us\"' --restart-changed-deck --restart ";
  ASSERT_EQ(
      shell(mpirun(2) + " run " + deck + " --out " + a.string() + args + first + " > /dev/null"),
      0);
  ASSERT_TRUE(fs::exists(a / "restart_0000.h5"));
  ASSERT_EQ(shell(mpirun(3) + " run " + deck + " --out " + b.string() + args + second +
                  (a / "restart_0000.h5").string() + " > /dev/null"),
            0);
  ASSERT_EQ(shell(std::string(EJECTA_BINARY) + " run " + deck + " --out " + c.string() + args +
                  first + " > /dev/null"),
            0);
  ASSERT_EQ(shell(std::string(EJECTA_BINARY) + " run " + deck + " --out " + d.string() + args +
                  second + (c / "restart_0000.h5").string() + " > /dev/null"),
            0);
  const nlohmann::json on3 = summary(b), on1 = summary(d);
  EXPECT_EQ(on3["ranks"], 3);
  EXPECT_EQ(on3["state_hash"], on1["state_hash"]);
  EXPECT_EQ(on3["cycles"], on1["cycles"]);
  EXPECT_EQ(on3["restarted_from"], (a / "restart_0000.h5").string());
  EXPECT_NEAR(on3["energies_J"]["energy_ratio"].get<double>(),
              on1["energies_J"]["energy_ratio"].get<double>(), 1e-12);
}

// A STOP file in the output folder stops every rank together (rank 0 sees it; one reduction
// every 16 cycles): exit 4, status "stopped", the file removed, a restart file that continues
// on 2 ranks to the uninterrupted one-rank run's state hash.
TEST(DistributedCli, AStopFileStopsEveryRankAtARestartThatContinues) {
  const std::string deck = test::sourceDir() + "/inputs/verification/taylor_bar.toml";
  const std::string args =
      " --quiet --threads 1 --set output.field_interval=0 --set 'run.end_time=\"12 us\"'";
  const fs::path stop = test::scratchPath("ejecta_mpi_cli_stop"),
                 on = test::scratchPath("ejecta_mpi_cli_stop_on"),
                 one = test::scratchPath("ejecta_mpi_cli_stop_1");
  for (const fs::path& p : {stop, on, one}) fs::remove_all(p);
  fs::create_directories(stop);
  std::ofstream(stop / "STOP").put('\n');
  EXPECT_EQ(shell(mpirun(2) + " run " + deck + " --out " + stop.string() + args + " > /dev/null"),
            4);
  EXPECT_FALSE(fs::exists(stop / "STOP"));
  const nlohmann::json a = summary(stop);
  EXPECT_EQ(a["status"], "stopped");
  EXPECT_EQ(a["cycles"], 16);
  ASSERT_TRUE(fs::exists(stop / "restart_0000.h5"));
  ASSERT_EQ(shell(mpirun(2) + " run " + deck + " --out " + on.string() + args + " --restart " +
                  (stop / "restart_0000.h5").string() + " > /dev/null"),
            0);
  ASSERT_EQ(shell(std::string(EJECTA_BINARY) + " run " + deck + " --out " + one.string() + args +
                  " > /dev/null"),
            0);
  EXPECT_EQ(summary(on)["state_hash"], summary(one)["state_hash"]);
  EXPECT_EQ(summary(on)["status"], "completed");
}

// The small land mine bed on 2 ranks through the CLI (D-72): bonded particles in its adaptable
// and transition zones, the charge converting at 10.5 us, the soil releasing by strain, contact
// with the plate, two symmetry planes (the ejecta reach the plate later). The one-rank state,
// counts and energies (to round-off), and the 2-rank restart file continued on 3 ranks ending as
// the one-rank chain does.
TEST(DistributedCli, TheLandmineBedOnTwoRanksIsTheOneRankRun) {
  const std::string deck = test::sourceDir() + "/inputs/landmine/small_flat_plate.toml";
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"30 us\"' --set output.field_interval=0";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_landmine_1"),
                 two = test::scratchPath("ejecta_mpi_cli_landmine_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck, args, one, two));
  const nlohmann::json a = summary(one), b = summary(two);
  EXPECT_EQ(b["state_hash"], a["state_hash"]);
  EXPECT_EQ(b["counts"], a["counts"]);
  EXPECT_GT(a["counts"]["converted_elements"].get<int>(), 100);  // charge and released soil
  EXPECT_GT(a["counts"]["bonded_particles"].get<int>(), 100);    // still bonded
  const double total = a["energies_J"]["total"].get<double>();
  EXPECT_NEAR(b["energies_J"]["total"].get<double>(), total, 1e-12 * total);
  const std::string more = args + " --set 'run.end_time=\"40 us\"' --restart-changed-deck";
  const fs::path on3 = test::scratchPath("ejecta_mpi_cli_landmine_3"),
                 chain = test::scratchPath("ejecta_mpi_cli_landmine_1b");
  ASSERT_TRUE(continueOnThreeAndOne(deck, more, one, two, on3, chain));
  EXPECT_EQ(summary(on3)["state_hash"], summary(chain)["state_hash"]);
}

// The same bed with the charge's ellipsoidal h (h = "auto", D-76): the shapes travel with
// migrating particles and ghosts, ghosts evolve theirs from the traded rates, and the lists'
// ellipsoidal test reads them: the one-rank state on 2 ranks.
TEST(DistributedCli, EllipsoidalSmoothingOnTwoRanksIsTheOneRankRun) {
  const std::string deck = test::sourceDir() + "/inputs/landmine/small_flat_plate.toml";
  const std::string args =
      " --quiet --threads 1 --set 'run.end_time=\"30 us\"' --set output.field_interval=0"
      " --set 'part.charge.conversion.h=\"auto\"' --set part.charge.sph.cslh=1.2";
  const fs::path one = test::scratchPath("ejecta_mpi_cli_auto_1"),
                 two = test::scratchPath("ejecta_mpi_cli_auto_2");
  ASSERT_TRUE(runOneAndTwoRanks(deck, args, one, two));
  EXPECT_EQ(summary(two)["state_hash"], summary(one)["state_hash"]);
  EXPECT_EQ(summary(two)["counts"], summary(one)["counts"]);
  // The 2-rank restart (the shapes of the last list build laid out by particle id) continued
  // on 3 ranks ends as the one-rank chain does.
  const std::string more = args + " --set 'run.end_time=\"36 us\"' --restart-changed-deck";
  const fs::path on3 = test::scratchPath("ejecta_mpi_cli_auto_3"),
                 chain = test::scratchPath("ejecta_mpi_cli_auto_1b");
  ASSERT_TRUE(continueOnThreeAndOne(deck, more, one, two, on3, chain));
  EXPECT_EQ(summary(on3)["state_hash"], summary(chain)["state_hash"]);
}

TEST(DistributedCli, ABadDeckExitsTwoOnEveryRankAndWritesNothing) {
  // A contact naming a part the deck does not have: every rank reads the deck and refuses it,
  // naming the override that says so, before anything is written.
  const fs::path out = test::scratchPath("ejecta_mpi_cli_refused");
  fs::remove_all(out);
  const fs::path err = test::scratchPath("ejecta_mpi_cli_refused.err");
  const int rc =
      shell(mpirun(2) + " run " + test::sourceDir() +
            "/inputs/verification/charge_conversion.toml --threads 1 --out " + out.string() +
            " --set 'contact.0.surface=\"nowhere\"' 2> " + err.string() + " > /dev/null");
  EXPECT_EQ(rc, 2);
  EXPECT_FALSE(fs::exists(out));
  const std::string text = test::readText(err);
  EXPECT_NE(text.find("--set contact.0.surface=\"nowhere\":1:1: error: contact 'charge_on_plate'"),
            std::string::npos)
      << text;
}

TEST(DistributedCli, ANumericalFailureOnARankEndsEveryRankWithThree) {
  // A lone element stepped at 0.9 L / c, above its own bound of 0.58 L / c, inverts in a few
  // cycles on any rank count.
  const std::string deck = test::sourceDir() + "/tests/data/lone_element.toml";
  const fs::path out = test::scratchPath("ejecta_mpi_cli_fail");
  fs::remove_all(out);
  EXPECT_EQ(shell(mpirun(2) + " run " + deck + " --out " + out.string() +
                  " --quiet --threads 1 > /dev/null 2>&1"),
            3);
}

}  // namespace
}  // namespace ejecta
