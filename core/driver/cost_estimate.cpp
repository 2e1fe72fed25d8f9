/// \file
/// The run's cost estimate (issue 17).
#include "core/driver/cost_estimate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/io/log.hpp"
#include "core/scene/element_roles.hpp"

namespace ejecta::driver {

using io::duration;
using io::fmt;

namespace {

/// Particles of each part the run will have free at most.
std::vector<Index> particlesToCome(const scene::Scene& s, const ParticleState& P) {
  std::vector<Index> n(s.parts.size(), 0);
  const auto part = hostRead(P.part());
  for (Index i = 0; i < P.size(); ++i) ++n[static_cast<std::size_t>(part[i])];
  const std::vector<scene::ElementRole> roles = scene::elementRoles(s);
  for (Index e = 0; e < s.mesh.elementCount(); ++e)
    if (roles[static_cast<std::size_t>(e)] == scene::ElementRole::Uncoupled) {
      const std::size_t p = static_cast<std::size_t>(s.mesh.part[e]);
      const Index q = s.parts[p].conversion.nq;
      n[p] += q * q * q;
    }
  return n;
}

/// A scene of one part's particles alone: an 8 x 8 x 8 lattice at rest, its material and SPH
/// settings, nothing else (no mesh, contact, load or conversion).
scene::Scene lattice(const scene::Scene& s, Index part) {
  scene::Scene c;
  c.run = s.run;
  c.run.method = scene::Method::Hybrid;
  c.run.max_cycles = 0;
  c.output = s.output;
  c.health = s.health;
  c.materials = s.materials;
  c.parts = s.parts;
  for (scene::Part& p : c.parts) p.conversion.on = false;
  c.sph = s.sph;
  c.sph.periodic = {false, false, false};
  constexpr int n = 8;
  const Real dx = 1e-3;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        c.particles.x.insert(c.particles.x.end(), {(i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx});
        c.particles.velocity.insert(c.particles.velocity.end(), {0.0, 0.0, 0.0});
        c.particles.volume.push_back(dx * dx * dx);
        c.particles.spacing.push_back(dx);
        c.particles.part.push_back(part);
        c.particles.fixed.push_back(0);
      }
  return c;
}

}  // namespace

std::vector<ParticleCost> particleCosts(const scene::Scene& s, const ParticleState& P,
                                        Backend backend, int threads) {
  std::vector<ParticleCost> out;
  const std::vector<Index> coming = particlesToCome(s, P);
  for (std::size_t p = 0; p < coming.size(); ++p) {
    if (coming[p] == 0) continue;
    ParticleCost c;
    c.part = static_cast<Index>(p);
    c.particles = coming[p];
    const scene::SphSettings& sph = s.parts[p].sph;
    c.neighbours = std::min(4.0 / 3.0 * std::numbers::pi * std::pow(2.0 * sph.cslh, 3.0),
                            static_cast<double>(sph.memory));
    // A lattice the part's settings cannot run (a model that needs what the deck around it
    // gives) is left unpriced: the estimate never stops a run.
    try {
      const scene::Scene cal = lattice(s, c.part);
      auto solver = makeSolver(cal, backend, threads);
      solver->step();  // builds the lists
      const auto t0 = std::chrono::steady_clock::now();
      constexpr int kCycles = 3;
      for (int k = 0; k < kCycles; ++k) solver->step();
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double pairs = static_cast<double>(solver->neighbors().stats().pairs);
      c.seconds_per_pair = pairs > 0 ? wall / (kCycles * pairs) : 0.0;
    } catch (const std::exception&) {
      c.seconds_per_pair = 0.0;
    }
    out.push_back(c);
  }
  return out;
}

std::string costEstimate(const scene::Scene& s, double dt0, double mesh_per_cycle, int timed,
                         const std::string& how, const std::vector<ParticleCost>& particles) {
  const double cycles = std::ceil(s.run.end_time / dt0);
  std::string out = "  estimated cycles: >= " + fmt("%.0f", cycles) + " (end time / initial dt)";
  if (timed <= 0) return out;
  double per_cycle = 0.0;
  std::string priced;
  for (const ParticleCost& c : particles) {
    per_cycle += static_cast<double>(c.particles) * c.neighbours * c.seconds_per_pair;
    priced += (priced.empty() ? "" : "; ") + std::to_string(c.particles) + " of part '" +
              s.parts[static_cast<std::size_t>(c.part)].name + "' x " + fmt("%.0f", c.neighbours) +
              " neighbours x " + fmt("%.3g", 1e9 * c.seconds_per_pair) + " ns per pair";
  }
  out += "\n  estimated wall time: " + duration(cycles * mesh_per_cycle);
  if (per_cycle > 0.0) out += " to " + duration(cycles * (mesh_per_cycle + per_cycle));
  out += " (" + how + ": the mesh " + fmt("%.3g", 1e3 * mesh_per_cycle) + " ms per cycle over " +
         std::to_string(timed) + " timed cycles";
  if (per_cycle > 0.0)
    out +=
        "; the second figure adds every particle the run will have, free from the start: " + priced;
  return out + "; list builds and contact are not priced, and the step may fall)";
}

}  // namespace ejecta::driver
