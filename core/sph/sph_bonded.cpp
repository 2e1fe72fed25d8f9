/// \file
/// SphSystem<Exec>, the bonded particles' side (kernels/sph/bonded.hpp, D-38): their element
/// and node indexes, riding on the parents, which parents are awake, the list upkeep's test
/// for them, and their reactions and heating back to the mesh.
#include <algorithm>
#include <limits>
#include <vector>

#include "backends/parallel.hpp"
#include "core/sph/sph_system.hpp"
#include "kernels/sph/bonded.hpp"

namespace ejecta::sph {

template <class Exec>
void SphSystem<Exec>::indexBonded(const State& st) {
  const ParticleState& P = st.particles;
  const HexState& H = st.hexes;
  bonded_count_ = P.countWithStatus(kParticleBonded);
  dead_count_ = P.countWithStatus(kParticleDead);
  free_count_ = P.size() - bonded_count_;
  if (bonded_count_ == 0 && coupling_force_.size() == 0) return;
  // Element -> particle, in particle order (the node CSR of the reactions is built per list
  // build, over the bonded particles with a free neighbour: indexPasses).
  const Index nn = st.nodes.size(), ne = H.size();
  node_bond_offset_.resize(nn + 1);
  const auto status = hostRead(P.status());
  const auto parent = hostRead(P.parent());
  std::vector<Index> offset(static_cast<std::size_t>(ne) + 1, 0);
  for (Index i = 0; i < P.size(); ++i)
    if (status[i] == kParticleBonded) ++offset[parent[i] + 1];
  for (Index e = 0; e < ne; ++e) offset[e + 1] += offset[e];
  std::vector<Index> bond(static_cast<std::size_t>(offset[ne]));
  std::vector<Index> efill(offset.begin(), offset.begin() + ne);
  for (Index i = 0; i < P.size(); ++i)
    if (status[i] == kParticleBonded) bond[efill[parent[i]]++] = i;
  assignFromHost<Index>(elem_bond_offset_, offset);
  assignFromHost<Index>(elem_bond_, bond);
  coupling_force_.resize(3 * nn);
  parent_power_.resize(ne);
  parent_power_.fill(0.0);
  std::vector<Index> elems, nodes;
  const auto conn = hostRead(H.connectivity());
  for (Index e = 0; e < ne; ++e)
    if (offset[e + 1] > offset[e]) {
      elems.push_back(e);
      for (int I = 0; I < 8; ++I) nodes.push_back(conn[8 * e + I]);
    }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  assignFromHost<Index>(bond_elems_, elems);
  assignFromHost<Index>(bond_nodes_, nodes);
  awake_.resize(ne);
}

template <class Exec>
void SphSystem<Exec>::ride(State& st, bool all) {
  if (bonded_count_ == 0 || (!all && free_count_ == 0)) return;
  ParticleState& P = st.particles;
  const HexState& H = st.hexes;
  BondedRide r;
  r.elems = bond_elems_.cview();
  r.awake = awake_.cview();
  r.all = all ? 1 : 0;
  r.offset = elem_bond_offset_.cview();
  r.particle = elem_bond_.cview();
  r.part = P.part().cview();
  r.xi = P.naturalCoordinates().cview();
  r.mass = P.mass().cview();
  r.h0 = P.initialSmoothingLength().cview();
  r.x = P.position().view();
  r.v = P.velocity().view();
  r.density = P.density().view();
  r.volume = P.volume().view();
  r.energy = P.energy().view();
  r.stress = P.stress().view();
  r.plastic_strain = P.plasticStrain().view();
  r.sound_speed = P.soundSpeed().view();
  r.h = P.smoothingLength().view();
  r.conn = H.connectivity().cview();
  r.node_x = st.nodes.position().cview();
  r.node_v = st.nodes.velocity().cview();
  r.e_density = H.density().cview();
  r.e_energy = H.energy().cview();
  r.e_stress = H.stress().cview();
  r.e_plastic = H.plasticStrain().cview();
  r.e_sound = H.soundSpeed().cview();
  r.e_volume = H.volume().cview();
  r.e_volume0 = H.initialVolume().cview();
  r.bounds = bond_bounds_.cview();
  parallel_for<Exec>("ejecta::sph::bonded_ride", Range{0, bond_elems_.size()}, r);
}

template <class Exec>
void SphSystem<Exec>::markAwake(State& st, bool record_build) {
  if (bonded_count_ == 0) return;
  const ParticleState& P = st.particles;
  const auto count = neighbors_.counts();
  const auto elems = bond_elems_.cview();
  const auto offset = elem_bond_offset_.cview();
  const auto bond = elem_bond_.cview();
  const auto awake = awake_.view();
  awake_.fill(0);
  parallel_for<Exec>("ejecta::sph::bonded_awake", Range{0, elems.size()}, [=](Index k) {
    const Index e = elems[k];
    for (Index q = offset[e]; q < offset[e + 1]; ++q)
      if (count[bond[q]] > 0) awake[e] = 1;
  });
  // (the pair passes' list: indexPasses, after every build)
  if (!record_build) return;  // (a restart reads them from the file)
  const auto xn = st.nodes.position().cview();
  const auto nodes = bond_nodes_.cview();
  bond_node_x_build_.resize(3 * bond_nodes_.size());
  const auto x_build = bond_node_x_build_.view();
  parallel_for<Exec>("ejecta::sph::bonded_node_build", Range{0, nodes.size()}, [=](Index k) {
    for (int a = 0; a < 3; ++a) x_build[3 * k + a] = xn[3 * nodes[k] + a];
  });
  // h = h0 (V / V0)^(1/3) within [hmin, hmax] h0: the volume at which it would have grown by a
  // quarter skin since this build (never, at hmax).
  volume_limit_.resize(bond_elems_.size());
  const auto limit = volume_limit_.view();
  const auto h0 = P.initialSmoothingLength().cview(), h = P.smoothingLength().cview();
  const auto part = P.part().cview();
  const auto bounds = bond_bounds_.cview();
  const auto v0 = st.hexes.initialVolume().cview();
  const Real skin = skin_;
  parallel_for<Exec>("ejecta::sph::bonded_volume_limit", Range{0, elems.size()}, [=](Index k) {
    const Index e = elems[k];
    const Index i = bond[offset[e]];
    const Real r = (h[i] + 0.25 * skin) / h0[i];
    const Real hmax = bounds[kBondStride * part[i] + 1];
    limit[k] = r >= hmax ? std::numeric_limits<Real>::max() : v0[e] * r * r * r;
  });
}

template <class Exec>
bool SphSystem<Exec>::bondedStale(const State& st, Real free_motion) const {
  if (bonded_count_ == 0) return false;
  const auto vol = st.hexes.volume().cview();
  const auto elems = bond_elems_.cview();
  const auto limit = volume_limit_.cview();
  Index grown = 0;
  parallel_reduce<Exec>(
      "ejecta::sph::bonded_growth", Range{0, bond_elems_.size()},
      [=](Index k, Index& n) { n += vol[elems[k]] > limit[k] ? 1 : 0; }, Sum<Index>(grown));
  if (grown > 0) return true;
  Real moved = 0.0;
  parallel_reduce<Exec>(
      "ejecta::sph::bonded_motion", Range{0, bond_nodes_.size()},
      BondedMotion{bond_nodes_.cview(), st.nodes.position().cview(), bond_node_x_build_.cview()},
      Max<Real>(moved));
  // A free-bonded pair closed by at most free_motion + moved + skin / 4 (h growth).
  return free_motion + moved + 0.25 * skin_ >= skin_;
}

template <class Exec>
void SphSystem<Exec>::bondedReactions(const State& st) {
  if (bonded_count_ == 0) return;
  const ParticleState& P = st.particles;
  parallel_for<Exec>(
      "ejecta::sph::bonded_reaction", st.nodes.all(),
      BondedReaction{node_bond_offset_.cview(), node_bond_.cview(), P.naturalCoordinates().cview(),
                     P.mass().cview(), P.acceleration().cview(), coupling_force_.view()});
  parallel_for<Exec>(
      "ejecta::sph::bonded_heating", Range{0, bond_elems_.size()},
      BondedHeating{bond_elems_.cview(), awake_.cview(), elem_bond_offset_.cview(),
                    elem_bond_.cview(), P.mass().cview(), P.density().cview(), P.stress().cview(),
                    P.velocityGradient().cview(), P.heating().cview(), parent_power_.view()});
}

template <class Exec>
void SphSystem<Exec>::heatParents(State& st, Real dt_avg) const {
  if (bonded_count_ == 0) return;
  const auto power = parent_power_.cview();
  const auto mass = st.hexes.mass().cview();
  auto energy = st.hexes.energy().view();
  parallel_for<Exec>("ejecta::sph::heat_parents", Range{0, st.hexes.size()}, [=](Index e) {
    if (power[e] != 0.0 && mass[e] > 0.0) energy[e] += dt_avg * power[e] / mass[e];
  });
}

#define EJECTA_SPH_BONDED_INSTANTIATE(Exec)                             \
  template void SphSystem<Exec>::indexBonded(const State&);             \
  template void SphSystem<Exec>::ride(State&, bool);                    \
  template void SphSystem<Exec>::markAwake(State&, bool);               \
  template bool SphSystem<Exec>::bondedStale(const State&, Real) const; \
  template void SphSystem<Exec>::bondedReactions(const State&);         \
  template void SphSystem<Exec>::heatParents(State&, Real) const;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_SPH_BONDED_INSTANTIATE)

}  // namespace ejecta::sph
