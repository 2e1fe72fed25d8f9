/// \file
/// Programmed burn of C-4 (JWL, LLNL handbook constants; VALIDATION.md section 3): a plane
/// detonation running down a confined column, and a charge burning in a closed box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "kernels/materials/eos.hpp"
#include "tests/support/decks.hpp"
#include "tests/support/front.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr Real kD = 8193.0, kPcj = 28.0e9;
const char* kC4 = "model = \"high_explosive\"\npreset = \"C-4\"";

struct ColumnResult {
  Real front_speed;  ///< from p = P_CJ / 2 arriving at two elements 40 % of the column apart
  Real peak;         ///< largest pressure reached in the middle third of the column
};

ColumnResult runColumn(int n) {
  const Real length = 0.1;
  std::ostringstream w, t;
  w.precision(17);
  w << length / n << " m";
  t << 0.09 / kD << " s";
  const std::string extra =
      "[[boundary]]\nnode_set = \"base\"\nfix = [\"z\"]\n"
      "[[detonation]]\nplane = { point = [0, 0, 0], normal = [0, 0, 1] }\n";
  const scene::Scene s = test::sceneFromString(
      test::columnDeck(kC4, w.str(), "0.1 m", n, t.str(), extra, "time_step_scale = 0.67\n"));
  auto solver = test::makeTestSolver(s);
  auto centroid = [&](Index e) {
    Real zc = 0;
    for (int I = 0; I < 8; ++I) zc += 0.125 * s.mesh.x[3 * s.mesh.conn[8 * e + I] + 2];
    return zc;
  };
  const Real z_st[2] = {0.03, 0.07};
  Index st[2] = {0, 0};
  for (Index e = 0; e < s.mesh.elementCount(); ++e)
    for (int k = 0; k < 2; ++k)
      if (std::fabs(centroid(e) - z_st[k]) < std::fabs(centroid(st[k]) - z_st[k])) st[k] = e;
  test::Crossing arrive[2];
  for (auto& a : arrive) a.threshold = 0.5 * kPcj;
  Real peak = 0;
  const auto& stress = solver->hexes().stress();
  while (!solver->done()) {
    solver->step();
    for (int k = 0; k < 2; ++k) arrive[k].observe(-stress[6 * st[k] + 2], solver->time());
    for (Index e = 0; e < s.mesh.elementCount(); ++e)
      if (centroid(e) > length / 3 && centroid(e) < 2 * length / 3)
        peak = std::max(peak, -stress[6 * e + 2]);
  }
  EXPECT_TRUE(arrive[0].crossed() && arrive[1].crossed());
  const Real dz = centroid(st[1]) - centroid(st[0]);
  return {dz / (arrive[1].time - arrive[0].time), peak};
}

TEST(Detonation, PlaneFrontRunsAtDAndItsPeakApproachesPcj) {
  const ColumnResult coarse = runColumn(100), fine = runColumn(200);
  for (const auto& [name, r] : {std::pair{"1 mm", coarse}, std::pair{"0.5 mm", fine}})
    std::printf("C-4 column, %s cells: front %.1f m/s (D %.0f), peak %.3f GPa (P_CJ %.1f)\n", name,
                r.front_speed, kD, r.peak * 1e-9, kPcj * 1e-9);
  for (const ColumnResult& r : {coarse, fine}) {
    // 2 %: the bound.
    EXPECT_NEAR(r.front_speed / kD, 1.0, 0.02);
  }
  // The programmed burn smears the von Neumann spike over ~1.5 cells: the peak approaches P_CJ
  // from below as the cells shrink.
  EXPECT_LT(std::fabs(fine.peak / kPcj - 1.0), std::fabs(coarse.peak / kPcj - 1.0));
  EXPECT_LT(std::fabs(fine.peak / kPcj - 1.0), 0.15);
}

TEST(Detonation, ClosedVolumeBurnKeepsTheChargeEnergy) {
  // A 3 x 3 x 3 charge whose outer nodes are all held: no work leaves the box, so once burnt the
  // internal energy is E0 V0, the kinetic and hourglass shares being what the interior nodes
  // still carry.
  std::ostringstream d;
  d << "[run]\nend_time = \"8 us\"\ntime_step_scale = 0.67\n"
    << "[[material]]\nname = \"c4\"\n"
    << kC4 << "\n"
    << "[[part]]\nname = \"charge\"\nmaterial = \"c4\"\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"charge\"\nmin = [0, 0, 0]\n"
    << "max = [\"9 mm\", \"9 mm\", \"9 mm\"]\ncells = [3, 3, 3]\n";
  for (const char* axis : {"x", "y", "z"})
    for (const char* at : {"0 mm", "9 mm"})
      d << "[[node_set]]\nname = \"" << axis << at << "\"\nplane = { axis = \"" << axis
        << "\", at = \"" << at << "\" }\n[[boundary]]\nnode_set = \"" << axis << at
        << "\"\nfix = \"all\"\n";
  d << "[[detonation]]\npoint = [\"4.5 mm\", \"4.5 mm\", \"4.5 mm\"]\n";
  const scene::Scene s = test::sceneFromString(d.str());
  auto solver = test::makeTestSolver(s);
  test::runToEnd(*solver);
  const Real V0 = 0.009 * 0.009 * 0.009, E0 = 9.0e9;
  const driver::Energies en = solver->energies();
  std::printf(
      "closed burn: internal %.6g J, E0 V0 %.6g J, kinetic %.3g J, hourglass %.3g J, "
      "energy ratio %.6f\n",
      en.internal, E0 * V0, en.kinetic, en.hourglass, en.ratio);
  // The books balance whatever the split: nothing crosses the held boundary.
  EXPECT_NEAR(en.ratio, 1.0, 1e-3);
  // 1 %: the bound.
  EXPECT_NEAR(en.internal / (E0 * V0), 1.0, 0.01);
  const auto& h = solver->hexes().history();
  const int stride = solver->hexes().historyStride();
  for (Index e = 0; e < solver->hexes().size(); ++e) EXPECT_EQ(h[stride * e + 1], 1.0) << e;
  // Burnt at (nearly) the initial volume: the JWL pressure at V = 1, E = E0, within 2 %.
  const materials::JwlEos jwl{609.77e9, 12.95e9, 4.5, 1.4, 0.25};
  const Real p_ref = jwl.pressure(1.0, E0);
  for (Index e = 0; e < solver->hexes().size(); ++e)
    EXPECT_NEAR(-solver->hexes().stress()[6 * e] / p_ref, 1.0, 0.02) << e;
}

}  // namespace
}  // namespace ejecta
