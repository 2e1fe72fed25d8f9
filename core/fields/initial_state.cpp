/// \file
/// Scene -> State at t = 0 (see initial_state.hpp).
#include "core/fields/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>
#include <variant>

#include "core/io/deck.hpp"
#include "core/scene/element_roles.hpp"
#include "core/scene/lighting_time.hpp"
#include "core/sph/smoothing_length.hpp"
#include "kernels/fem/hex8_geometry.hpp"

namespace ejecta {

namespace {

/// A mass must be a normal positive number: density x volume may overflow or underflow for
/// values each in range (a 1e155 m particle, a 1e-320 kg/m^3 density).
void checkMass(const scene::Scene& sc, const char* what, Index i, Index part, Real m) {
  if (std::isnormal(m) && m > 0.0) return;
  std::ostringstream os;
  os << sc.deck_path << ":1:1: error: " << what << " " << i << " of part '" << sc.parts[part].name
     << "' has mass " << m << " kg (density x volume is not a finite positive number)";
  throw io::DeckError(os.str());
}

void initializeHexes(const scene::Scene& sc, State& s) {
  const scene::Mesh& mesh = sc.mesh;
  // A rank's piece: owned first, ghosts after, with the global ids of its entities.
  const Index owned_nodes = mesh.owned_nodes < 0 ? mesh.nodeCount() : mesh.owned_nodes;
  const Index owned_elements = mesh.owned_elements < 0 ? mesh.elementCount() : mesh.owned_elements;
  // Only nodout.csv reads the nodes' acceleration (the mean over a history node set).
  const bool acceleration = std::any_of(sc.node_sets.begin(), sc.node_sets.end(),
                                        [](const scene::NodeSet& ns) { return ns.history; });
  s.nodes.resize(owned_nodes, mesh.nodeCount() - owned_nodes, acceleration);
  if (!mesh.node_id.empty())
    std::copy(mesh.node_id.begin(), mesh.node_id.end(), hostEdit(s.nodes.globalId()).begin());
  std::copy(mesh.x.begin(), mesh.x.end(), hostEdit(s.nodes.position()).begin());
  HexLayout layout;
  for (const auto& p : sc.parts) {
    layout.hourglass_state |= p.hourglass_form != fem::HourglassForm::None;
    layout.history_stride =
        std::max(layout.history_stride, sc.materials[p.material].historyStride());
  }
  layout.track_strain = sc.output.element_strain;
  for (const auto& p : sc.parts)
    layout.track_strain |= p.conversion.principal_strain > 0.0 || p.erosion.principal_strain > 0.0;
  layout.sound_speed = scene::hasBondedZones(sc);
  for (const auto& p : sc.parts)
    layout.stable_step |= p.conversion.min_time_step > 0.0 || p.erosion.min_time_step > 0.0;
  HexState& H = s.hexes;
  H.resize(owned_elements, mesh.elementCount() - owned_elements, layout);
  if (!mesh.element_id.empty())
    std::copy(mesh.element_id.begin(), mesh.element_id.end(), hostEdit(H.globalId()).begin());
  std::copy(mesh.conn.begin(), mesh.conn.end(), hostEdit(H.connectivity()).begin());
  std::copy(mesh.part.begin(), mesh.part.end(), hostEdit(H.part()).begin());
  H.rebuildGroups();  // elements were sorted by part when the scene was built
  const int history = layout.history_stride;
  auto hist = hostEdit(H.history());
  auto energy = hostEdit(H.energy());
  for (const HexGroup& g : H.groups()) {
    const scene::Material& mat = sc.materials[sc.parts[g.part].material];
    // Johnson-Cook temperature starts at the room temperature.
    if (const auto* jc = std::get_if<scene::JohnsonCookParams>(&mat.model))
      for (Index e = g.range.begin; e < g.range.end; ++e) hist[history * e] = jc->T_room;
    const Real e0 = mat.initialSpecificEnergy();
    for (Index e = g.range.begin; e < g.range.end; ++e) energy[e] = e0;
    // Explosive: lighting time at the initial centroid.
    if (const auto* he = std::get_if<scene::HighExplosiveParams>(&mat.model))
      for (Index e = g.range.begin; e < g.range.end; ++e) {
        Real c[3] = {0, 0, 0};
        for (int I = 0; I < 8; ++I)
          for (int i = 0; i < 3; ++i) c[i] += 0.125 * mesh.x[3 * mesh.conn[8 * e + I] + i];
        hist[history * e] = scene::lightingTime(sc, c, g.part, he->D);
      }
  }
}

void initializeParticles(const scene::Scene& sc, State& s, bool distributed) {
  const scene::Particles& P = sc.particles;
  const Index n = P.size();
  // The layout covers the deck's particles and those conversion will create.
  ParticleLayout layout;
  layout.contact_force = !sc.contacts.empty();
  bool reconstructs = false;
  auto cover = [&](const scene::Part& part) {
    layout.history_stride =
        std::max(layout.history_stride, sc.materials[part.material].historyStride());
    layout.artificial_stress |= part.sph.artificial_stress > 0.0;
    layout.gradient_correction |= part.sph.gradient_correction;
    layout.summation_density |= part.sph.summation_density;
    layout.anisotropic_h |= part.conversion.max_aspect > 0.0;
    reconstructs |= part.sph.reconstruct_viscosity;
  };
  for (Index i = 0; i < n; ++i) cover(sc.parts[P.part[i]]);
  bool converts = false;
  for (const scene::Part& part : sc.parts)
    if (part.conversion.on) cover(part), converts = true;
  if (n == 0 && !converts) return;
  layout.bonded = converts;
  // Who reads a particle's L after its own material update: the force pass's reconstruction,
  // the ellipsoidal h's neighbours, the bonded reactions, a rank's ghosts.
  layout.velocity_gradient = reconstructs || layout.anisotropic_h || converts || distributed ||
                             sc.sph.keep_velocity_gradient;
  ParticleState& S = s.particles;
  S.resize(n, 0, layout);
  const std::vector<Real> spacing_max = sph::partSpacingMax(P.spacing, P.part, sc.parts.size());
  {
    auto x = hostEdit(S.position()), v = hostEdit(S.velocity()), mass = hostEdit(S.mass());
    auto rho = hostEdit(S.density()), vol = hostEdit(S.volume()), dx = hostEdit(S.spacing());
    auto h0 = hostEdit(S.initialSmoothingLength()), h = hostEdit(S.smoothingLength());
    auto e = hostEdit(S.energy());
    auto part_of = hostEdit(S.part());
    auto fixed = hostEdit(S.fixedAxes());
    for (Index i = 0; i < n; ++i) {
      const scene::Part& part = sc.parts[P.part[i]];
      const scene::Material& mat = sc.materials[part.material];
      for (int a = 0; a < 3; ++a) {
        x[3 * i + a] = P.x[3 * i + a];
        v[3 * i + a] = P.velocity[3 * i + a];
      }
      mass[i] = mat.density() * P.volume[i];
      checkMass(sc, "particle", i, P.part[i], mass[i]);
      rho[i] = mat.density();
      vol[i] = mass[i] / mat.density();
      dx[i] = P.spacing[i];
      h0[i] = sph::initialSmoothingLength(part.sph.cslh, spacing_max[P.part[i]]);
      h[i] = h0[i];
      e[i] = mat.initialSpecificEnergy();
      part_of[i] = P.part[i];
      fixed[i] = P.fixed[i];
    }
    for (const scene::EnergyDeposit& d : sc.energy_deposits) {
      Real m = 0;
      for (Index i : d.particles) m += mass[i];
      for (Index i : d.particles) e[i] += d.energy / m;
    }
  }
  S.rebuildGroups();
  const int history = layout.history_stride;
  if (history == 0) return;
  const auto x = hostRead(S.position());
  auto hist = hostEdit(S.history());
  for (const ParticleGroup& g : S.groups()) {
    const scene::Material& mat = sc.materials[sc.parts[g.part].material];
    for (Index i = g.range.begin; i < g.range.end; ++i) {
      Real* h = &hist[history * i];
      if (const auto* jc = std::get_if<scene::JohnsonCookParams>(&mat.model)) h[0] = jc->T_room;
      if (const auto* he = std::get_if<scene::HighExplosiveParams>(&mat.model))
        h[0] = scene::lightingTime(sc, &x[3 * i], g.part, he->D);
    }
  }
}

/// The geostatic state of a soil element whose centroid lies h below the surface: the
/// compaction x = ln(rho / rho0) on the EOS's loading curve at the mean stress
/// p0 = rho0 g h (1 + 2 k0) / 3 (bisection: the curve does not decrease), and the stress
/// diag(k0 sv, k0 sv, sv) with sv = -rho0 g h. Throws when the loading curve does not reach p0
/// or the deviator exceeds the strength at p0.
struct Geostatic {
  Real x = 0;
  Real sigma[6] = {0, 0, 0, 0, 0, 0};
};
Geostatic geostaticState(const scene::Scene& sc, Index part, Real rho0, Real h) {
  Geostatic r;
  if (!(h > 0.0)) return r;
  const scene::Part& P = sc.parts[part];
  const auto& soil = std::get<scene::SoilParams>(sc.materials[P.material].model);
  const Real sv = sc.run.gravity[2] * rho0 * h;  // gravity < 0: compression
  const Real p0 = -sv * (1.0 + 2.0 * P.geostatic.k0) / 3.0;
  const materials::Table& curve = soil.eos.pressure;
  auto fail = [&](const std::string& why) {
    throw io::DeckError(sc.deck_path + ":1:1: error: part '" + P.name + "': geostatic stress " +
                        why);
  };
  Real lo = 0.0, hi = curve.x[curve.n - 1];
  if (curve.eval(hi) < p0)
    fail("at depth " + std::to_string(h) + " m (mean stress " + std::to_string(p0) +
         " Pa) is beyond the compaction curve");
  for (int it = 0; it < 200 && hi - lo > 1e-15 * (1.0 + hi); ++it) {
    const Real mid = 0.5 * (lo + hi);
    (curve.eval(mid) < p0 ? lo : hi) = mid;
  }
  r.x = hi;
  const Real shear = std::fabs(sv - P.geostatic.k0 * sv);
  if (shear > soil.yield.eval(p0) * (1.0 + 1e-12))
    fail("with k0 = " + std::to_string(P.geostatic.k0) + " asks for a shear stress of " +
         std::to_string(shear) + " Pa at depth " + std::to_string(h) +
         " m, above the soil's strength there (" + std::to_string(soil.yield.eval(p0)) + " Pa)");
  r.sigma[0] = r.sigma[1] = P.geostatic.k0 * sv;
  r.sigma[2] = sv;
  return r;
}

/// Element volume, density and mass from the undeformed mesh; m_e / 8 to each of its nodes, in
/// increasing element global id (a node's mass is the same sum on every rank count). A part at
/// geostatic rest starts compacted (its density and mass the loading curve's at its depth)
/// and stressed.
void assignElementMasses(const scene::Scene& sc, State& s) {
  const scene::Mesh& mesh = sc.mesh;
  auto vol = hostEdit(s.hexes.volume()), vol0 = hostEdit(s.hexes.initialVolume());
  auto density = hostEdit(s.hexes.density()), mass = hostEdit(s.hexes.mass());
  auto node_mass = hostEdit(s.nodes.mass());
  const int history = s.hexes.historyStride();
  auto stress = hostEdit(s.hexes.stress());
  auto hist = hostEdit(s.hexes.history());
  std::vector<Index> order(static_cast<std::size_t>(mesh.elementCount()));
  std::iota(order.begin(), order.end(), Index(0));
  if (!mesh.element_id.empty())
    std::sort(order.begin(), order.end(),
              [&](Index a, Index b) { return mesh.element_id[a] < mesh.element_id[b]; });
  for (const Index e : order) {
    fem::Hex8Coords X;
    for (int I = 0; I < 8; ++I)
      for (int i = 0; i < 3; ++i) X.x[i][I] = mesh.x[3 * mesh.conn[8 * e + I] + i];
    fem::Hex8Geometry g;
    fem::computeHex8Geometry(X, g);
    if (!(g.volume > 0.0)) {
      std::ostringstream os;
      os << sc.deck_path << ":1:1: error: element "
         << (mesh.element_id.empty() ? GlobalId(e) : mesh.element_id[e]) << " of part '"
         << sc.parts[mesh.part[e]].name << "' has non-positive initial volume " << g.volume
         << " m^3 (inverted or degenerate mesh)";
      throw io::DeckError(os.str());
    }
    Real rho = sc.materials[sc.parts[mesh.part[e]].material].density();
    if (sc.parts[mesh.part[e]].geostatic.on) {
      Real zc = 0.0;
      for (int I = 0; I < 8; ++I) zc += 0.125 * X.x[2][I];
      const Geostatic gs =
          geostaticState(sc, mesh.part[e], rho, sc.parts[mesh.part[e]].geostatic.surface - zc);
      for (int c = 0; c < 6; ++c) stress[6 * e + c] = gs.sigma[c];
      hist[history * e] = gs.x;  // the soil's history slot 0: the largest compaction
      rho *= std::exp(gs.x);
    }
    checkMass(sc, "element", e, mesh.part[e], rho * g.volume);
    vol[e] = g.volume;
    vol0[e] = g.volume;
    density[e] = rho;
    mass[e] = rho * g.volume;
    for (int I = 0; I < 8; ++I) node_mass[mesh.conn[8 * e + I]] += rho * g.volume / 8.0;
  }
}

/// A target body's mass is the given one, else its nodes' lumped mass. A free body carries it
/// itself: its nodes' masses become zero (they move with the body) and its elements' masses
/// are scaled to sum to the body's.
std::vector<Real> assignTargetMasses(const scene::Scene& sc, State& s, const ModelSums* sums) {
  // The owned entities' values by global id, summed in that order (over the ranks with sums).
  const scene::Mesh& m = sc.mesh;
  const Index owned_nodes = m.owned_nodes >= 0 ? m.owned_nodes : m.nodeCount();
  const Index owned_elements = m.owned_elements >= 0 ? m.owned_elements : m.elementCount();
  auto total = [&](std::vector<std::pair<GlobalId, Real>> v) {
    if (sums) return sums->inIdOrder(v);
    std::sort(v.begin(), v.end());
    Real t = 0.0;
    for (const auto& [id, value] : v) t += value;
    return t;
  };
  std::vector<Real> mass;
  auto nm = hostEdit(s.nodes.mass());
  auto hex_mass = hostEdit(s.hexes.mass());
  const auto hex_part = hostRead(s.hexes.part());
  for (const scene::Target& t : sc.targets) {
    const std::vector<Index> nodes = scene::partNodes(m, t.part);
    std::vector<std::pair<GlobalId, Real>> node_mass;
    for (Index n : nodes)
      if (n < owned_nodes) node_mass.emplace_back(m.node_id.empty() ? n : m.node_id[n], nm[n]);
    mass.push_back(t.mass > 0.0 ? t.mass : total(node_mass));
    if (t.free)
      for (Index n : nodes) nm[n] = 0.0;
  }
  for (std::size_t k = 0; k < sc.targets.size(); ++k) {
    if (!sc.targets[k].free) continue;
    const Index part = sc.targets[k].part;
    std::vector<std::pair<GlobalId, Real>> part_mass;
    for (Index e = 0; e < owned_elements; ++e)
      if (hex_part[e] == part)
        part_mass.emplace_back(m.element_id.empty() ? e : m.element_id[e], hex_mass[e]);
    const Real scale = mass[k] / total(part_mass);
    for (Index e = 0; e < s.hexes.size(); ++e)
      if (hex_part[e] == part) hex_mass[e] *= scale;
  }
  return mass;
}

}  // namespace

std::vector<Real> initializeState(const scene::Scene& scene, State& s, const ModelSums* sums,
                                  bool distributed) {
  initializeHexes(scene, s);
  assignElementMasses(scene, s);
  initializeParticles(scene, s, distributed);
  return assignTargetMasses(scene, s, sums);
}

}  // namespace ejecta
