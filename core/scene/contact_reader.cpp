/// \file
/// Reads [[contact]], [[tied]], [[load]], [[target]] and [[cor_probe]] into a Scene.
#include "core/scene/contact_reader.hpp"

#include <array>
#include <cmath>

#include "core/scene/deck_lookup.hpp"
#include "core/scene/element_roles.hpp"

namespace ejecta::scene {

namespace {

namespace d = units::dim;

/// Parts that hold elements (a surface is made of solid faces).
std::vector<char> partsWithElements(const Scene& s) {
  std::vector<char> has(s.parts.size(), 0);
  for (Index p : s.mesh.part) has[p] = 1;
  return has;
}

void readContactDefs(io::DeckTable& root, Scene& s) {
  std::vector<char> has_particles(s.parts.size(), 0);
  for (Index p : s.particles.part) has_particles[p] = 1;
  const std::vector<char> has_elements = partsWithElements(s);
  for (auto& t : root.tableArray("contact")) {
    ContactDef c;
    c.name = t.string("name");
    checkUniqueName(t, s.contacts, c.name);
    c.surface = findByName(t, "surface", s.parts, "part");
    if (!has_elements[c.surface])
      t.error("surface", "part '" + s.parts[c.surface].name +
                             "' has no elements: a contact surface is made of solid faces");
    if (t.choice("faces", {"outer", "plain"}, "outer") == "plain") {
      c.faces = ContactFaces::Plain;
      bool any = false;
      const std::vector<std::uint8_t> plain = plainElements(s);
      for (Index e = 0; e < s.mesh.elementCount() && !any; ++e)
        any = s.mesh.part[e] == c.surface && plain[static_cast<std::size_t>(e)];
      if (!any)
        t.error("faces", "part '" + s.parts[c.surface].name +
                             "' has no plain element (every one carries bonded particles or "
                             "converts): \"plain\" takes the surface of those that do not");
    }
    c.particle_parts = namesToIndices(t, "particles", s.parts, "part");
    for (Index p : c.particle_parts)
      // (an all-FEM run of a converting deck keeps its particle slaves: none ever come)
      if (!has_particles[p] && !s.parts[p].conversion.on && s.run.method != Method::Fem)
        t.error("particles",
                "part '" + s.parts[p].name + "' has no particles and does not convert to any");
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
    if (t.has("surface_normal")) {
      const auto n = t.quantityArray("surface_normal", units::dim::None, 3);
      const Real len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(len > 0.0)) t.error("surface_normal", "must be a non-zero vector");
      c.surface_normal = std::array<Real, 3>{n[0] / len, n[1] / len, n[2] / len};
    }
    if (t.has("impulse_reference")) {
      const auto band = t.quantityArray("impulse_reference", d::Force * d::Time, 2);
      if (!(band[0] >= 0.0 && band[1] >= band[0]))
        t.error("impulse_reference", "must be [low, high] with 0 <= low <= high");
      c.impulse_reference = std::array<Real, 2>{band[0], band[1]};
    }
    if (t.has("moment_point")) {
      const auto x = t.quantityArray("moment_point", d::Length, 3);
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(x[a])) t.error("moment_point", "must be finite");
      c.moment_point = {x[0], x[1], x[2]};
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
}

void readTies(io::DeckTable& root, Scene& s) {
  const std::vector<char> has_elements = partsWithElements(s);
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
}

void readLoads(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("load")) {
    NodalLoad l;
    l.node_set = findByName(t, "node_set", s.node_sets, "node set");
    const auto f = t.quantityArray("force", d::Force, 3);
    std::copy(f.begin(), f.end(), l.force.begin());
    t.finish();
    s.loads.push_back(l);
  }
}

void readTargets(io::DeckTable& root, Scene& s) {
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
}

void readCorProbes(io::DeckTable& root, Scene& s) {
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

void readContacts(io::DeckTable& root, Scene& s) {
  readContactDefs(root, s);
  readTies(root, s);
  readLoads(root, s);
  readTargets(root, s);
  readCorProbes(root, s);
}

}  // namespace ejecta::scene
