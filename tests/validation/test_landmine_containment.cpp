/// \file
/// Issue 16's leak: free particles of the land mine deck (charge gas and converted soil) must
/// stay out of the bed's plain soil elements, which carry no bonded particles and so are felt
/// by free particles only through contact. One backend (one land mine run).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/contact/surfaces.hpp"
#include "core/scene/element_roles.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

/// How deep the point p lies inside the hexahedron e (the smallest distance to the planes of
/// its six faces, each through its centre with its diagonal-cross-product normal; negative:
/// outside some face). Exact for a parallelepiped, a close estimate for a mildly warped one.
Real depthInside(const Index* conn, const Real* x, const Real* p) {
  Real centre[3] = {0, 0, 0};
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) centre[a] += 0.125 * x[3 * conn[k] + a];
  Real depth = 1e300;
  for (const auto& f : contact::kHexFaces) {
    const Real* c[4] = {&x[3 * conn[f[0]]], &x[3 * conn[f[1]]], &x[3 * conn[f[2]]],
                        &x[3 * conn[f[3]]]};
    Real n[3], fc[3];
    contact::quadNormal(c[0], c[1], c[2], c[3], n);
    for (int a = 0; a < 3; ++a) fc[a] = 0.25 * (c[0][a] + c[1][a] + c[2][a] + c[3][a]);
    const Real len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0)) return -1.0;
    Real out = 0.0, s = 0.0;
    for (int a = 0; a < 3; ++a) {
      out += n[a] * (fc[a] - centre[a]);
      s += n[a] * (p[a] - fc[a]);
    }
    s /= (out < 0.0 ? -len : len);  // signed distance along the outward normal
    depth = std::min(depth, -s);
  }
  return depth;
}

struct Leak {
  int inside_plain = 0;  ///< free particles deeper than the tolerance inside a plain element
  Real deepest = 0.0;    ///< the largest depth found (m)
  int outside_bed = 0;   ///< charge particles beyond the bed's radius, > 5 mm under the surface
  int charge_free = 0;
};

Leak measureLeak(const driver::Solver& solver, const scene::Scene& s, Real tolerance,
                 Real bed_radius) {
  const std::vector<scene::ElementRole> roles = scene::elementRoles(s);
  auto partOf = [&](const std::string& name) {
    for (std::size_t p = 0; p < s.parts.size(); ++p)
      if (s.parts[p].name == name) return static_cast<Index>(p);
    return Index(-1);
  };
  const Index soil = partOf("soil"), charge = partOf("charge");
  const auto conn = hostRead(solver.state().hexes.connectivity());
  const auto status = hostRead(solver.state().hexes.status());
  const auto part = hostRead(solver.state().hexes.part());
  const auto xn = hostRead(solver.state().nodes.position());
  const ParticleState& P = solver.particles();
  const auto xp = hostRead(P.position());
  const auto pp = hostRead(P.part());
  const auto ps = hostRead(P.status());
  Leak leak;
  for (Index i = 0; i < P.size(); ++i) {
    if (ps[i] == kParticleBonded) continue;
    const Real* p = &xp[3 * i];
    if (pp[i] == charge) {
      ++leak.charge_free;
      if (std::hypot(p[0], p[1]) > bed_radius && p[2] < -5e-3) {
        ++leak.outside_bed;
      }
    }
    Real deepest = 0.0;
    for (Index e = 0; e < solver.state().hexes.size(); ++e) {
      if (part[e] != soil || status[e] != fem::kAlive ||
          roles[static_cast<std::size_t>(e)] != scene::ElementRole::Fem)
        continue;
      deepest = std::max(deepest, depthInside(&conn[8 * e], xn.data(), p));
    }
    leak.deepest = std::max(leak.deepest, deepest);
    if (deepest > tolerance) ++leak.inside_plain;
  }
  return leak;
}

// The shipped deck to 90 us (quarter model). Before the plain soil's surface was a contact
// for free particles, 10 of the 54 charge particles had left through the bed's rim by 90 us
// (docs/user/landmine.md). The tolerance is a quarter of the charge particles' contact thickness
// (0.5 x their 4 mm spacing): a held particle sits at the thickness in front of the face, and
// the penalty lets it in by a fraction of that.
TEST(LandMine, FreeParticlesStayOutOfThePlainSoil) {
  std::ifstream in(test::sourceDir() + "/inputs/landmine/small_flat_plate.toml");
  std::stringstream text;
  text << in.rdbuf();
  io::Deck deck = io::Deck::fromString(text.str(), "small_flat_plate.toml");
  deck.applyOverride("run.end_time=\"90 us\"");
  const scene::Scene s = scene::buildScene(deck);
  auto solver = test::makeTestSolver(s);
  Leak worst;
  int cycle = 0;
  while (!solver->done()) {
    solver->step();
    if (++cycle % 20 != 0) continue;
    const Leak l = measureLeak(*solver, s, 0.5e-3, 48e-3);
    if (l.deepest > worst.deepest)
      std::printf("t %.1f us: deepest %.2f mm, %d inside\n", 1e6 * solver->time(), 1e3 * l.deepest,
                  l.inside_plain);
    worst.inside_plain = std::max(worst.inside_plain, l.inside_plain);
    worst.deepest = std::max(worst.deepest, l.deepest);
  }
  Leak leak = measureLeak(*solver, s, 0.5e-3, 48e-3);
  leak.inside_plain = std::max(leak.inside_plain, worst.inside_plain);
  leak.deepest = std::max(leak.deepest, worst.deepest);
  std::printf(
      "free charge particles %d; outside the bed %d; inside plain soil %d (deepest %.2f mm)\n",
      leak.charge_free, leak.outside_bed, leak.inside_plain, 1e3 * leak.deepest);
  // Outside the bed's radius under the surface is not a leak by itself: the gas that vents
  // through the crater runs out between soil and plate, past the bed's rim, and down beside it
  // (this bed ends at its rim). The particles inside the plain soil are the leak.
  EXPECT_GT(leak.charge_free, 0);
  EXPECT_EQ(leak.inside_plain, 0);
  EXPECT_NEAR(solver->energies().ratio, 1.0, 0.01);
}

}  // namespace
}  // namespace ejecta
