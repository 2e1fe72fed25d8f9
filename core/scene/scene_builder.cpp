/// \file
/// Reads [run], [output], [[material]], [[part]], [[mesh]], [[node_set]], [[boundary]] and
/// [[initial_velocity]] into a Scene.
#include "core/scene/scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numeric>

#include "core/scene/buried_charge_mesh.hpp"
#include "core/scene/mesh_generators.hpp"
#include "core/scene/phase_reader.hpp"
#include "kernels/fem/hex8_geometry.hpp"

namespace ejecta::scene {

namespace d = units::dim;

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t seed) {
  std::uint64_t h = seed;
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

/// Index of the item called `name`, or -1 with the closest other name in *near.
template <class T>
Index indexOfName(const std::vector<T>& items, const std::string& name, std::string* near) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<Index>(i);
    names.push_back(items[i].name);
  }
  *near = io::closestMatch(name, names);
  return -1;
}

/// Name -> index lookup with "did you mean" errors.
template <class T>
Index findByName(io::DeckTable& t, const std::string& key, const std::vector<T>& items,
                 const char* what) {
  const std::string name = t.string(key);
  std::string near;
  const Index i = indexOfName(items, name, &near);
  if (i < 0)
    t.error(key, "refers to undefined " + std::string(what) + " '" + name + "'" +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  return i;
}

template <class T>
void checkUniqueName(io::DeckTable& t, const std::vector<T>& items, const std::string& name) {
  for (const auto& it : items)
    if (it.name == name) t.error("name", "'" + name + "' is defined twice");
}

int parseAxis(io::DeckTable& t, const std::string& key) {
  const std::string a = t.choice(key, {"x", "y", "z"});
  return a == "x" ? 0 : (a == "y" ? 1 : 2);
}

void readRun(io::DeckTable& root, Scene& s) {
  auto run = root.table("run");
  s.run.title = run.optString("title").value_or("");
  s.run.end_time = run.quantity("end_time", d::Time);
  if (!(s.run.end_time > 0.0)) run.error("end_time", "must be positive");
  s.run.tssf = run.number("time_step_scale", 0.9);
  if (!(s.run.tssf > 0.0 && s.run.tssf <= 1.0))
    run.error("time_step_scale", "must lie in (0, 1] for a stable central-difference step");
  s.run.dt_max = run.quantity("max_time_step", d::Time, 0.0);
  if (s.run.dt_max < 0.0) run.error("max_time_step", "must not be negative");
  s.run.max_cycles = run.integer("max_cycles", 0);
  if (s.run.max_cycles < 0) run.error("max_cycles", "must not be negative");
  if (auto bv = run.optTable("bulk_viscosity")) {
    s.run.bulk.q1 = bv->number("quadratic", 1.5);
    s.run.bulk.q2 = bv->number("linear", 0.06);
    if (s.run.bulk.q1 < 0.0) bv->error("quadratic", "must not be negative");
    if (s.run.bulk.q2 < 0.0) bv->error("linear", "must not be negative");
    bv->finish();
  }
  if (run.has("gravity")) {
    const auto g = run.quantityArray("gravity", d::Acceleration, 3);
    std::copy(g.begin(), g.end(), s.run.gravity.begin());
  }
  run.finish();
}

void readOutput(io::DeckTable& root, Scene& s) {
  auto out = root.optTable("output");
  if (!out) return;
  s.output.history_interval = out->quantity("history_interval", d::Time, 0.0);
  if (s.output.history_interval < 0.0) out->error("history_interval", "must not be negative");
  s.output.field_interval = out->quantity("field_interval", d::Time, 0.0);
  if (s.output.field_interval < 0.0) out->error("field_interval", "must not be negative");
  s.output.status_interval = out->quantity("status_interval", d::Time, 10.0);
  if (!(s.output.status_interval > 0.0)) out->error("status_interval", "must be positive");
  s.output.element_strain = out->boolean("element_strain", false);
  if (out->has("fields")) {
    static const std::vector<std::string> known = {
        "pressure", "von_mises", "plastic_strain", "density", "part",
        "status",   "velocity",  "displacement",   "h",       "zone"};
    for (const std::string& f : out->stringArray("fields")) {
      if (std::find(known.begin(), known.end(), f) == known.end()) {
        const std::string near = io::closestMatch(f, known);
        out->error("fields", "names unknown field '" + f + "'" +
                                 (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      s.output.fields.push_back(f);
    }
  }
  s.output.checkpoint_cycles = out->integer("checkpoint_cycles", 0);
  if (s.output.checkpoint_cycles < 0) out->error("checkpoint_cycles", "must not be negative");
  s.output.checkpoint_wall = out->quantity("checkpoint_wall_time", d::Time, 0.0);
  if (s.output.checkpoint_wall < 0.0) out->error("checkpoint_wall_time", "must not be negative");
  s.output.field_float32 =
      out->choice("field_precision", {"double", "float"}, std::string("double")) == "float";
  out->finish();
}

/// A part's `sph = { ... }` table (LS-DYNA defaults: CSLH 1.2, HMIN 0.2, HMAX 2.0, MEMORY 250).
SphSettings readSphSettings(io::DeckTable& t) {
  SphSettings p;
  p.cslh = t.number("cslh", p.cslh);
  if (!(p.cslh > 0.0)) t.error("cslh", "must be positive");
  p.hmin = t.number("hmin", p.hmin);
  p.hmax = t.number("hmax", p.hmax);
  if (!(p.hmin > 0.0)) t.error("hmin", "must be positive");
  if (!(p.hmax >= p.hmin)) t.error("hmax", "must not be below hmin");
  const auto memory = t.integer("memory", p.memory);
  if (memory < 1 || memory > 100000) t.error("memory", "must be between 1 and 100000");
  p.memory = static_cast<Index>(memory);
  p.kernel =
      t.choice("kernel", {"cubic_spline", "wendland_c2"}, "cubic_spline") == "cubic_spline" ? 0 : 1;
  if (auto v = t.optTable("viscosity")) {
    p.alpha = v->number("linear", p.alpha);
    p.beta = v->number("quadratic", p.beta);
    if (!(p.alpha >= 0.0)) v->error("linear", "must not be negative");
    if (!(p.beta >= 0.0)) v->error("quadratic", "must not be negative");
    v->finish();
  }
  p.artificial_stress = t.number("artificial_stress", 0.0);
  if (!(p.artificial_stress >= 0.0 && p.artificial_stress <= 1.0))
    t.error("artificial_stress", "must lie in [0, 1] (Monaghan's epsilon; 0.2-0.3 is usual)");
  t.finish();
  return p;
}

void readParts(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("part")) {
    Part p;
    p.name = t.string("name");
    checkUniqueName(t, s.parts, p.name);
    p.material = findByName(t, "material", s.materials, "material");
    if (auto hg = t.optTable("hourglass")) {
      const std::string form = hg->choice("form", {"viscous", "stiffness", "none"}, "viscous");
      p.hourglass_form = form == "viscous"     ? fem::HourglassForm::Viscous
                         : form == "stiffness" ? fem::HourglassForm::Stiffness
                                               : fem::HourglassForm::None;
      p.hourglass_coef = hg->number("coefficient", 0.1);
      if (!(p.hourglass_coef >= 0.0 && p.hourglass_coef <= 0.5))
        hg->error("coefficient", "must lie in [0, 0.5] (LS-DYNA QM; 0.03-0.15 is usual)");
      hg->finish();
    }
    p.erode_on_failure = t.boolean("erode_on_failure", false);
    if (auto sph = t.optTable("sph")) p.sph = readSphSettings(*sph);
    t.finish();
    s.parts.push_back(p);
  }
  if (s.parts.empty()) root.errorHere("the deck defines no [[part]]");
}

/// Parses a box or cylinder generator table (of a [[mesh]] or a [[particles]] block) and appends
/// its cells to `mesh`. A box may give `spacing` instead of `cells` when `allow_spacing`.
void appendGenerated(io::DeckTable& t, Mesh& mesh, Index part, bool allow_spacing) {
  const std::string gen = t.choice("generator", {"box", "cylinder"});
  if (gen == "box") {
    BoxSpec b;
    const auto lo = t.quantityArray("min", d::Length, 3);
    const auto hi = t.quantityArray("max", d::Length, 3);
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
    appendBox(mesh, b, part);
  } else {
    CylinderSpec c;
    c.radius = t.quantity("radius", d::Length);
    if (!(c.radius > 0.0)) t.error("radius", "must be positive");
    c.length = t.quantity("length", d::Length);
    if (!(c.length > 0.0)) t.error("length", "must be positive");
    c.axis = t.has("axis") ? parseAxis(t, "axis") : 2;
    if (t.has("origin")) {
      const auto o = t.quantityArray("origin", d::Length, 3);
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

void readMeshes(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("mesh")) {
    const Index part = findByName(t, "part", s.parts, "part");
    const std::string gen = t.has("generator")
                                ? t.choice("generator", {"box", "cylinder", "butterfly", "v_plate"})
                                : std::string();
    if (gen == "butterfly" || gen == "v_plate")
      appendBuriedCharge(t, s, part, gen);
    else
      appendGenerated(t, s.mesh, part, false);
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
    Mesh cells;
    appendGenerated(t, cells, part, true);
    const auto nq_in = t.integer("nq", 1);
    if (nq_in < 1 || nq_in > 3) t.error("nq", "must be 1, 2 or 3");
    const int nq = static_cast<int>(nq_in);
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
  Particles sorted;
  for (Index k : order) {
    for (int i = 0; i < 3; ++i) {
      sorted.x.push_back(P.x[3 * k + i]);
      sorted.velocity.push_back(P.velocity[3 * k + i]);
    }
    sorted.volume.push_back(P.volume[k]);
    sorted.spacing.push_back(P.spacing[k]);
    sorted.part.push_back(P.part[k]);
    sorted.fixed.push_back(P.fixed[k]);
  }
  P = std::move(sorted);
}

/// [sph]: step CFL, Verlet skin, reordering, periodic axes.
void readSphConfig(io::DeckTable& root, Scene& s) {
  auto t = root.optTable("sph");
  if (!t) return;
  SphConfig& c = s.sph;
  c.cfl = t->number("cfl", c.cfl);
  if (!(c.cfl > 0.0 && c.cfl <= 1.0)) t->error("cfl", "must lie in (0, 1]");
  c.skin = t->number("skin", c.skin);
  if (!(c.skin > 0.0 && c.skin <= 2.0)) t->error("skin", "must lie in (0, 2] (a fraction of h)");
  const auto reorder = t->integer("reorder_interval", c.reorder);
  if (reorder < 0) t->error("reorder_interval", "must not be negative (0: never reorder)");
  c.reorder = static_cast<Index>(reorder);
  if (auto per = t->optTable("periodic")) {
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      if (!per->has(axes[a])) continue;
      const auto r = per->quantityArray(axes[a], d::Length, 2);
      if (!(r[1] > r[0])) per->error(axes[a], "must be [lo, hi] with hi > lo");
      c.periodic[a] = true;
      c.periodic_lo[a] = r[0];
      c.periodic_len[a] = r[1] - r[0];
    }
    per->finish();
  }
  t->finish();
}

void checkPartsAreUsed(io::DeckTable& root, const Scene& s) {
  if (s.mesh.elementCount() == 0 && s.particles.size() == 0)
    root.errorHere("the deck defines no [[mesh]] and no [[particles]]");
  for (std::size_t p = 0; p < s.parts.size(); ++p) {
    const bool has_elements =
        std::find(s.mesh.part.begin(), s.mesh.part.end(), Index(p)) != s.mesh.part.end();
    const bool has_particles = std::find(s.particles.part.begin(), s.particles.part.end(),
                                         Index(p)) != s.particles.part.end();
    if (!has_elements && !has_particles)
      root.errorHere("part '" + s.parts[p].name +
                     "' has no elements or particles (no [[mesh]] or [[particles]] uses it)");
    if (has_particles && s.materials[s.parts[p].material].isRigid())
      root.errorHere("part '" + s.parts[p].name +
                     "' has particles but a rigid material (rigid particles are not supported)");
    if (has_elements && has_particles)
      root.errorHere("part '" + s.parts[p].name +
                     "' has both elements and particles: use one part for each");
  }
}

/// Elements sorted (stably) by part so that each part is one contiguous group.
void sortElementsByPart(Mesh& m) {
  std::vector<Index> order(m.part.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](Index a, Index b) { return m.part[a] < m.part[b]; });
  std::vector<Index> conn(m.conn.size()), part(m.part.size());
  std::vector<std::uint8_t> zone(m.zone.size());
  for (std::size_t e = 0; e < order.size(); ++e) {
    part[e] = m.part[order[e]];
    std::copy_n(&m.conn[8 * order[e]], 8, &conn[8 * e]);
    if (!zone.empty()) zone[e] = m.zone[order[e]];
  }
  m.conn.swap(conn);
  m.part.swap(part);
  m.zone.swap(zone);
}

void readNodeSets(io::DeckTable& root, Scene& s) {
  const Index nn = s.mesh.nodeCount();
  Real extent = 0.0;
  for (Index a = 0; a < 3; ++a) {
    Real lo = 1e300, hi = -1e300;
    for (Index n = 0; n < nn; ++n) {
      lo = std::min(lo, s.mesh.x[3 * n + a]);
      hi = std::max(hi, s.mesh.x[3 * n + a]);
    }
    extent = std::max(extent, hi - lo);
  }
  for (auto& t : root.tableArray("node_set")) {
    NodeSet ns;
    ns.name = t.string("name");
    checkUniqueName(t, s.node_sets, ns.name);
    std::vector<char> in_part;
    if (t.has("part")) {
      const Index p = findByName(t, "part", s.parts, "part");
      in_part.assign(nn, 0);
      for (Index e = 0; e < s.mesh.elementCount(); ++e)
        if (s.mesh.part[e] == p)
          for (int k = 0; k < 8; ++k) in_part[s.mesh.conn[8 * e + k]] = 1;
    }
    const int selectors = int(t.has("plane")) + int(t.has("box")) + int(t.has("all"));
    if (selectors != 1) t.errorHere("a node set needs exactly one of 'plane', 'box' or 'all'");
    std::function<bool(const Real*)> inside;
    if (t.has("plane")) {
      auto pl = t.table("plane");
      const int axis = parseAxis(pl, "axis");
      const Real at = pl.quantity("at", d::Length);
      const Real tol = pl.quantity("tolerance", d::Length, 1e-6 * extent);
      if (!(tol >= 0.0)) pl.error("tolerance", "must not be negative");
      pl.finish();
      inside = [=](const Real* x) { return std::fabs(x[axis] - at) <= tol; };
    } else if (t.has("box")) {
      auto bx = t.table("box");
      const auto lo = bx.quantityArray("min", d::Length, 3);
      const auto hi = bx.quantityArray("max", d::Length, 3);
      bx.finish();
      inside = [=](const Real* x) {
        for (int a = 0; a < 3; ++a)
          if (x[a] < lo[a] || x[a] > hi[a]) return false;
        return true;
      };
    } else {
      if (!t.boolean("all", false)) t.error("all", "must be true when given");
      inside = [](const Real*) { return true; };
    }
    for (Index n = 0; n < nn; ++n)
      if ((in_part.empty() || in_part[n]) && inside(&s.mesh.x[3 * n])) ns.nodes.push_back(n);
    if (ns.nodes.empty()) t.errorHere("node set '" + ns.name + "' selects no nodes");
    t.finish();
    s.node_sets.push_back(std::move(ns));
  }
}

void readBoundaries(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("boundary")) {
    Boundary b;
    b.node_set = findByName(t, "node_set", s.node_sets, "node set");
    bool any = false;
    if (t.has("fix")) {
      for (const auto& a : t.stringArray("fix")) {
        if (a == "all")
          b.fix = {true, true, true};
        else if (a == "x" || a == "y" || a == "z")
          b.fix[a[0] - 'x'] = true;
        else
          t.error("fix", "has unknown axis \"" + a + "\"; expected \"x\", \"y\", \"z\" or \"all\"");
        any = true;
      }
    }
    if (auto v = t.optTable("velocity")) {
      for (int a = 0; a < 3; ++a) {
        const std::string key(1, char('x' + a));
        if (auto val = v->optQuantity(key, d::Velocity)) {
          if (b.fix[a]) v->error(key, "conflicts with 'fix' on the same axis");
          b.velocity[a] = *val;
          any = true;
        }
      }
      v->finish();
    }
    if (!any) t.errorHere("a boundary needs 'fix' and/or 'velocity'");
    t.finish();
    s.boundaries.push_back(b);
  }
}

void readInitialVelocities(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("initial_velocity")) {
    InitialVelocity iv;
    if (t.has("part") == t.has("node_set"))
      t.errorHere("an initial velocity needs exactly one of 'part' or 'node_set'");
    if (t.has("part"))
      iv.part = findByName(t, "part", s.parts, "part");
    else
      iv.node_set = findByName(t, "node_set", s.node_sets, "node set");
    if (t.has("velocity")) {
      const auto v = t.quantityArray("velocity", d::Velocity, 3);
      std::copy(v.begin(), v.end(), iv.velocity.begin());
    }
    if (t.has("angular_velocity")) {
      const auto w = t.quantityArray("angular_velocity", d::Rate, 3);
      std::copy(w.begin(), w.end(), iv.angular_velocity.begin());
      if (t.has("center")) {
        const auto c = t.quantityArray("center", d::Length, 3);
        std::copy(c.begin(), c.end(), iv.center.begin());
      }
    }
    t.finish();
    s.initial_velocities.push_back(iv);
  }
}

void readDetonations(io::DeckTable& root, Scene& s) {
  auto isExplosive = [&](Index part) {
    return std::holds_alternative<HighExplosiveParams>(s.materials[s.parts[part].material].model);
  };
  for (auto& t : root.tableArray("detonation")) {
    Detonation det;
    if (t.has("point") == t.has("plane"))
      t.errorHere("a detonation needs exactly one of 'point' or 'plane'");
    if (t.has("point")) {
      const auto x = t.quantityArray("point", d::Length, 3);
      std::copy(x.begin(), x.end(), det.point.begin());
    } else {
      io::DeckTable pl = t.table("plane");
      det.plane = true;
      const auto x = pl.quantityArray("point", d::Length, 3);
      const auto n = pl.quantityArray("normal", d::None, 3);
      const Real len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len > 0.0)) pl.error("normal", "must not be the zero vector");
      for (int i = 0; i < 3; ++i) {
        det.point[i] = x[i];
        det.normal[i] = n[i] / len;
      }
      pl.finish();
    }
    det.time = t.quantity("time", d::Time, 0.0);
    if (!(det.time >= 0.0)) t.error("time", "must not be negative");
    if (t.has("part")) {
      det.part = findByName(t, "part", s.parts, "part");
      if (!isExplosive(*det.part)) t.error("part", "is not a high_explosive part");
    }
    t.finish();
    s.detonations.push_back(det);
  }
  // A part that burns on its lighting time must be lit by something.
  auto parts = root.tableArray("part");
  for (std::size_t i = 0; i < s.parts.size(); ++i) {
    const auto* he = std::get_if<HighExplosiveParams>(&s.materials[s.parts[i].material].model);
    if (!he || he->burn == materials::HighExplosiveModel::kBeta) continue;
    const bool lit = std::any_of(s.detonations.begin(), s.detonations.end(), [&](const auto& d) {
      return !d.part || *d.part == static_cast<Index>(i);
    });
    if (!lit)
      parts[i].error("material",
                     "is a high explosive with a programmed burn, but no "
                     "[[detonation]] lights part '" +
                         s.parts[i].name + "'");
  }
}

/// Indices of the names in t[key] (an array of strings), each resolved like findByName.
template <class T>
std::vector<Index> namesToIndices(io::DeckTable& t, const std::string& key,
                                  const std::vector<T>& items, const char* what) {
  std::vector<Index> out;
  if (!t.has(key)) return out;
  for (const std::string& name : t.stringArray(key)) {
    std::string near;
    const Index i = indexOfName(items, name, &near);
    if (i < 0)
      t.error(key, std::string("names unknown ") + what + " '" + name + "'" +
                       (near.empty() ? "" : "; did you mean '" + near + "'?"));
    out.push_back(i);
  }
  return out;
}

void readContacts(io::DeckTable& root, Scene& s) {
  std::vector<char> has_particles(s.parts.size(), 0), has_elements(s.parts.size(), 0);
  for (Index p : s.particles.part) has_particles[p] = 1;
  for (Index p : s.mesh.part) has_elements[p] = 1;
  for (auto& t : root.tableArray("contact")) {
    ContactDef c;
    c.name = t.string("name");
    checkUniqueName(t, s.contacts, c.name);
    c.surface = findByName(t, "surface", s.parts, "part");
    if (!has_elements[c.surface])
      t.error("surface", "part '" + s.parts[c.surface].name +
                             "' has no elements: a contact surface is made of solid faces");
    c.particle_parts = namesToIndices(t, "particles", s.parts, "part");
    for (Index p : c.particle_parts)
      if (!has_particles[p])
        t.error("particles", "part '" + s.parts[p].name + "' has no particles");
    c.node_sets = namesToIndices(t, "node_sets", s.node_sets, "node set");
    if (c.particle_parts.empty() && c.node_sets.empty())
      t.errorHere("contact '" + c.name + "' has no slaves: give 'particles' and/or 'node_sets'");
    c.damping = t.number("damping", 0.0);
    if (!(c.damping >= 0.0 && c.damping <= 100.0))
      t.error("damping", "must lie in [0, 100] (% of critical damping)");
    c.stiffness_scale = t.number("stiffness_scale", c.stiffness_scale);
    if (!(c.stiffness_scale > 0.0 && c.stiffness_scale <= 1.0))
      t.error("stiffness_scale", "must lie in (0, 1] (the explicit step stays stable below 4)");
    c.node_thickness = t.quantity("node_thickness", d::Length, 0.0);
    if (!(c.node_thickness >= 0.0)) t.error("node_thickness", "must not be negative");
    c.particle_thickness = t.number("particle_thickness", c.particle_thickness);
    if (!(c.particle_thickness > 0.0))
      t.error("particle_thickness", "must be positive (a multiple of the particle spacing)");
    c.dt_factor = t.number("step_limit", c.dt_factor);
    if (!(c.dt_factor >= 0.0 && c.dt_factor <= 1.0))
      t.error("step_limit",
              "must lie in [0, 1] (the penetration bound as a fraction of the "
              "thickness; 0 turns the limit off)");
    c.skin = t.quantity("skin", d::Length, 0.0);
    if (!(c.skin >= 0.0)) t.error("skin", "must not be negative");
    if (t.has("impulse_reference")) {
      const auto band = t.quantityArray("impulse_reference", d::Force * d::Time, 2);
      if (!(band[0] >= 0.0 && band[1] >= band[0]))
        t.error("impulse_reference", "must be [low, high] with 0 <= low <= high");
      c.impulse_reference = std::array<Real, 2>{band[0], band[1]};
    }
    if (auto f = t.optTable("friction")) {
      c.mu_s = f->number("static", 0.0);
      c.mu_d = f->number("dynamic", c.mu_s);
      c.decay = f->quantity("decay", units::dim::Time / units::dim::Length, 0.0);
      if (!(c.mu_s >= 0.0)) f->error("static", "must not be negative");
      if (!(c.mu_d >= 0.0 && c.mu_d <= c.mu_s)) f->error("dynamic", "must lie in [0, static]");
      if (!(c.decay >= 0.0)) f->error("decay", "must not be negative");
      f->finish();
    }
    t.finish();
    s.contacts.push_back(std::move(c));
  }
  for (auto& t : root.tableArray("tied")) {
    TiedDef c;
    c.name = t.string("name");
    checkUniqueName(t, s.ties, c.name);
    c.node_set = findByName(t, "node_set", s.node_sets, "node set");
    c.surface = findByName(t, "surface", s.parts, "part");
    if (!has_elements[c.surface])
      t.error("surface", "part '" + s.parts[c.surface].name +
                             "' has no elements: a tied surface is made of solid faces");
    c.tolerance = t.quantity("tolerance", d::Length, 0.0);
    if (!(c.tolerance >= 0.0)) t.error("tolerance", "must not be negative");
    c.stiffness_scale = t.number("stiffness_scale", c.stiffness_scale);
    if (!(c.stiffness_scale > 0.0 && c.stiffness_scale <= 1.0))
      t.error("stiffness_scale", "must lie in (0, 1]");
    t.finish();
    s.ties.push_back(std::move(c));
  }
  for (auto& t : root.tableArray("load")) {
    NodalLoad l;
    l.node_set = findByName(t, "node_set", s.node_sets, "node set");
    const auto f = t.quantityArray("force", d::Force, 3);
    std::copy(f.begin(), f.end(), l.force.begin());
    t.finish();
    s.loads.push_back(l);
  }
  for (auto& t : root.tableArray("target")) {
    Target g;
    g.part = findByName(t, "part", s.parts, "part");
    if (!s.materials[s.parts[g.part].material].isRigid())
      t.error("part", "part '" + s.parts[g.part].name + "' is not rigid (model = \"rigid\")");
    for (const Target& o : s.targets)
      if (o.part == g.part) t.error("part", "already has a [[target]]");
    g.free = t.choice("motion", {"fixed", "free"}, "fixed") == "free";
    if (g.free) {
      g.mass = t.quantity("mass", d::Mass, 0.0);
      if (!(g.mass >= 0.0)) t.error("mass", "must be positive");
      if (t.has("axis")) g.axis = parseAxis(t, "axis");
      if (auto sp = t.optTable("spring")) {
        if (g.axis < 0) sp->errorHere("a spring to ground needs the target's 'axis'");
        g.spring_k = sp->quantity("stiffness", d::Force / d::Length, 0.0);
        g.spring_c = sp->quantity("damping", d::Force / d::Velocity, 0.0);
        if (!(g.spring_k >= 0.0)) sp->error("stiffness", "must not be negative");
        if (!(g.spring_c >= 0.0)) sp->error("damping", "must not be negative");
        sp->finish();
      }
    }
    t.finish();
    s.targets.push_back(g);
  }
  for (auto& t : root.tableArray("cor_probe")) {
    CorProbe c;
    c.name = t.string("name");
    checkUniqueName(t, s.cor_probes, c.name);
    const auto lo = t.quantityArray("min", d::Length, 3), hi = t.quantityArray("max", d::Length, 3);
    const auto n = t.quantityArray("normal", d::None, 3);
    const Real len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0)) t.error("normal", "must not be the zero vector");
    for (int a = 0; a < 3; ++a) {
      if (!(hi[a] > lo[a])) t.error("max", "must exceed 'min' on every axis");
      c.lo[a] = lo[a];
      c.hi[a] = hi[a];
      c.normal[a] = n[a] / len;
    }
    Index tagged = 0;
    for (Index i = 0; i < s.particles.size(); ++i) {
      bool in = true;
      for (int a = 0; a < 3; ++a)
        in &= s.particles.x[3 * i + a] >= lo[a] && s.particles.x[3 * i + a] <= hi[a];
      tagged += in ? 1 : 0;
    }
    if (tagged == 0) t.errorHere("cor_probe '" + c.name + "' tags no particle at t = 0");
    t.finish();
    s.cor_probes.push_back(c);
  }
}

}  // namespace

Scene buildScene(io::Deck& deck) {
  Scene s;
  s.deck_path = deck.path();
  const std::string hash_input = deck.hashInput();
  s.deck_hash = hex64(fnv1a(hash_input.data(), hash_input.size()));
  io::DeckTable root = deck.root();
  readRun(root, s);
  readOutput(root, s);
  for (auto& t : root.tableArray("material")) {
    Material m = parseMaterial(t);
    checkUniqueName(t, s.materials, m.name);
    s.materials.push_back(std::move(m));
  }
  if (s.materials.empty()) root.errorHere("the deck defines no [[material]]");
  readParts(root, s);
  readMeshes(root, s);
  readParticles(root, s);
  readSphConfig(root, s);
  checkPartsAreUsed(root, s);
  sortElementsByPart(s.mesh);
  readNodeSets(root, s);
  readBoundaries(root, s);
  readInitialVelocities(root, s);
  readDetonations(root, s);
  readContacts(root, s);
  readPhases(root, s);
  root.finish();
  return s;
}

}  // namespace ejecta::scene
