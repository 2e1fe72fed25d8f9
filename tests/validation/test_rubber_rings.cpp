/// \file
/// Colliding rubber rings (Gray, Monaghan & Swift 2001, as set up in PySPH; VALIDATION.md
/// section 7) in a thin periodic 3-D slab: with Monaghan's artificial stress the rings bounce
/// apart intact; without it the tensile instability tears them. Slow tier (~15 min each run on
/// one core of the development VM).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <numeric>
#include <sstream>
#include <vector>

#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

struct RingsResult {
  Real momentum_a;    ///< x-momentum of ring a at the end (it started positive)
  int components[2];  ///< connected pieces per ring (links shorter than 1.5 x initial spacing)
  Index largest_missing[2];  ///< particles outside each ring's largest piece
};

/// Particles across the ring wall (10 mm): RUBBER_RINGS_ACROSS, default 10. At 5 across both
/// runs rebound intact (the instability needs the finer ring to show).
int across() {
  const char* e = std::getenv("RUBBER_RINGS_ACROSS");
  return e ? std::atoi(e) : 10;
}

RingsResult runRings(Real eps, Real end_time) {
  const Real E = 1e7, nu = 0.3975, rho = 1.0;
  const Real v = 0.059 * std::sqrt(E / rho);  // 0.059 c_s each, towards each other
  const int n = across();
  const Real dz = 0.01 / n;
  const int layers = n >= 10 ? 7 : 6;  // period > twice the interaction radius
  std::ostringstream d;
  d.precision(17);
  d << "[run]\nend_time = " << end_time << "\n[output]\nhistory_interval = 1e-5\n"
    << "[sph]\nperiodic = { z = [0, " << layers * dz << "] }\n"
    << "[[material]]\nname = \"rubber\"\nmodel = \"elastic\"\ndensity = " << rho
    << "\nyoungs_modulus = " << E << "\npoisson_ratio = " << nu << "\n";
  for (int r = 0; r < 2; ++r) {
    const char* name = r == 0 ? "ring_a" : "ring_b";
    d << "[[part]]\nname = \"" << name << "\"\nmaterial = \"rubber\"\n"
      << "sph = { artificial_stress = " << eps << ", hmax = 1.0 }\n"
      << "[[particles]]\npart = \"" << name << "\"\ngenerator = \"cylinder\"\nradius = 0.04\n"
      << "inner_radius = 0.03\nlength = " << layers * dz << "\naxis = \"z\"\norigin = ["
      << (r == 0 ? -0.041 : 0.041) << ", 0, 0]\ncells = { radial = " << n << ", axial = " << layers
      << " }\n"
      << "fix = [\"z\"]\nvelocity = [" << (r == 0 ? v : -v) << ", 0, 0]\n";
  }
  const scene::Scene s = test::sceneFromString(d.str());
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  RingsResult out{};
  out.momentum_a = solver->partSums()[0].momentum[0];
  const ParticleState& P = solver->particles();
  for (int r = 0; r < 2; ++r) {
    std::vector<Index> ids;
    for (Index i = 0; i < P.size(); ++i)
      if (P.part()[i] == r) ids.push_back(i);
    // Union-find over links shorter than 1.5 x the initial spacing (z taken periodically).
    std::vector<Index> root(ids.size());
    std::iota(root.begin(), root.end(), 0);
    auto find = [&](Index a) {
      while (root[a] != a) a = root[a] = root[root[a]];
      return a;
    };
    for (std::size_t a = 0; a < ids.size(); ++a)
      for (std::size_t b = a + 1; b < ids.size(); ++b) {
        const Index i = ids[a], j = ids[b];
        Real dd[3];
        for (int k = 0; k < 3; ++k) dd[k] = P.position()[3 * i + k] - P.position()[3 * j + k];
        dd[2] -= layers * dz * std::floor(dd[2] / (layers * dz) + 0.5);
        const Real link = 1.5 * std::max(P.spacing()[i], P.spacing()[j]);
        if (dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2] < link * link)
          root[find(static_cast<Index>(a))] = find(static_cast<Index>(b));
      }
    std::vector<Index> size(ids.size(), 0);
    for (std::size_t a = 0; a < ids.size(); ++a) ++size[find(static_cast<Index>(a))];
    Index largest = 0;
    int pieces = 0;
    for (Index members : size) {
      pieces += members > 0 ? 1 : 0;
      largest = std::max(largest, members);
    }
    out.components[r] = pieces;
    out.largest_missing[r] = static_cast<Index>(ids.size()) - largest;
  }
  return out;
}

constexpr Real kEnd = 4e-4;  // 400 us: contact, rebound and separation

void report(const char* name, const RingsResult& r) {
  std::printf(
      "rubber rings %s: ring a momentum %.3g (started %.3g); pieces %d / %d, particles "
      "off the main piece %d / %d\n",
      name, r.momentum_a,
      0.059 * std::sqrt(1e7) * std::numbers::pi * (0.04 * 0.04 - 0.03 * 0.03) * 0.012,
      r.components[0], r.components[1], r.largest_missing[0], r.largest_missing[1]);
}

TEST(RubberRings, ArtificialStressKeepsTheRingsIntact) {
  const RingsResult with = runRings(0.3, kEnd);
  report("eps = 0.3", with);
  // Rebounded (ring a moving back) and each ring still one piece.
  EXPECT_LT(with.momentum_a, 0.0);
  EXPECT_EQ(with.components[0], 1);
  EXPECT_EQ(with.components[1], 1);
}

// Without artificial stress the tensile instability tears the rings (measured at 10 across:
// 4 and 6 pieces, 8120 and 10549 particles off the main piece; at 5 across they stayed whole).
TEST(RubberRings, WithoutArtificialStressTheRingsTear) {
  const RingsResult without = runRings(0.0, kEnd);
  report("eps = 0", without);
  EXPECT_GT(without.largest_missing[0] + without.largest_missing[1], 0);
}

}  // namespace
}  // namespace ejecta
