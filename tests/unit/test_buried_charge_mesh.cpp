/// \file
/// Buried-charge meshes: positive Jacobians at every corner, conforming blocks (each interior
/// face shared by exactly two elements, boundary faces only on the hemisphere or the surface),
/// soil and charge volumes against the analytic ones, core cubes of exactly the requested size,
/// zone volumes against the geometry, and the V-plate's cross-section.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>

#include "core/scene/mesh_quality.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "tests/support/test_support.hpp"

namespace ejecta {
namespace {

constexpr Real kPi = std::numbers::pi;

std::string deck(const std::string& extra_mesh) {
  return R"([run]
end_time = 1e-6
[[material]]
name = "sand"
model = "elastic"
density = 1600
youngs_modulus = 1e8
poisson_ratio = 0.3
[[part]]
name = "soil"
material = "sand"
[[part]]
name = "charge"
material = "sand"
[[part]]
name = "plate"
material = "sand"
)" + extra_mesh;
}

const std::string kButterfly = R"([[mesh]]
part = "soil"
generator = "butterfly"
core_size = "10 mm"
core_half_width = "100 mm"
core_depth = "100 mm"
radius = "500 mm"
max_size = "40 mm"
charge = { part = "charge", diameter = "60 mm", height = "30 mm", depth_of_burial = "20 mm" }
zones = { adaptable = "70 mm", transition = "120 mm" }
[[mesh]]
part = "plate"
generator = "box"
min = [-0.01, -0.01, 0.3]
max = [0.01, 0.01, 0.31]
cells = [1, 1, 1]
)";

Real elementVolume(const scene::Mesh& m, Index e) {
  fem::Hex8Coords X;
  for (int I = 0; I < 8; ++I)
    for (int a = 0; a < 3; ++a) X.x[a][I] = m.x[3 * m.conn[8 * e + I] + a];
  fem::Hex8Geometry g;
  fem::computeHex8Geometry(X, g);
  return g.volume;
}

std::array<Real, 3> centroid(const scene::Mesh& m, Index e) {
  std::array<Real, 3> c{0, 0, 0};
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) c[a] += 0.125 * m.x[3 * m.conn[8 * e + k] + a];
  return c;
}

/// Faces of the soil and charge blocks: how many are shared by more than two elements, and how
/// many boundary faces (used once) fail `on_boundary` (their centroid is not on the domain's
/// outer surface: a non-conforming interface).
template <class OnBoundary>
std::pair<int, int> faceCheck(const scene::Mesh& m, OnBoundary on_boundary) {
  static constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                       {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::map<std::array<Index, 4>, int> faces;
  for (Index e = 0; e < m.elementCount(); ++e) {
    if (m.part[e] == 2) continue;  // the plate block
    for (const auto& f : kFaces) {
      std::array<Index, 4> k;
      for (int i = 0; i < 4; ++i) k[i] = m.conn[8 * e + f[i]];
      std::sort(k.begin(), k.end());
      ++faces[k];
    }
  }
  int over = 0, stray = 0;
  for (const auto& [k, n] : faces) {
    over += n > 2;
    if (n != 1) continue;
    Real c[3] = {0, 0, 0};
    for (Index v : k)
      for (int a = 0; a < 3; ++a) c[a] += 0.25 * m.x[3 * v + a];
    stray += !on_boundary(c);
  }
  return {over, stray};
}

TEST(ButterflyMesh, ConformingPositiveAndOfTheRightVolumes) {
  const scene::Scene s = test::sceneFromString(deck(kButterfly));
  const scene::Mesh& m = s.mesh;
  const Index soil = 0, charge = 1;
  // Every corner of every element positive.
  Real worst = 1.0;
  for (Index e = 0; e < m.elementCount(); ++e)
    for (int c = 0; c < 8; ++c) worst = std::min(worst, scene::scaledJacobian(m, e, c));
  std::printf("butterfly: %d elements, min scaled Jacobian %.3f\n", m.elementCount(), worst);
  EXPECT_GT(worst, 0.3);
  // Faces: interior ones shared by exactly two elements; boundary ones of the soil block lie on
  // the hemisphere (|c| within a facet's sag of R) or on the surface z = 0.
  const auto [over, stray] = faceCheck(m, [](const Real* c) {
    const Real r = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return std::fabs(c[2]) < 1e-9 || std::fabs(r - 0.5) < 0.01;
  });
  EXPECT_EQ(over, 0) << "faces shared by more than two elements";
  EXPECT_EQ(stray, 0) << "boundary faces inside the domain (a non-conforming interface)";
  // Volumes.
  Real v_soil = 0.0, v_charge = 0.0;
  for (Index e = 0; e < m.elementCount(); ++e) {
    const Real v = elementVolume(m, e);
    ASSERT_GT(v, 0.0);
    if (m.part[e] == soil) v_soil += v;
    if (m.part[e] == charge) v_charge += v;
  }
  const Real V_charge = kPi * 0.03 * 0.03 * 0.03;
  const Real V_soil = 2.0 / 3.0 * kPi * 0.5 * 0.5 * 0.5 - V_charge;
  std::printf("soil %.6e m^3 (analytic %.6e, %+.3f %%), charge %.6e (analytic %.6e, %+.3f %%)\n",
              v_soil, V_soil, 100 * (v_soil / V_soil - 1), v_charge, V_charge,
              100 * (v_charge / V_charge - 1));
  EXPECT_NEAR(v_soil, V_soil, 5e-3 * V_soil);  // facets of the sphere fall inside it
  EXPECT_NEAR(v_charge, V_charge, 5e-3 * V_charge);
  // Core cubes (inside the core box, outside the charge column |x|, |y| < 40 mm) are exactly
  // 10 mm.
  int cubes = 0;
  for (Index e = 0; e < m.elementCount(); ++e) {
    const auto c = centroid(m, e);
    if (!(std::fabs(c[0]) < 0.1 && std::fabs(c[1]) < 0.1 && c[2] > -0.1)) continue;
    if (std::fabs(c[0]) < 0.04 && std::fabs(c[1]) < 0.04) continue;
    ++cubes;
    for (int a = 0; a < 3; ++a) {
      Real lo = 1e9, hi = -1e9;
      for (int k = 0; k < 8; ++k) {
        lo = std::min(lo, m.x[3 * m.conn[8 * e + k] + a]);
        hi = std::max(hi, m.x[3 * m.conn[8 * e + k] + a]);
      }
      ASSERT_NEAR(hi - lo, 0.01, 1e-12);
    }
    ASSERT_NEAR(elementVolume(m, e), 1e-6, 1e-15);
  }
  EXPECT_EQ(cubes, 20 * 20 * 10 - 8 * 8 * 10);
  // Zones: the adaptable zone is the soil within 70 mm of the charge centre: a ball minus the
  // charge, cut by the surface (the ball reaches 35 mm above it). Whole elements are tagged by
  // their centroid, so the zone's boundary is a staircase of 10 mm cells on a 70 mm radius
  // whose in and out steps largely cancel; 6 % bounds what one cell layer could add or lose
  // without cancelling (measured +0.34 %).
  Real v_adapt = 0.0;
  for (Index e = 0; e < m.elementCount(); ++e)
    if (m.part[e] == soil && m.zone[e] == scene::kZoneAdaptable) v_adapt += elementVolume(m, e);
  const Real ra = 0.07, zc = -0.035, hcap = ra + zc;  // cap of the ball above z = 0
  const Real V_ball = 4.0 / 3.0 * kPi * ra * ra * ra - kPi * hcap * hcap * (3 * ra - hcap) / 3.0;
  std::printf("adaptable zone %.4e m^3 (geometry %.4e, %+.2f %%)\n", v_adapt, V_ball - V_charge,
              100 * (v_adapt / (V_ball - V_charge) - 1));
  EXPECT_NEAR(v_adapt, V_ball - V_charge, 0.06 * (V_ball - V_charge));
}

TEST(ButterflyMesh, CylindricalBedHasTheCylindersVolume) {
  std::string mesh = kButterfly;
  mesh.replace(mesh.find("radius = \"500 mm\""), 17,
               "shape = \"cylinder\"\nradius = \"400 mm\"\ndepth = \"300 mm\"");
  const scene::Scene s = test::sceneFromString(deck(mesh));
  const scene::Mesh& m = s.mesh;
  Real worst = 1.0, v_soil = 0.0, v_charge = 0.0;
  for (Index e = 0; e < m.elementCount(); ++e) {
    for (int c = 0; c < 8; ++c) worst = std::min(worst, scene::scaledJacobian(m, e, c));
    if (m.part[e] == 0) v_soil += elementVolume(m, e);
    if (m.part[e] == 1) v_charge += elementVolume(m, e);
  }
  const auto [over, stray] = faceCheck(m, [](const Real* c) {
    return std::fabs(c[2]) < 1e-9 || std::fabs(c[2] + 0.3) < 1e-9 ||
           std::fabs(std::hypot(c[0], c[1]) - 0.4) < 0.01;
  });
  // The wall's facets fall inside the circle: 0.5 %.
  const Real V_charge = kPi * 0.03 * 0.03 * 0.03, V = kPi * 0.4 * 0.4 * 0.3 - V_charge;
  std::printf(
      "cylindrical bed: %d elements, min scaled Jacobian %.3f, soil %.6e m^3 (analytic "
      "%.6e, %+.3f %%)\n",
      m.elementCount(), worst, v_soil, V, 100 * (v_soil / V - 1));
  EXPECT_GT(worst, 0.3);
  EXPECT_EQ(over, 0);
  EXPECT_EQ(stray, 0);
  EXPECT_NEAR(v_soil, V, 5e-3 * V);
  EXPECT_NEAR(v_charge, V_charge, 1e-9 * V_charge);
}

TEST(ButterflyMesh, ZonesByBoxAndByLayers) {
  // A box of 4 x 8 x 6 core cubes beside the charge column (its faces on cell faces, so every
  // centroid is clearly in or out), and one layer of elements around it: the 6 x 10 x 7 block
  // (the box touches the surface, so it grows only downward) minus the box.
  std::string mesh = kButterfly;
  const std::string from = "zones = { adaptable = \"70 mm\", transition = \"120 mm\" }";
  ASSERT_NE(mesh.find(from), std::string::npos);
  mesh.replace(mesh.find(from), from.size(),
               "zones = { adaptable = { min = [0.05, -0.04, -0.06], max = [0.09, 0.04, 0] },"
               " transition = { layers = 1 } }");
  const scene::Scene s = test::sceneFromString(deck(mesh));
  int adaptable = 0, transition = 0;
  for (Index e = 0; e < s.mesh.elementCount(); ++e) {
    adaptable += s.mesh.zone[e] == scene::kZoneAdaptable;
    transition += s.mesh.zone[e] == scene::kZoneTransition;
  }
  EXPECT_EQ(adaptable, 4 * 8 * 6);
  EXPECT_EQ(transition, 6 * 10 * 7 - 4 * 8 * 6);
}

TEST(ButterflyMesh, BadGeometryIsRejected) {
  auto bad = [&](const std::string& from, const std::string& to, const std::string& fragment) {
    std::string m = kButterfly;
    const auto k = m.find(from);
    ASSERT_NE(k, std::string::npos);
    m.replace(k, from.size(), to);
    try {
      test::sceneFromString(deck(m));
      ADD_FAILURE() << "accepted: " << to;
    } catch (const io::DeckError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  bad("depth_of_burial = \"20 mm\"", "depth_of_burial = \"25 mm\"", "multiple of core_size");
  bad("radius = \"500 mm\"", "radius = \"150 mm\"", "radius must exceed");
  bad("diameter = \"60 mm\"", "diameter = \"180 mm\"", "must fit inside the core");
}

TEST(VPlate, ConformingAtTheRidgeWithTheExactSection) {
  const std::string mesh = R"([[mesh]]
part = "plate"
generator = "v_plate"
span = "400 mm"
length = "300 mm"
thickness = "10 mm"
angle = 120
standoff = "300 mm"
cells = [20, 15, 2]
)";
  const std::string plate_only = R"([run]
end_time = 1e-6
[[material]]
name = "steel"
model = "elastic"
density = 7850
youngs_modulus = 2e11
poisson_ratio = 0.3
[[part]]
name = "plate"
material = "steel"
)";
  const scene::Scene s = test::sceneFromString(plate_only + mesh);
  const scene::Mesh& m = s.mesh;
  EXPECT_EQ(m.elementCount(), 20 * 15 * 2);
  EXPECT_EQ(m.nodeCount(), 21 * 16 * 3);  // one node row along the ridge: conforming
  Real worst = 1.0, v = 0.0;
  for (Index e = 0; e < m.elementCount(); ++e) {
    for (int c = 0; c < 8; ++c) worst = std::min(worst, scene::scaledJacobian(m, e, c));
    v += elementVolume(m, e);
  }
  EXPECT_GT(worst, 0.3);
  // Section: the V band of thickness t, arms at 60 degrees from the vertical (shoelace of the
  // six corners of the section).
  const Real half = kPi / 3.0, t = 0.01, W = 0.4, z0 = 0.3, zl = z0 + 0.2 / std::tan(half);
  const Real px[6] = {-W / 2, 0, W / 2, W / 2 - t * std::cos(half), 0, -W / 2 + t * std::cos(half)};
  const Real pz[6] = {
      zl, z0, zl, zl + t * std::sin(half), z0 + t / std::sin(half), zl + t * std::sin(half)};
  Real area = 0.0;
  for (int i = 0; i < 6; ++i) area += 0.5 * (px[i] * pz[(i + 1) % 6] - px[(i + 1) % 6] * pz[i]);
  EXPECT_NEAR(v, std::fabs(area) * 0.3, 1e-12);
  // Lowest point is the apex at the standoff.
  Real zmin = 1e9;
  for (Index n = 0; n < m.nodeCount(); ++n) zmin = std::min(zmin, m.x[3 * n + 2]);
  EXPECT_NEAR(zmin, 0.3, 1e-12);
}

}  // namespace
}  // namespace ejecta
