/// \file
/// Reads [[mesh]] (box, cylinder, annulus, buried-charge generators) and [[particles]] into a
/// Scene.
#include "core/scene/mesh_reader.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "core/scene/buried_charge_mesh.hpp"
#include "core/scene/deck_lookup.hpp"
#include "core/scene/mesh_generators.hpp"

namespace ejecta::scene {

namespace {

namespace d = units::dim;

/// Bytes of memory a run needs per hexahedron and per SPH particle, from below (state, mesh,
/// corner forces and CSR; particle state and ~60 listed neighbours): a scene that needs more
/// than the machine has is refused before anything is allocated.
constexpr double kBytesPerElement = 600, kBytesPerParticle = 500;

/// Largest coordinate or length a generator accepts: cubes (volumes, masses) and sums of
/// squared distances (contact, neighbour search) of lengths up to this stay finite.
constexpr Real kMaxLength = 1e100;

void checkLengths(io::DeckTable& t, const char* key, const std::vector<Real>& v) {
  for (Real x : v)
    if (!(std::fabs(x) <= kMaxLength))
      t.error(key, "lies outside +-1e100 m (volumes and squared distances would overflow)");
}

/// A generated cell's volume must be a normal positive number (not inf, not denormal).
void checkCellVolume(io::DeckTable& t, const char* key, Real volume) {
  if (!std::isnormal(volume))
    t.error(key, "gives cells of volume " + std::to_string(volume) +
                     " m^3, outside the representable range");
}

/// Refuses (at `key` of t) a block of `count` more entities of `bytes_each` when, with the
/// `already` entities before it, the scene needs more than the machine's physical memory.
double g_memory_budget = 0.0;

void checkFits(io::DeckTable& t, const std::string& key, double already, double count,
               double bytes_each, const char* what) {
  const double have = g_memory_budget > 0.0
                          ? g_memory_budget
                          : double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
  const double need = (already + count) * bytes_each;
  if (have > 0.0 && need > have) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "asks for %.3g %s, which need at least %.3g GiB (%.0f bytes each); this machine "
                  "has %.3g GiB",
                  already + count, what, need / 1073741824.0, bytes_each, have / 1073741824.0);
    t.error(key, buf);
  }
  if (already + count > 2.0e9)
    t.error(key, "asks for more than 2e9 " + std::string(what) + " on one rank (32-bit indices)");
}

/// Parses a box or cylinder generator table (of a [[mesh]] or a [[particles]] block) and appends
/// its cells to `mesh`. A box may give `spacing` instead of `cells` when `allow_spacing`. Each
/// cell will cost `bytes_per_cell` (checked against the machine's memory with `already` cells
/// of the same kind before it).
void appendGenerated(io::DeckTable& t, Mesh& mesh, Index part, bool allow_spacing,
                     double bytes_per_cell, double already, const char* what) {
  const std::string gen = t.choice("generator", {"box", "cylinder"});
  if (gen == "box") {
    BoxSpec b;
    const auto lo = t.quantityArray("min", d::Length, 3);
    const auto hi = t.quantityArray("max", d::Length, 3);
    checkLengths(t, "min", lo), checkLengths(t, "max", hi);
    std::vector<std::int64_t> cells(3, 1);
    if (allow_spacing && t.has("spacing")) {
      if (t.has("cells")) t.error("cells", "give either cells or spacing, not both");
      const Real dx = t.quantity("spacing", d::Length);
      if (!(dx > 0.0)) t.error("spacing", "must be positive");
      for (int a = 0; a < 3; ++a)
        cells[a] = std::max<std::int64_t>(1, std::llround((hi[a] - lo[a]) / dx));
    } else {
      cells = t.integerArray("cells", 3);
    }
    for (int a = 0; a < 3; ++a) {
      b.min[a] = lo[a];
      b.max[a] = hi[a];
      if (!(hi[a] > lo[a])) t.error("max", "must exceed min on every axis (zero-size box)");
      if (cells[a] < 1 || cells[a] > 100000)
        t.error(t.has("cells") ? "cells" : "spacing",
                t.has("cells") ? "must be between 1 and 100000"
                               : "must give between 1 and 100000 cells per axis");
      b.cells[a] = static_cast<Index>(cells[a]);
    }
    checkCellVolume(t, "max",
                    (hi[0] - lo[0]) / double(cells[0]) * ((hi[1] - lo[1]) / double(cells[1])) *
                        ((hi[2] - lo[2]) / double(cells[2])));
    checkFits(t, t.has("cells") ? "cells" : "spacing", already,
              double(cells[0]) * double(cells[1]) * double(cells[2]), bytes_per_cell, what);
    appendBox(mesh, b, part);
  } else {
    CylinderSpec c;
    c.radius = t.quantity("radius", d::Length);
    if (!(c.radius > 0.0)) t.error("radius", "must be positive");
    checkLengths(t, "radius", {c.radius});
    c.length = t.quantity("length", d::Length);
    if (!(c.length > 0.0)) t.error("length", "must be positive");
    checkLengths(t, "length", {c.length});
    c.axis = t.has("axis") ? parseAxis(t, "axis") : 2;
    if (t.has("origin")) {
      const auto o = t.quantityArray("origin", d::Length, 3);
      checkLengths(t, "origin", o);
      std::copy(o.begin(), o.end(), c.origin.begin());
    }
    auto cells = t.table("cells");
    const auto radial = cells.integer("radial");
    const auto axial = cells.integer("axial");
    if (radial < 2 || radial > 10000) cells.error("radial", "must be between 2 and 10000");
    if (axial < 1 || axial > 100000) cells.error("axial", "must be between 1 and 100000");
    cells.finish();
    c.radial = static_cast<Index>(radial);
    c.axial = static_cast<Index>(axial);
    checkCellVolume(
        t, "radius",
        c.radius * c.radius * c.length / (double(radial) * double(radial) * double(axial)));
    // About radial^2 cells per layer (the generators' O-grid has more).
    checkFits(t, "cells", already, double(radial) * double(radial) * double(axial), bytes_per_cell,
              what);
    c.inner_radius = t.quantity("inner_radius", d::Length, 0.0);
    if (!(c.inner_radius >= 0.0 && c.inner_radius < c.radius))
      t.error("inner_radius", "must lie in [0, radius)");
    if (c.inner_radius > 0.0)
      appendAnnulus(mesh, c, part);
    else
      appendCylinder(mesh, c, part);
  }
}

/// Buried-charge generators: the butterfly soil hemisphere (with its charge and zones) and the
/// V-plate target.
void appendBuriedCharge(io::DeckTable& t, Scene& s, Index part, const std::string& gen) {
  Mesh& mesh = s.mesh;
  const Index first = mesh.elementCount();
  auto positive = [&](io::DeckTable& tt, const char* key, Real fallback = -1.0) {
    const Real v =
        fallback < 0.0 ? tt.quantity(key, d::Length) : tt.quantity(key, d::Length, fallback);
    if (!(v > 0.0)) tt.error(key, "must be positive");
    return v;
  };
  if (gen == "v_plate") {
    VPlateSpec v;
    v.span = positive(t, "span");
    v.length = positive(t, "length");
    v.thickness = positive(t, "thickness");
    v.angle_deg = t.number("angle", 120.0);
    if (!(v.angle_deg > 0.0 && v.angle_deg <= 180.0))
      t.error("angle", "must lie in (0, 180] degrees");
    v.standoff = t.quantity("standoff", d::Length);
    const auto cells = t.integerArray("cells", 3);
    for (int a = 0; a < 3; ++a)
      if (cells[a] < 1 || cells[a] > 100000) t.error("cells", "must be between 1 and 100000");
    v.cells_across = static_cast<Index>(cells[0]);
    v.cells_along = static_cast<Index>(cells[1]);
    v.cells_through = static_cast<Index>(cells[2]);
    appendVPlate(mesh, v, part);
  } else {
    ButterflySpec b;
    b.soil_part = part;
    b.core_size = positive(t, "core_size");
    b.core_half_width = positive(t, "core_half_width");
    b.core_depth = positive(t, "core_depth");
    b.cylinder =
        t.choice("shape", {"hemisphere", "cylinder"}, std::string("hemisphere")) == "cylinder";
    b.radius = positive(t, "radius");
    if (b.cylinder) b.depth = positive(t, "depth");
    b.max_size = positive(t, "max_size");
    if (auto c = t.optTable("charge")) {
      b.charge_part = findByName(*c, "part", s.parts, "part");
      b.charge_diameter = positive(*c, "diameter");
      b.charge_height = positive(*c, "height");
      b.depth_of_burial = positive(*c, "depth_of_burial");
      c->finish();
    }
    try {
      appendButterfly(mesh, b);
    } catch (const std::invalid_argument& e) {
      t.errorHere(std::string("butterfly mesh: ") + e.what());
    }
    // Zones of the soil: adaptable by distance from the charge's centre or by a box (element
    // centroids); transition by distance or by a number of element layers around the
    // adaptable zone; the rest plain.
    if (auto z = t.optTable("zones")) {
      const Real zc = -b.depth_of_burial - 0.5 * b.charge_height;
      auto centroid = [&](Index e) {
        std::array<Real, 3> c{0, 0, 0};
        for (int k = 0; k < 8; ++k)
          for (int a = 0; a < 3; ++a) c[a] += 0.125 * mesh.x[3 * mesh.conn[8 * e + k] + a];
        return c;
      };
      auto distance = [&](const std::array<Real, 3>& c) {
        return std::sqrt(c[0] * c[0] + c[1] * c[1] + (c[2] - zc) * (c[2] - zc));
      };
      auto needCharge = [&](const char* key) {
        if (!b.charge_part) z->error(key, "a distance is measured from the charge: give 'charge'");
      };
      mesh.zone.resize(mesh.elementCount(), kZonePlain);
      Real ra = 0.0;
      std::array<Real, 3> lo{}, hi{};
      const bool box = z->isTable("adaptable");
      if (box) {
        auto bt = z->table("adaptable");
        const auto l = bt.quantityArray("min", d::Length, 3),
                   h = bt.quantityArray("max", d::Length, 3);
        for (int a = 0; a < 3; ++a) {
          if (!(h[a] > l[a])) bt.error("max", "must exceed 'min' on every axis");
          lo[a] = l[a];
          hi[a] = h[a];
        }
        bt.finish();
      } else {
        needCharge("adaptable");
        ra = positive(*z, "adaptable");
      }
      for (Index e = first; e < mesh.elementCount(); ++e) {
        if (mesh.part[e] != part) continue;
        const auto c = centroid(e);
        bool in = true;
        if (box)
          for (int a = 0; a < 3; ++a) in &= c[a] >= lo[a] && c[a] <= hi[a];
        else
          in = distance(c) <= ra;
        if (in) mesh.zone[e] = kZoneAdaptable;
      }
      if (z->isTable("transition")) {
        auto lt = z->table("transition");
        const auto layers = lt.integer("layers");
        if (layers < 1 || layers > 1000) lt.error("layers", "must be between 1 and 1000");
        lt.finish();
        // Element layers through shared nodes, soil only.
        std::vector<std::vector<Index>> node_elems(mesh.nodeCount());
        for (Index e = first; e < mesh.elementCount(); ++e)
          if (mesh.part[e] == part)
            for (int k = 0; k < 8; ++k) node_elems[mesh.conn[8 * e + k]].push_back(e);
        std::vector<Index> front;
        for (Index e = first; e < mesh.elementCount(); ++e)
          if (mesh.zone[e] == kZoneAdaptable) front.push_back(e);
        for (std::int64_t l = 0; l < layers; ++l) {
          std::vector<Index> next;
          for (Index e : front)
            for (int k = 0; k < 8; ++k)
              for (Index f : node_elems[mesh.conn[8 * e + k]])
                if (mesh.zone[f] == kZonePlain) {
                  mesh.zone[f] = kZoneTransition;
                  next.push_back(f);
                }
          front.swap(next);
        }
      } else {
        needCharge("transition");
        const Real rt = positive(*z, "transition");
        if (!box && !(rt >= ra)) z->error("transition", "must not be below 'adaptable'");
        for (Index e = first; e < mesh.elementCount(); ++e)
          if (mesh.part[e] == part && mesh.zone[e] == kZonePlain && distance(centroid(e)) <= rt)
            mesh.zone[e] = kZoneTransition;
      }
      z->finish();
    }
  }
}

}  // namespace

void setMemoryBudget(double bytes) {
  g_memory_budget = bytes;
}

void readMeshes(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("mesh")) {
    const Index part = findByName(t, "part", s.parts, "part");
    const std::string gen = t.has("generator")
                                ? t.choice("generator", {"box", "cylinder", "butterfly", "v_plate"})
                                : std::string();
    if (gen == "butterfly" || gen == "v_plate")
      appendBuriedCharge(t, s, part, gen);
    else
      appendGenerated(t, s.mesh, part, false, kBytesPerElement, s.mesh.elementCount(), "hexahedra");
    if (!s.mesh.zone.empty()) s.mesh.zone.resize(s.mesh.elementCount(), kZonePlain);
    t.finish();
  }
}

/// [[particles]]: a box or cylinder generator whose cells each carry nq^3 particles at the
/// natural coordinates xi_k = -1 + (2k - 1)/nq (nq = 1: one particle at the centre), with the
/// cell's volume shared equally. Optional `velocity` (initial, 3 velocities).
void readParticles(io::DeckTable& root, Scene& s) {
  Particles& P = s.particles;
  for (auto& t : root.tableArray("particles")) {
    const Index part = findByName(t, "part", s.parts, "part");
    const auto nq_in = t.integer("nq", 1);
    if (nq_in < 1 || nq_in > 3) t.error("nq", "must be 1, 2 or 3");
    const int nq = static_cast<int>(nq_in);
    Mesh cells;  // nq^3 particles per cell
    appendGenerated(t, cells, part, true, kBytesPerParticle * nq * nq * nq,
                    double(P.size()) / double(nq * nq * nq), "particle cells");
    std::array<Real, 3> v0{0, 0, 0};
    if (t.has("velocity")) {
      const auto v = t.quantityArray("velocity", d::Velocity, 3);
      std::copy(v.begin(), v.end(), v0.begin());
    }
    std::uint8_t fixed = 0;
    if (t.has("fix"))
      for (const std::string& a : t.stringArray("fix")) {
        if (a != "x" && a != "y" && a != "z")
          t.error("fix", "unknown axis \"" + a + "\" (expected \"x\", \"y\" or \"z\")");
        fixed |= static_cast<std::uint8_t>(1u << (a[0] - 'x'));
      }
    for (int a = 0; a < 3; ++a)
      if (fixed & (1u << a)) v0[a] = 0.0;
    t.finish();
    for (Index e = 0; e < cells.elementCount(); ++e) {
      fem::Hex8Coords X;
      for (int I = 0; I < 8; ++I)
        for (int i = 0; i < 3; ++i) X.x[i][I] = cells.x[3 * cells.conn[8 * e + I] + i];
      fem::Hex8Geometry g;
      fem::computeHex8Geometry(X, g);
      const Real vol = g.volume / static_cast<Real>(nq * nq * nq);
      for (int a = 0; a < nq; ++a)
        for (int b = 0; b < nq; ++b)
          for (int c = 0; c < nq; ++c) {
            const Real q = static_cast<Real>(nq);
            const Real xi[3] = {-1.0 + (2.0 * a + 1.0) / q, -1.0 + (2.0 * b + 1.0) / q,
                                -1.0 + (2.0 * c + 1.0) / q};
            Real N[8];
            fem::hex8ShapeFunctions(xi[0], xi[1], xi[2], N);
            for (int i = 0; i < 3; ++i) {
              Real xc = 0.0;
              for (int I = 0; I < 8; ++I) xc += N[I] * X.x[i][I];
              P.x.push_back(xc);
              P.velocity.push_back(v0[i]);
            }
            P.volume.push_back(vol);
            P.spacing.push_back(std::cbrt(vol));
            P.part.push_back(part);
            P.fixed.push_back(fixed);
          }
    }
  }
  // Sorted (stably) by part, like the elements: one dispatch per part.
  std::vector<Index> order(P.part.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](Index a, Index b) { return P.part[a] < P.part[b]; });
  P = P.subset(order);
}

}  // namespace ejecta::scene
