/// \file
/// Field output: the XDMF index parses as XML (balanced tags), every HDF5 path it names exists
/// with the shape it states, times increase, connectivity stays in range, particle counts per
/// step match the state; float32 output; and a run killed with SIGKILL mid-series leaves an
/// index naming only complete files.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/fields/initial_state.hpp"
#include "core/io/h5.hpp"
#include "core/io/histories.hpp"
#include "core/scene/gauge_reader.hpp"
#include "core/scene/scene_builder.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "tests/support/decks.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Well-formedness: every element closed in order (prolog and self-closing tags allowed).
bool balancedXml(const std::string& x, std::string& why) {
  std::vector<std::string> open;
  const std::regex tag(R"re(<(/?)([A-Za-z_][\w.-]*)([^<>]*?)(/?)>)re");
  std::size_t pos = x.find("?>");
  if (x.rfind("<?xml", 0) != 0 || pos == std::string::npos) {
    why = "no XML declaration";
    return false;
  }
  for (auto it = std::sregex_iterator(x.begin() + static_cast<long>(pos) + 2, x.end(), tag);
       it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    if (m[4] == "/") continue;  // <X ... />
    if (m[1] == "/") {
      if (open.empty() || open.back() != m[2]) {
        why = "unbalanced </" + m[2].str() + ">";
        return false;
      }
      open.pop_back();
    } else {
      open.push_back(m[2]);
    }
  }
  if (!open.empty()) why = "unclosed <" + open.back() + ">";
  return open.empty();
}

struct Series {
  std::vector<double> times;
  std::vector<std::uint64_t> particles;        ///< per step (0 when no sph grid)
  std::vector<std::vector<std::int64_t>> ids;  ///< per step: the particles' persistent ids
  int items = 0;
};

/// Checks every DataItem against its HDF5 file and every HyperSlab against its dataset;
/// returns what the index describes (times: the distinct snapshot times, ascending; particles
/// and ids: per snapshot file, in file order).
Series checkSeries(const fs::path& dir, int expect_precision) {
  Series s;
  const std::string x = slurp(dir / "fields.xdmf");
  std::string why;
  EXPECT_TRUE(balancedXml(x, why)) << why;
  // Each block is a Temporal collection whose times increase.
  const std::regex time(R"re(<Time Value="([^"]+)"/>)re");
  std::set<double> all_times;
  std::size_t pos = 0;
  const std::string temporal = "CollectionType=\"Temporal\">";
  while ((pos = x.find(temporal, pos)) != std::string::npos) {
    const std::size_t end = x.find(temporal, pos + 1);
    const std::string block = x.substr(pos, end == std::string::npos ? end : end - pos);
    double last = -1;
    for (auto it = std::sregex_iterator(block.begin(), block.end(), time);
         it != std::sregex_iterator(); ++it) {
      const double t = std::stod((*it)[1]);
      EXPECT_GT(t, last) << "a block's times must increase";
      last = t;
      all_times.insert(t);
    }
    pos += 1;
  }
  s.times.assign(all_times.begin(), all_times.end());
  // A HyperSlab's rows lie inside its dataset: start + count <= rows.
  const std::regex slab(
      R"re(<DataItem ItemType="HyperSlab" Dimensions="(\d+)[^"]*" Type="HyperSlab"><DataItem Dimensions="3 \d" Format="XML">(\d+) [^<]*</DataItem><DataItem Dimensions="(\d+))re");
  for (auto it = std::sregex_iterator(x.begin(), x.end(), slab); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    EXPECT_LE(std::stoull(m[2]) + std::stoull(m[1]), std::stoull(m[3])) << m[0];
  }
  const std::regex item(
      R"re(<DataItem Dimensions="([^"]+)" NumberType="(\w+)" Precision="(\d)" Format="HDF">([^:<]+):([^<]+)</DataItem>)re");
  std::set<std::string> seen;
  for (auto it = std::sregex_iterator(x.begin(), x.end(), item); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    ++s.items;
    if (!seen.insert(m[4].str() + ":" + m[5].str()).second) continue;  // checked already
    const fs::path file = dir / m[4].str();                            // relative to the index
    EXPECT_TRUE(fs::exists(file)) << file;
    if (!fs::exists(file)) continue;
    io::H5File h = io::H5File::open(file.string());
    const std::string path = m[5];
    EXPECT_TRUE(h.exists(path)) << file << ":" << path;
    if (!h.exists(path)) continue;
    std::vector<std::uint64_t> dims;
    std::istringstream ds(m[1]);
    for (std::uint64_t d; ds >> d;) dims.push_back(d);
    EXPECT_EQ(h.dims(path), dims) << path;
    if (m[2] == "Float" && path.find("coordinates") == std::string::npos) {
      EXPECT_EQ(std::stoi(m[3]), expect_precision) << path;
    }
    if (path == "/structure/connectivity") {
      // Once per run, each part's cells counted from its first node: every entry is a node
      // index below the node count.
      EXPECT_EQ(m[4].str(), "fields_mesh.h5");
      const auto conn = h.readInt64(path);
      const auto slabs = h.readInt64("/structure/node_slabs");
      std::int64_t most = 0;
      for (std::size_t k = 2; k < slabs.size(); k += 3) most = std::max(most, slabs[k]);
      std::size_t bad = 0;
      for (auto c : conn) bad += (c >= 0 && c < most) ? 0 : 1;
      EXPECT_EQ(bad, 0u) << "connectivity out of range";
    }
    if (path == "/sph/connectivity") {
      const auto ids = h.readInt64(path);
      std::size_t bad = 0;
      for (std::size_t i = 0; i < ids.size(); ++i)
        bad += ids[i] == static_cast<std::int64_t>(i) ? 0 : 1;
      EXPECT_EQ(bad, 0u) << "sph connectivity is not 0..N-1";
      s.particles.push_back(ids.size());
      EXPECT_EQ(all_times.count(h.attributeDouble("time")), 1u);
    }
    if (path == "/sph/id") s.ids.push_back(h.readInt64(path));
  }
  return s;
}

const std::string kDeck = "/inputs/verification/contact_plate.toml";

TEST(FieldOutput, SeriesReadsBackThroughTheHdf5Api) {
  const fs::path out = test::scratchPath("ejecta_fields_test");
  fs::remove_all(out);
  const auto r = test::runCli({"run", test::sourceDir() + kDeck, "--out", out.string(), "--quiet",
                               "--set", "output.field_interval=\"5 us\""});
  ASSERT_EQ(r.code, 0) << r.err;
  const Series s = checkSeries(out, 8);
  // t = 0, 5, ..., 30 us.
  ASSERT_EQ(s.times.size(), 7u);
  // The hexahedra's connectivity is written once (fields_mesh.h5), not with every snapshot.
  for (int k = 0; k < 7; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "fields_%04d.h5", k);
    EXPECT_FALSE(io::H5File::open((out / name).string()).exists("/structure/connectivity"));
  }
  EXPECT_NEAR(s.times.back(), 30e-6, 1e-12);
  ASSERT_EQ(s.particles.size(), 7u);
  for (auto n : s.particles) EXPECT_EQ(n, 2048u);  // 16 x 16 x 8 sand particles
  // Persistent ids: the same set in every step (the particles are re-sorted in between, so the
  // order may change), each id once.
  ASSERT_EQ(s.ids.size(), 7u);
  std::vector<std::int64_t> first = s.ids.front();
  std::sort(first.begin(), first.end());
  EXPECT_EQ(std::adjacent_find(first.begin(), first.end()), first.end()) << "an id twice";
  for (std::vector<std::int64_t> ids : s.ids) {
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(ids, first);
  }
  EXPECT_GT(s.items, 7 * 10);
  // Fields select and float32 shrinks the files.
  const fs::path out32 = test::scratchPath("ejecta_fields_test32");
  fs::remove_all(out32);
  const auto r32 = test::runCli({"run", test::sourceDir() + kDeck, "--out", out32.string(),
                                 "--quiet", "--set", "output.field_interval=\"10 us\"", "--set",
                                 "output.field_precision=\"float\""});
  ASSERT_EQ(r32.code, 0) << r32.err;
  checkSeries(out32, 4);
  EXPECT_LT(fs::file_size(out32 / "fields_0001.h5"), fs::file_size(out / "fields_0001.h5"));
  fs::remove_all(out);
  fs::remove_all(out32);
}

/// Runs cmd in the background, waits (up to 10 min) until `ready` exists, sends it SIG<sig> and
/// returns its exit status (128 + the signal when it died of one).
int runAndSignal(const std::string& cmd, const fs::path& ready, const std::string& sig) {
  const std::string script = cmd + " > /dev/null 2>&1 & pid=$!; i=0; while [ ! -e '" +
                             ready.string() +
                             "' ] && [ $i -lt 6000 ] && kill -0 $pid 2>/dev/null; do sleep 0.1; "
                             "i=$((i+1)); done; kill -s " +
                             sig + " $pid; wait $pid";
  const int rc = std::system(script.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(FieldOutput, KilledRunLeavesAReadableSeries) {
  const fs::path out = test::scratchPath("ejecta_fields_killed");
  fs::remove_all(out);
  // A snapshot every cycle of a long run, killed with SIGKILL once its second checkpoint exists
  // (waiting on the file, not on a clock: a sanitizer build is 30x slower).
  const std::string cmd = std::string(EJECTA_BINARY) + " run " + test::sourceDir() + kDeck +
                          " --out " + out.string() +
                          " --quiet --set run.end_time=\"10 ms\" --set "
                          "output.field_interval=\"1 ns\" --set output.checkpoint_cycles=7 "
                          "--set output.history_interval=\"1 ns\"";
  const int rc = runAndSignal(cmd, out / "restart_0001.h5", "KILL");
  ASSERT_NE(rc, 0) << "the run should have been killed";
  ASSERT_TRUE(fs::exists(out / "fields.xdmf"));
  // Histories are flushed per row (issue 17): glstat.csv holds a row for every cycle up to the
  // second checkpoint (cycle 14), each complete but perhaps the one being written, and the log
  // holds the banner.
  {
    std::ifstream g(out / "glstat.csv");
    std::string header, line;
    ASSERT_TRUE(std::getline(g, header));
    const auto commas = std::count(header.begin(), header.end(), ',');
    std::vector<std::string> rows;
    while (std::getline(g, line)) rows.push_back(line);
    ASSERT_GE(rows.size(), 15u) << "rows for cycles 0..14 were not flushed";
    for (std::size_t i = 0; i + 1 < rows.size(); ++i)
      EXPECT_EQ(std::count(rows[i].begin(), rows[i].end(), ','), commas) << rows[i];
    std::ifstream l(out / "log.txt");
    std::stringstream ls;
    ls << l.rdbuf();
    EXPECT_NE(ls.str().find("initial dt"), std::string::npos) << ls.str().substr(0, 200);
  }
  const Series s = checkSeries(out, 8);
  EXPECT_GE(s.times.size(), 2u);
  std::printf("killed run: %zu complete snapshots in the index\n", s.times.size());
  // The last complete checkpoint loads (a half-written one is only ever a .tmp file).
  fs::path last;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".h5" && e.path().filename().string().rfind("restart_", 0) == 0 &&
        (last.empty() || e.path().filename() > last.filename()))
      last = e.path();
  ASSERT_FALSE(last.empty()) << "no checkpoint survived";
  io::Deck deck = io::Deck::fromFile(test::sourceDir() + kDeck);
  const scene::Scene sc = scene::buildScene(deck);
  auto solver = test::makeTestSolver(sc);
  // (The run's deck had overrides: a changed deck, accepted on purpose.)
  EXPECT_NO_THROW(solver->readCheckpoint(last.string(), true)) << last;
  EXPECT_GT(solver->cycle(), 0);
  fs::remove_all(out);
}

TEST(FieldOutput, SigtermStopsWithACheckpoint) {
  const fs::path out = test::scratchPath("ejecta_sigterm");
  fs::remove_all(out);
  // SIGTERM once the run has written its log (its handlers are set before the set-up).
  const std::string cmd = std::string(EJECTA_BINARY) + " run " + test::sourceDir() + kDeck +
                          " --out " + out.string() + " --quiet --set run.end_time=\"10 ms\"";
  const int rc = runAndSignal(cmd, out / "log.txt", "TERM");
  EXPECT_EQ(rc, 4);  // driver::kStoppedExitCode
  EXPECT_TRUE(fs::exists(out / "restart_0000.h5"));
  std::ifstream f(out / "summary.json");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_NE(ss.str().find("\"status\": \"stopped\""), std::string::npos) << ss.str().substr(0, 300);
  fs::remove_all(out);
}

TEST(FieldOutput, PlotCommandWritesPngs) {
  const fs::path out = test::scratchPath("ejecta_plot_test");
  fs::remove_all(out);
  ASSERT_EQ(test::runCli({"run", test::sourceDir() + kDeck, "--out", out.string(), "--quiet"}).code,
            0);
  const auto r = test::runCli({"plot", out.string()});
  const bool matplotlib =
      std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
  if (matplotlib) {
    EXPECT_EQ(r.code, 0) << r.err;
    for (const char* png : {"energies.png", "impulse.png", "particles.png"}) {
      ASSERT_TRUE(fs::exists(out / png)) << png;
      std::ifstream f(out / png, std::ios::binary);
      char sig[8] = {};
      f.read(sig, 8);
      EXPECT_EQ(std::string(sig + 1, 3), "PNG") << png;
    }
  } else {  // a clear error, not a traceback
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("python3-matplotlib"), std::string::npos) << r.err;
  }
  EXPECT_EQ(test::runCli({"plot", (out / "nowhere").string()}).code, 2);
  fs::remove_all(out);
}

/// A free 10 mm steel block (2 x 2 x 2 cells) translating at (10, 0, -5) m/s for 10 us,
/// sampled every 1 us, with the deck tables `extra`: written as dir/block.toml, run into
/// dir/out. Returns the exit code.
int runTranslatingBlock(const fs::path& dir, const std::string& extra) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "block.toml")
      << "[run]\nend_time = \"10 us\"\n[output]\nhistory_interval = \"1 us\"\n"
         "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
         "youngs_modulus = 2e11\npoisson_ratio = 0.3\n[[part]]\nname = \"block\"\n"
         "material = \"steel\"\n[[mesh]]\ngenerator = \"box\"\npart = \"block\"\n"
         "min = [0, 0, 0]\nmax = [0.01, 0.01, 0.01]\ncells = [2, 2, 2]\n"
         "[[initial_velocity]]\npart = \"block\"\nvelocity = [10, 0, -5]\n"
      << extra;
  const auto r = test::runCli(
      {"run", (dir / "block.toml").string(), "--out", (dir / "out").string(), "--quiet"});
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code;
}

/// nodout.csv (issue 17): a node set with history = true gets its mean displacement, velocity
/// and acceleration per history row. A free block in uniform translation has displacement v t
/// (to round-off: x advances by dt v each step), velocity v and acceleration 0.
TEST(Histories, NodoutFollowsAFreeTranslation) {
  const fs::path dir = test::scratchPath("ejecta_nodout");
  ASSERT_EQ(runTranslatingBlock(dir,
                                "[[node_set]]\nname = \"top\"\n"
                                "plane = { axis = \"z\", at = 0.01 }\nhistory = true\n"),
            0);
  std::ifstream csv(dir / "out" / "nodout.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "time [s],node_set,displacement_x [m],displacement_y [m],displacement_z [m],"
            "velocity_x [m/s],velocity_y [m/s],velocity_z [m/s],acceleration_x [m/s^2],"
            "acceleration_y [m/s^2],acceleration_z [m/s^2]");
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> v = test::csvFields(line);
    ASSERT_EQ(v.size(), 11u) << line;
    EXPECT_EQ(v[1], "top");
    const double t = std::stod(v[0]);
    EXPECT_NEAR(std::stod(v[2]), 10.0 * t, 1e-12) << line;
    EXPECT_NEAR(std::stod(v[4]), -5.0 * t, 1e-12) << line;
    EXPECT_NEAR(std::stod(v[5]), 10.0, 1e-9) << line;
    EXPECT_NEAR(std::stod(v[7]), -5.0, 1e-9) << line;
    EXPECT_NEAR(std::stod(v[8]), 0.0, 1e-3) << line;  // m/s^2: no force acts (round-off)
    ++rows;
  }
  EXPECT_GE(rows, 10);
  fs::remove_all(dir);
}

/// A gauge given by a point (issue 17) is a tracer: located once in the undeformed mesh, it
/// rides at its natural coordinates, so under an affine motion x = A X + b (which a trilinear
/// element reproduces exactly) it sits at A p + b, in a regular or a distorted mesh; its row
/// reports its own element's stress.
TEST(Histories, GaugeTracerRidesAnAffineMotionAndReportsItsElement) {
  const std::string deck =
      test::elasticBoxDeck(2, "10 mm", "1 us", "{ form = \"viscous\", coefficient = 0.1 }",
                           "[[gauge]]\nname = \"tracer\"\n"
                           "point = [\"6.1 mm\", \"2.7 mm\", \"8.3 mm\"]\n");
  scene::Scene s = test::sceneFromString(deck);
  ASSERT_EQ(s.gauges.size(), 1u);
  // The regular 2 x 2 x 2 box: the element centred at (7.5, 2.5, 7.5) mm holds the point, at
  // xi = (p - centre) / 2.5 mm.
  const Real p[3] = {6.1e-3, 2.7e-3, 8.3e-3};
  const Real centre[3] = {7.5e-3, 2.5e-3, 7.5e-3};
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(s.gauges[0].xi[a], (p[a] - centre[a]) / 2.5e-3, 1e-12) << a;
  // Distort the mesh (the interior node moves off the centre) and locate the point again.
  for (Index n = 0; n < s.mesh.nodeCount(); ++n) {
    Real* X = &s.mesh.x[3 * n];
    if (std::fabs(X[0] - 5e-3) + std::fabs(X[1] - 5e-3) + std::fabs(X[2] - 5e-3) < 1e-9)
      X[0] += 1.1e-3, X[1] -= 0.7e-3, X[2] += 0.4e-3;
  }
  Real xi[3];
  const Index e = scene::locatePoint(s.mesh, p, -1, xi);
  ASSERT_GE(e, 0);
  Real N[8], back[3] = {0, 0, 0};  // the natural coordinates map back onto the point
  fem::hex8ShapeFunctions(xi[0], xi[1], xi[2], N);
  for (int I = 0; I < 8; ++I)
    for (int a = 0; a < 3; ++a) back[a] += N[I] * s.mesh.x[3 * s.mesh.conn[8 * e + I] + a];
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(back[a], p[a], 1e-15) << a;
  s.gauges[0].element = e;
  for (int a = 0; a < 3; ++a) s.gauges[0].xi[a] = xi[a];
  State st;
  initializeState(s, st);
  const Real A[3][3] = {{1.02, 0.05, -0.01}, {-0.03, 0.97, 0.04}, {0.02, 0.01, 1.05}};
  const Real b[3] = {1e-3, -2e-3, 5e-4};
  auto x = hostEdit(st.nodes.position());
  for (Index n = 0; n < s.mesh.nodeCount(); ++n)
    for (int a = 0; a < 3; ++a)
      x[3 * n + a] = b[a] + A[a][0] * s.mesh.x[3 * n] + A[a][1] * s.mesh.x[3 * n + 1] +
                     A[a][2] * s.mesh.x[3 * n + 2];
  auto sigma = hostEdit(st.hexes.stress());
  for (Index k = 0; k < 6 * st.hexes.size(); ++k) sigma[k] = 1e6 * k;
  const auto samples = io::gaugeSamples(s, st, {});
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].element, e);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(samples[0].x[a], b[a] + A[a][0] * p[0] + A[a][1] * p[1] + A[a][2] * p[2], 1e-15)
        << a;
  for (int k = 0; k < 6; ++k) EXPECT_EQ(samples[0].stress[k], 1e6 * (6 * e + k));
}

/// elout.csv from a run: a tracer in a block translating at v moves by v t; a gauge by element
/// index sits at that element's centre; both report zero stress (free flight). Bad gauges are
/// deck errors.
TEST(Histories, EloutFollowsAFreeTranslation) {
  const fs::path dir = test::scratchPath("ejecta_elout");
  ASSERT_EQ(runTranslatingBlock(dir,
                                "[[gauge]]\nname = \"tracer\"\npoint = [0.002, 0.007, 0.004]\n"
                                "[[gauge]]\nname = \"corner\"\nelement = 0\n"),
            0);
  std::ifstream csv(dir / "out" / "elout.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("time [s],gauge,element,status,x [m],y [m],z [m],pressure [Pa]", 0), 0u)
      << line;
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> v = test::csvFields(line);
    ASSERT_EQ(v.size(), 19u) << line;
    EXPECT_EQ(v[18], "-1");  // no particle: the element lives
    const double t = std::stod(v[0]);
    EXPECT_EQ(v[3], "active");
    // Element 0 is the box's corner cell, centred at 2.5 mm on each axis.
    const double x0[3] = {v[1] == "tracer" ? 0.002 : 0.0025, v[1] == "tracer" ? 0.007 : 0.0025,
                          v[1] == "tracer" ? 0.004 : 0.0025};
    EXPECT_NEAR(std::stod(v[4]), x0[0] + 10.0 * t, 1e-12) << line;
    EXPECT_NEAR(std::stod(v[5]), x0[1], 1e-12) << line;
    EXPECT_NEAR(std::stod(v[6]), x0[2] - 5.0 * t, 1e-12) << line;
    EXPECT_NEAR(std::stod(v[7]), 0.0, 1e-3) << line;  // Pa: a rigid translation (round-off)
    EXPECT_NEAR(std::stod(v[16]), 7850.0, 1e-9) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2 * 11);  // t = 0 and ten samples, two gauges each
  // Deck errors: a point outside the mesh, and a gauge with both selectors.
  for (const auto& [extra, says] :
       {std::pair{"[[gauge]]\nname = \"far\"\npoint = [1, 1, 1]\n", "lies in no element"},
        std::pair{"[[gauge]]\nname = \"both\"\npoint = [0, 0, 0]\nelement = 1\n",
                  "exactly one of 'point' or 'element'"},
        std::pair{"[[gauge]]\nname = \"big\"\nelement = 8\n", "must lie in [0, 7]"}}) {
    std::ifstream in(dir / "block.toml");
    std::stringstream text;
    text << in.rdbuf() << extra;
    std::ofstream(dir / "bad.toml") << text.str();
    const auto bad = test::runCli({"check", (dir / "bad.toml").string()});
    EXPECT_EQ(bad.code, 2) << extra;
    EXPECT_NE(bad.err.find(says), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("bad.toml:"), std::string::npos) << bad.err;  // file:line
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ejecta
