/// \file
/// Energies, part sums and the state hash: blocked reductions, the same sums for any thread
/// count (backends/parallel.hpp).
#include "core/diagnostics/energies.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "backends/parallel.hpp"
#include "core/scene/scene_builder.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::diagnostics {

namespace {

/// sum of m |v|^2 / 2 over a range of point masses (nodes or particles).
template <class Exec>
Real kineticEnergy(const char* label, Range r, View<const Real> m, View<const Real> v) {
  Real ke = 0.0;
  parallel_reduce<Exec>(
      label, r,
      [=](Index i, Real& s) {
        s += 0.5 * m[i] *
             (v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]);
      },
      Sum<Real>(ke));
  return ke;
}

/// sum of m e over a range (elements or particles).
template <class Exec>
Real internalEnergy(const char* label, Range r, View<const Real> m, View<const Real> e) {
  Real ie = 0.0;
  parallel_reduce<Exec>(
      label, r, [=](Index i, Real& s) { s += m[i] * e[i]; }, Sum<Real>(ie));
  return ie;
}

}  // namespace

template <class Exec>
Energies computeEnergies(const State& s, const EnergySources& src) {
  Energies en;
  const NodeState& N = s.nodes;
  const HexState& H = s.hexes;
  const ParticleState& P = s.particles;
  en.kinetic = kineticEnergy<Exec>("ejecta::diagnostics::kinetic_energy", N.owned(),
                                   N.mass().cview(), N.velocity().cview());
  en.internal = internalEnergy<Exec>("ejecta::diagnostics::internal_energy", H.owned(),
                                     H.mass().cview(), H.energy().cview());
  if (src.group_hourglass)
    for (std::size_t g = 0; g < src.group_hourglass->size(); ++g) {
      if (!H.ownedGroup(g)) continue;  // a rank's ghosts: their owner counts them
      en.hourglass += (*src.group_hourglass)[g];
      en.viscous += (*src.group_viscous)[g];
    }
  if (P.size() > 0) {
    // Bonded particles are their parents' elements seen by SPH: counted there.
    const auto pm = P.mass().cview(), pv = P.velocity().cview(), pe = P.energy().cview();
    const auto status = P.status().cview();
    Real ke = 0.0, ie = 0.0;
    parallel_reduce<Exec>(
        "ejecta::diagnostics::particle_kinetic_energy", P.owned(),
        [=](Index i, Real& sum) {
          const Real m = status[i] == kParticleBonded ? 0.0 : pm[i];
          sum += 0.5 * m *
                 (pv[3 * i] * pv[3 * i] + pv[3 * i + 1] * pv[3 * i + 1] +
                  pv[3 * i + 2] * pv[3 * i + 2]);
        },
        Sum<Real>(ke));
    parallel_reduce<Exec>(
        "ejecta::diagnostics::particle_internal_energy", P.owned(),
        [=](Index i, Real& sum) { sum += (status[i] == kParticleBonded ? 0.0 : pm[i]) * pe[i]; },
        Sum<Real>(ie));
    en.kinetic += ke;
    en.internal += ie;
  }
  en.kinetic += src.target_kinetic;
  en.contact = src.contact;
  en.external_work = s.budget.external_work;
  en.conversion = s.budget.conversion;
  en.total = en.kinetic + en.internal + en.hourglass + en.viscous + en.contact + en.conversion;
  const Real reference = s.budget.initial_total + s.budget.external_work;
  en.ratio = reference != 0.0 ? en.total / reference : 1.0;
  return en;
}

template <class Exec>
std::vector<PartSums> computePartSums(const State& s, const EnergySources& src, Index parts) {
  std::vector<PartSums> out(static_cast<std::size_t>(parts));
  const HexState& H = s.hexes;
  const auto conn = H.connectivity().cview();
  const auto vel = s.nodes.velocity().cview();
  const auto me = H.mass().cview();
  const auto e = H.energy().cview();
  const auto hstatus = H.status().cview();
  for (std::size_t g = 0; g < H.groups().size(); ++g) {
    if (!H.ownedGroup(g)) continue;
    const HexGroup& grp = H.groups()[g];
    PartSums ps;
    parallel_reduce<Exec>(
        "ejecta::diagnostics::part_sums", grp.range,
        [=](Index i, PartSums& acc) {
          const Real share = me[i] / 8.0;
          Real ke = 0.0;
          for (int k = 0; k < 8; ++k) {
            const Index n = conn[8 * i + k];
            const Real vx = vel[3 * n], vy = vel[3 * n + 1], vz = vel[3 * n + 2];
            ke += 0.5 * share * (vx * vx + vy * vy + vz * vz);
            acc.momentum[0] += share * vx;
            acc.momentum[1] += share * vy;
            acc.momentum[2] += share * vz;
          }
          acc.kinetic += ke;
          acc.internal += me[i] * e[i];
          acc.mass += me[i];
          if (hstatus[i] == fem::kEroded) {
            acc.eroded_kinetic += ke;
            acc.eroded_internal += me[i] * e[i];
          }
        },
        Sum<PartSums>(ps));
    // The group's work terms after the reduction, which writes its whole result.
    if (src.group_hourglass) {
      ps.hourglass = (*src.group_hourglass)[g];
      ps.viscous = (*src.group_viscous)[g];
    }
    out[static_cast<std::size_t>(grp.part)] += ps;
  }
  const ParticleState& P = s.particles;
  const auto pm = P.mass().cview();
  const auto pv = P.velocity().cview();
  const auto pe = P.energy().cview();
  const auto status = P.status().cview();
  for (std::size_t g = 0; g < P.groups().size(); ++g) {
    if (!P.ownedGroup(g)) continue;  // a rank's ghosts: their owner counts them
    const ParticleGroup& grp = P.groups()[g];
    PartSums ps;
    parallel_reduce<Exec>(
        "ejecta::diagnostics::particle_part_sums", grp.range,
        [=](Index i, PartSums& acc) {
          if (status[i] == kParticleBonded) return;  // counted in its parent element
          const Real vx = pv[3 * i], vy = pv[3 * i + 1], vz = pv[3 * i + 2];
          acc.kinetic += 0.5 * pm[i] * (vx * vx + vy * vy + vz * vz);
          acc.momentum[0] += pm[i] * vx;
          acc.momentum[1] += pm[i] * vy;
          acc.momentum[2] += pm[i] * vz;
          acc.internal += pm[i] * pe[i];
          acc.mass += pm[i];
        },
        Sum<PartSums>(ps));
    out[static_cast<std::size_t>(grp.part)] += ps;
  }
  for (const auto& [from, to] :
       {std::pair{src.part_conversion, &PartSums::conversion},
        std::pair{src.part_converted_kinetic, &PartSums::converted_kinetic},
        std::pair{src.part_converted_internal, &PartSums::converted_internal}})
    if (from)
      for (std::size_t p = 0; p < out.size() && p < from->size(); ++p) out[p].*to = (*from)[p];
  return out;
}

std::string hashReals(std::initializer_list<std::pair<const Real*, std::size_t>> arrays) {
  std::uint64_t h = scene::fnv1a(nullptr, 0);
  for (const auto& [data, n] : arrays) h = scene::fnv1a(data, n * sizeof(Real), h);
  return scene::hex64(h);
}

std::string stateHashOf(std::span<const Real> x, std::span<const Real> v,
                        std::span<const Real> stress, std::span<const GlobalId> pid, const Real* px,
                        const Real* pv, const Real* ps) {
  auto at = [](const auto& m) { return std::pair<const Real*, std::size_t>{m.data(), m.size()}; };
  if (pid.empty()) return hashReals({at(x), at(v), at(stress)});
  std::vector<std::size_t> order(pid.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return pid[a] < pid[b]; });
  std::vector<Real> qx, qv, qs;
  for (const std::size_t k : order) {
    qx.insert(qx.end(), px + 3 * k, px + 3 * k + 3);
    qv.insert(qv.end(), pv + 3 * k, pv + 3 * k + 3);
    qs.insert(qs.end(), ps + 6 * k, ps + 6 * k + 6);
  }
  return hashReals({at(x), at(v), at(stress), at(qx), at(qv), at(qs)});
}

std::string stateHash(const State& s) {
  const ParticleState& P = s.particles;
  const auto x = hostRead(s.nodes.position()), v = hostRead(s.nodes.velocity());
  const auto stress = hostRead(s.hexes.stress());
  const auto pid = hostRead(P.globalId());
  return stateHashOf({x.data(), static_cast<std::size_t>(x.size())},
                     {v.data(), static_cast<std::size_t>(v.size())},
                     {stress.data(), static_cast<std::size_t>(stress.size())},
                     {pid.data(), static_cast<std::size_t>(P.ownedCount())},
                     hostRead(P.position()).data(), hostRead(P.velocity()).data(),
                     hostRead(P.stress()).data());
}

namespace {

/// First entity of n whose 3-vector in a is not finite (-1: none).
Index firstNonFinite(const Array<Real>& array, Index n) {
  const auto a = hostRead(array);
  for (Index i = 0; i < n; ++i)
    if (!std::isfinite(a[3 * i] + a[3 * i + 1] + a[3 * i + 2])) return i;
  return -1;
}

}  // namespace

std::string nonFinite(const State& s, const Energies& e, const std::vector<scene::Part>& parts) {
  const NodeState& N = s.nodes;
  const ParticleState& P = s.particles;
  for (const auto& [what, a] : {std::pair{"position", &N.position()}, {"velocity", &N.velocity()}})
    if (const Index n = firstNonFinite(*a, N.size()); n >= 0)
      return "node " + std::to_string(hostRead(N.globalId())[n]) + " has a non-finite " + what;
  for (const auto& [what, a] : {std::pair{"position", &P.position()}, {"velocity", &P.velocity()}})
    if (const Index i = firstNonFinite(*a, P.size()); i >= 0)
      return "particle " + std::to_string(hostRead(P.globalId())[i]) + " of part '" +
             parts[static_cast<std::size_t>(hostRead(P.part())[i])].name + "' has a non-finite " +
             what;
  const std::pair<const char*, Real> terms[] = {
      {"kinetic", e.kinetic},        {"internal", e.internal}, {"hourglass", e.hourglass},
      {"bulk-viscosity", e.viscous}, {"contact", e.contact},   {"external work", e.external_work}};
  for (const auto& [what, v] : terms)
    if (!std::isfinite(v)) return std::string("the ") + what + " energy is " + std::to_string(v);
  return "";
}

namespace {

Index countStatus(const HexState& h, std::uint8_t st) {
  const auto status = hostRead(h.status());  // owned elements: a ghost's owner counts it
  return static_cast<Index>(std::count(status.begin(), status.begin() + h.ownedCount(), st));
}

}  // namespace

Index erodedCount(const HexState& h) {
  return countStatus(h, fem::kEroded);
}

Index convertedCount(const HexState& h) {
  return countStatus(h, fem::kConverted);
}

#define EJECTA_DIAGNOSTICS_INSTANTIATE(Exec)                                   \
  template Energies computeEnergies<Exec>(const State&, const EnergySources&); \
  template std::vector<PartSums> computePartSums<Exec>(const State&, const EnergySources&, Index);
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_DIAGNOSTICS_INSTANTIATE)

}  // namespace ejecta::diagnostics
