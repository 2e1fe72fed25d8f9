/// \file
/// DistributedSolver's outputs of the whole model: history rows (contacts, node sets, gauges)
/// and the gauges that follow converted elements' particles (D-65, D-69, D-70).
#include <algorithm>
#include <limits>
#include <numeric>

#include "core/parallel/distributed_solver.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::parallel {

void DistributedSolver::followGauges() {
  // (every rank knows which gauges follow already: nothing to decide once all do)
  bool pending = false;
  for (std::size_t k = 0; k < gauge_particle_.size(); ++k)
    pending |= gauge_converts_[k] && gauge_particle_[k] < 0;
  if (!pending) return;
  const State& st = solver_->state();
  const std::size_t n = global_.gauges.size();
  // Which gauges' elements converted in this pass (their owners know), and their tracers.
  std::vector<Real> due(n, 0.0), at(3 * n, 0.0);
  {
    const auto status = hostRead(st.hexes.status());
    for (std::size_t k = 0; k < n; ++k) {
      const Index e = gauge_element_[k];
      if (gauge_particle_[k] >= 0 || e < 0 || status[e] != fem::kConverted) continue;
      due[k] = 1.0;
      const io::GaugeSample q = io::gaugeSample(global_.gauges[k], e, st);
      for (int a = 0; a < 3; ++a) at[3 * k + a] = q.x[a];
    }
  }
  comm_.max(due.data(), static_cast<int>(n));
  comm_.sum(at.data(), static_cast<int>(3 * n));  // one rank's values and zeros: exact
  const ParticleState& P = st.particles;
  const auto x = hostRead(P.position());
  const auto id = hostRead(P.globalId());
  const auto parent = hostRead(P.parent());
  const auto status = hostRead(P.status());
  for (std::size_t k = 0; k < n; ++k) {
    if (!(due[k] > 0.0)) continue;
    Real best = std::numeric_limits<Real>::infinity();
    std::int64_t best_id = std::numeric_limits<std::int64_t>::max();
    for (Index i = 0; i < P.ownedCount(); ++i) {
      // (the element's particles, wherever they went)
      if (parent[i] != global_.gauges[k].element || status[i] == kParticleBonded) continue;
      Real d2 = 0.0;
      for (int a = 0; a < 3; ++a)
        d2 += (x[3 * i + a] - at[3 * k + a]) * (x[3 * i + a] - at[3 * k + a]);
      if (d2 < best || (d2 == best && id[i] < best_id)) best = d2, best_id = id[i];
    }
    const auto [d, gid] = comm_.minLoc(best, best_id);
    if (gid != std::numeric_limits<std::int64_t>::max()) gauge_particle_[k] = gid;
  }
}

diagnostics::Energies DistributedSolver::energies() const {
  diagnostics::Energies e = solver_->energies();
  Real v[8] = {e.kinetic, e.internal,      e.hourglass,  e.viscous,
               e.contact, e.external_work, e.conversion, solver_->state().budget.initial_total};
  comm_.sum(v, 8);
  e.kinetic = v[0], e.internal = v[1], e.hourglass = v[2], e.viscous = v[3];
  e.contact = v[4], e.external_work = v[5], e.conversion = v[6];
  e.total = e.kinetic + e.internal + e.hourglass + e.viscous + e.contact + e.conversion;
  const Real reference = v[7] + e.external_work;
  e.ratio = reference != 0.0 ? e.total / reference : 1.0;
  return e;
}

std::vector<diagnostics::PartSums> DistributedSolver::partSums() const {
  std::vector<diagnostics::PartSums> parts = solver_->partSums();
  constexpr int kFields = 13;
  std::vector<Real> v;
  for (const diagnostics::PartSums& p : parts)
    v.insert(v.end(), {p.kinetic, p.internal, p.hourglass, p.viscous, p.conversion,
                       p.eroded_kinetic, p.eroded_internal, p.converted_kinetic,
                       p.converted_internal, p.momentum[0], p.momentum[1], p.momentum[2], p.mass});
  comm_.sum(v.data(), static_cast<int>(v.size()));
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Real* q = &v[kFields * k];
    diagnostics::PartSums& p = parts[k];
    p.kinetic = q[0], p.internal = q[1], p.hourglass = q[2], p.viscous = q[3];
    p.conversion = q[4], p.eroded_kinetic = q[5], p.eroded_internal = q[6];
    p.converted_kinetic = q[7], p.converted_internal = q[8];
    p.momentum[0] = q[9], p.momentum[1] = q[10], p.momentum[2] = q[11], p.mass = q[12];
  }
  return parts;
}

std::vector<diagnostics::ContactReport> DistributedSolver::contactReports() const {
  // Each rank's share is what its owned slaves did: forces, impulses, moments, counts and
  // energy add up (rank order), the deepest penetration is the largest; the searches are the
  // same on every rank (the ranks decide them together).
  std::vector<diagnostics::ContactReport> reports = solver_->contact().reports();
  constexpr int kSums = 12;
  std::vector<Real> v, deepest;
  for (const diagnostics::ContactReport& r : reports) {
    v.insert(v.end(),
             {r.force[0], r.force[1], r.force[2], r.impulse[0], r.impulse[1], r.impulse[2],
              r.moment[0], r.moment[1], r.moment[2], Real(r.active), Real(r.punched), r.energy});
    deepest.push_back(r.max_penetration);
  }
  comm_.sum(v.data(), static_cast<int>(v.size()));
  comm_.max(deepest.data(), static_cast<int>(deepest.size()));
  for (std::size_t k = 0; k < reports.size(); ++k) {
    diagnostics::ContactReport& r = reports[k];
    const Real* q = &v[kSums * k];
    for (int a = 0; a < 3; ++a) r.force[a] = q[a], r.impulse[a] = q[3 + a], r.moment[a] = q[6 + a];
    r.active = static_cast<Index>(q[9]);
    r.punched = static_cast<std::int64_t>(q[10]);
    r.energy = q[11];
    r.max_penetration = deepest[k];
  }
  return reports;
}

io::HistoryRow DistributedSolver::historyRow() const {
  io::HistoryRow r;
  r.time = time();
  r.dt = nextDt();
  r.cycle = cycle();
  if (const GlobalId e = halo_->limitingElement(); e >= 0) {
    r.limiting_kind = "element";
    r.limiting_name = global_.parts[global_.mesh.part[e]].name;
    r.limiting_id = e;
  } else if (const GlobalId p = halo_->limitingParticle(); p >= 0) {
    r.limiting_kind = "particle";
    r.limiting_name = global_.parts[halo_->particles()->partOf(p)].name;
    r.limiting_id = p;
  }
  r.eroded = erodedCount();
  r.converted = static_cast<Index>(
      comm_.sum(std::int64_t(diagnostics::convertedCount(solver_->state().hexes))));
  r.particles = halo_->particles() ? halo_->particles()->totalParticles() : 0;
  r.energies = energies();
  r.parts = partSums();
  r.contacts = contactReports();
  r.node_sets = nodeSetMotions();
  r.gauges = gaugeSamples();
  return r;
}

std::vector<io::NodeSetMotion> DistributedSolver::nodeSetMotions() const {
  // The owned nodes of each history set, (set, global id, 9 values) to rank 0, which sums them
  // in the set's (ascending global id) order: the one-rank sums, bit for bit.
  const NodeState& N = solver_->state().nodes;
  const auto x = hostRead(N.position()), v = hostRead(N.velocity()), a = hostRead(N.acceleration());
  std::vector<std::int64_t> keys;
  std::vector<Real> vals;
  std::size_t set = 0;
  for (const scene::NodeSet& ns : local_.node_sets) {
    if (!ns.history) continue;
    for (const Index n : ns.nodes) {
      if (n >= N.ownedCount()) continue;
      keys.insert(keys.end(), {std::int64_t(set), std::int64_t(piece_.nodes[n])});
      for (int d = 0; d < 3; ++d) vals.push_back(x[3 * n + d] - local_.mesh.x[3 * n + d]);
      vals.insert(vals.end(), {v[3 * n], v[3 * n + 1], v[3 * n + 2]});
      vals.insert(vals.end(), {a[3 * n], a[3 * n + 1], a[3 * n + 2]});
    }
    ++set;
  }
  const std::vector<std::int64_t> all_keys = comm_.gatherToRoot(keys);
  const std::vector<Real> all_vals = comm_.gatherToRoot(vals);
  std::vector<io::NodeSetMotion> out;
  if (!comm_.root() || set == 0) return out;
  std::vector<std::size_t> order(all_keys.size() / 2);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return std::pair(all_keys[2 * p], all_keys[2 * p + 1]) <
           std::pair(all_keys[2 * q], all_keys[2 * q + 1]);
  });
  out.resize(set);
  std::vector<std::int64_t> count(set, 0);
  for (const std::size_t k : order) {
    const auto t = static_cast<std::size_t>(all_keys[2 * k]);
    const Real* q = &all_vals[9 * k];
    for (int d = 0; d < 3; ++d) {
      out[t].displacement[d] += q[d];
      out[t].velocity[d] += q[3 + d];
      out[t].acceleration[d] += q[6 + d];
    }
    ++count[t];
  }
  for (std::size_t t = 0; t < set; ++t) {
    const Real w = 1.0 / static_cast<Real>(count[t]);
    for (int d = 0; d < 3; ++d)
      out[t].displacement[d] *= w, out[t].velocity[d] *= w, out[t].acceleration[d] *= w;
  }
  return out;
}

std::vector<io::GaugeSample> DistributedSolver::gaugeSamples() const {
  // Each gauge's element owner samples it and, once the gauge follows a particle, that
  // particle's owner samples the particle; both send (gauge, kind, 13 values) to rank 0, where
  // the particle's values replace the element's, as on one rank.
  constexpr int kValues = 13;
  if (global_.gauges.empty()) return {};
  const State& st = solver_->state();
  std::vector<Real> mine;
  auto add = [&](std::size_t k, Real kind, const io::GaugeSample& q) {
    mine.insert(mine.end(), {Real(k), kind, Real(q.status), q.x[0], q.x[1], q.x[2]});
    mine.insert(mine.end(), q.stress, q.stress + 6);
    mine.insert(mine.end(), {q.plastic_strain, q.density, q.energy});
  };
  for (std::size_t k = 0; k < global_.gauges.size(); ++k)
    if (gauge_element_[k] >= 0)
      add(k, 0.0, io::gaugeSample(global_.gauges[k], gauge_element_[k], st));
  if (std::find(gauge_converts_.begin(), gauge_converts_.end(), 1) != gauge_converts_.end()) {
    const ParticleState& P = st.particles;
    const auto id = hostRead(P.globalId());
    const auto x = hostRead(P.position()), sigma = hostRead(P.stress());
    const auto eps = hostRead(P.plasticStrain()), rho = hostRead(P.density());
    const auto e = hostRead(P.energy());
    for (std::size_t k = 0; k < global_.gauges.size(); ++k) {
      if (gauge_particle_[k] < 0) continue;
      for (Index i = 0; i < P.ownedCount(); ++i) {
        if (id[i] != gauge_particle_[k]) continue;
        io::GaugeSample q;
        for (int a = 0; a < 3; ++a) q.x[a] = x[3 * i + a];
        for (int c = 0; c < 6; ++c) q.stress[c] = sigma[6 * i + c];
        q.plastic_strain = eps[i], q.density = rho[i], q.energy = e[i];
        add(k, 1.0, q);
      }
    }
  }
  const std::vector<Real> all = comm_.gatherToRoot(mine);
  std::vector<io::GaugeSample> out;
  if (!comm_.root()) return out;
  out.resize(global_.gauges.size());
  constexpr std::size_t kRow = kValues + 2;
  for (int pass = 0; pass < 2; ++pass)  // the elements' samples, then the particles' over them
    for (std::size_t at = 0; at < all.size(); at += kRow) {
      if (static_cast<int>(all[at + 1]) != pass) continue;
      const auto k = static_cast<std::size_t>(all[at]);
      io::GaugeSample& q = out[k];
      const Real* v = &all[at + 2];
      if (pass == 0) {
        q.element = global_.gauges[k].element;
        q.status = static_cast<std::uint8_t>(v[0]);
      } else {
        q.particle = gauge_particle_[k];
      }
      for (int a = 0; a < 3; ++a) q.x[a] = v[1 + a];
      for (int c = 0; c < 6; ++c) q.stress[c] = v[4 + c];
      q.plastic_strain = v[10], q.density = v[11], q.energy = v[12];
    }
  return out;
}

}  // namespace ejecta::parallel
