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
  elem_bond_offset_.resize(ne + 1);
  elem_bond_offset_.fill(0);
  for (Index i = 0; i < P.size(); ++i)
    if (P.status()[i] == kParticleBonded) ++elem_bond_offset_[P.parent()[i] + 1];
  for (Index e = 0; e < ne; ++e) elem_bond_offset_[e + 1] += elem_bond_offset_[e];
  elem_bond_.resize(elem_bond_offset_[ne]);
  std::vector<Index> efill(elem_bond_offset_.data(), elem_bond_offset_.data() + ne);
  for (Index i = 0; i < P.size(); ++i)
    if (P.status()[i] == kParticleBonded) elem_bond_[efill[P.parent()[i]]++] = i;
  coupling_force_.resize(3 * nn);
  parent_power_.resize(ne);
  parent_power_.fill(0.0);
  std::vector<Index> elems, nodes;
  for (Index e = 0; e < ne; ++e)
    if (elem_bond_offset_[e + 1] > elem_bond_offset_[e]) {
      elems.push_back(e);
      for (int I = 0; I < 8; ++I) nodes.push_back(H.connectivity()[8 * e + I]);
    }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  bond_elems_.resize(static_cast<Index>(elems.size()));
  std::copy(elems.begin(), elems.end(), bond_elems_.begin());
  bond_nodes_.resize(static_cast<Index>(nodes.size()));
  std::copy(nodes.begin(), nodes.end(), bond_nodes_.begin());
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
  const HexState& H = st.hexes;
  const auto count = neighbors_.counts();
  awake_.fill(0);
  for (Index k = 0; k < bond_elems_.size(); ++k) {
    const Index e = bond_elems_[k];
    for (Index q = elem_bond_offset_[e]; q < elem_bond_offset_[e + 1]; ++q)
      if (count[elem_bond_[q]] > 0) awake_[e] = 1;
  }
  // (the pair passes' list: indexPasses, after every build)
  if (!record_build) return;  // (a restart reads them from the file)
  const auto& xn = st.nodes.position();
  bond_node_x_build_.resize(3 * bond_nodes_.size());
  for (Index k = 0; k < bond_nodes_.size(); ++k)
    for (int a = 0; a < 3; ++a) bond_node_x_build_[3 * k + a] = xn[3 * bond_nodes_[k] + a];
  // h = h0 (V / V0)^(1/3) within [hmin, hmax] h0: the volume at which it would have grown by a
  // quarter skin since this build (never, at hmax).
  volume_limit_.resize(bond_elems_.size());
  for (Index k = 0; k < bond_elems_.size(); ++k) {
    const Index e = bond_elems_[k];
    const Index i = elem_bond_[elem_bond_offset_[e]];
    const Real h0 = P.initialSmoothingLength()[i];
    const Real r = (P.smoothingLength()[i] + 0.25 * skin_) / h0;
    const Real hmax = bond_bounds_[kBondStride * P.part()[i] + 1];
    volume_limit_[k] =
        r >= hmax ? std::numeric_limits<Real>::max() : H.initialVolume()[e] * r * r * r;
  }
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
