/// \file
/// SphSystem<Exec>, the bonded particles' side (kernels/sph/bonded.hpp, D-38; on ranks D-72):
/// their element and node indexes, the pair passes' list, riding on the parents, which parents
/// are awake, the list upkeep's test for them, and their reactions and heating back to the
/// mesh (with other ranks' rows on a rank's ghost elements).
#include <algorithm>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>

#include "backends/parallel.hpp"
#include "core/sph/sph_system.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/sph/bonded.hpp"

namespace ejecta::sph {

template <class Exec>
void SphSystem<Exec>::indexBonded(const State& st) {
  const ParticleState& P = st.particles;
  const HexState& H = st.hexes;
  // (a rank's own bonded particles: its ghosts' parents are other ranks')
  const Index np = P.ownedCount();
  const auto status = hostRead(P.status());
  bonded_count_ = dead_count_ = 0;
  for (Index i = 0; i < np; ++i) {
    bonded_count_ += status[i] == kParticleBonded ? 1 : 0;
    dead_count_ += status[i] == kParticleDead ? 1 : 0;
  }
  for (Index i = np; i < P.size(); ++i) dead_count_ += status[i] == kParticleDead ? 1 : 0;
  free_count_ = P.size() - bonded_count_;
  const bool ranks = links_ && has_bonding_;  // reactions may come from other ranks' particles
  if (bonded_count_ == 0 && coupling_force_.size() == 0 && !ranks) return;
  // Element -> particle, each element's in global id order (the heating sums in it).
  const Index nn = st.nodes.size(), ne = H.size();
  const auto parent = hostRead(P.parent());
  const auto gid = hostRead(P.globalId());
  const auto hex_id = hostRead(H.globalId());
  // Counted into their parents, in index order, then each element's few sorted by id (O(n):
  // no sort of all the bonded particles at every birth).
  std::vector<Index> parent_of(static_cast<std::size_t>(np), -1);
  std::vector<Index> offset(static_cast<std::size_t>(ne) + 1, 0);
  for (Index i = 0; i < np; ++i)
    if (status[i] == kParticleBonded) {
      parent_of[i] = H.localIndex(hex_id, parent[i]);
      ++offset[parent_of[i] + 1];
    }
  for (Index e = 0; e < ne; ++e) offset[e + 1] += offset[e];
  std::vector<Index> bond(static_cast<std::size_t>(offset[ne]));
  std::vector<Index> efill(offset.begin(), offset.begin() + ne);
  for (Index i = 0; i < np; ++i)
    if (parent_of[i] >= 0) bond[efill[parent_of[i]]++] = i;
  for (Index e = 0; e < ne; ++e)
    std::sort(bond.begin() + offset[e], bond.begin() + offset[e + 1],
              [&](Index a, Index b) { return gid[a] < gid[b]; });
  assignFromHost<Index>(elem_bond_offset_, offset);
  assignFromHost<Index>(elem_bond_, bond);
  coupling_force_.resize(3 * nn);
  coupling_force_.fill(0.0);  // (the next force pass sums it anew; none left: none)
  parent_power_.resize(ne);
  parent_power_.fill(0.0);
  // The parents and their nodes, each once in increasing index.
  std::vector<Index> elems, nodes;
  std::vector<std::uint8_t> on_node(static_cast<std::size_t>(nn), 0);
  const auto conn = hostRead(H.connectivity());
  for (Index e = 0; e < ne; ++e)
    if (offset[e + 1] > offset[e]) {
      elems.push_back(e);
      for (int I = 0; I < 8; ++I) on_node[conn[8 * e + I]] = 1;
    }
  for (Index a = 0; a < nn; ++a)
    if (on_node[a]) nodes.push_back(a);
  assignFromHost<Index>(bond_elems_, elems);
  assignFromHost<Index>(bond_nodes_, nodes);
  awake_.resize(ne);
}

template <class Exec>
void SphSystem<Exec>::indexPasses(State& st) {
  pass_cut_.clear();  // (the next pair pass cuts the new lists)
  // The SPH pair passes run over the free particles and the bonded ones with a free
  // neighbour, in index order (dead ones in neither); the reactions gather from those bonded
  // ones alone (the others have no SPH force: their acceleration and heating are zeroed here,
  // once per build).
  const bool ranks = links_ && has_bonding_;  // (collective: other ranks' rows may come)
  if (bonded_count_ == 0 && dead_count_ == 0 && !ranks) return;  // every particle, in order
  ParticleState& P = st.particles;
  const auto count = hostRead(neighbors_.countArray());
  const auto status = hostRead(P.status());
  const auto gid = hostRead(P.globalId());
  std::vector<Index> ids;
  ids.reserve(static_cast<std::size_t>(free_count_));
  {
    auto a = hostEdit(P.acceleration());
    auto grad = hostEdit(P.velocityGradient());
    auto heating = hostEdit(P.heating());
    for (Index i = 0; i < P.ownedCount(); ++i) {  // (a rank's ghosts are in no pair pass)
      if (status[i] == kParticleDead) continue;   // out of the sums
      if (status[i] != kParticleBonded || count[i] > 0) {
        ids.push_back(i);
        continue;
      }
      for (int k = 0; k < 3; ++k) a[3 * i + k] = 0.0;
      for (int c = 0; c < 9; ++c) grad[9 * i + c] = 0.0;
      heating[i] = 0.0;
    }
  }
  pass_ids_.resize(static_cast<Index>(ids.size()));
  std::copy(ids.begin(), ids.end(), hostEdit(pass_ids_).begin());
  // The reactions' sources: (global id, element, entry) of the owned bonded particles with a
  // free neighbour (entry = particle index) and of the other ranks' on this rank's ghost
  // elements (entry = P.size() + row), in global id order: the order every node sums in.
  struct Source {
    GlobalId id;
    Index elem, entry;
  };
  std::vector<Source> src;
  {
    const auto offset = hostRead(elem_bond_offset_);
    const auto bond = hostRead(elem_bond_);
    for (const Index e : hostRead(bond_elems_))
      for (Index q = offset[e]; q < offset[e + 1]; ++q)
        if (count[bond[q]] > 0) src.push_back({gid[bond[q]], e, bond[q]});
  }
  if (ranks) indexRemoteRows(st);
  {
    const auto wanted = hostRead(wanted_elems_);
    const auto row_elem = hostRead(remote_elem_);
    for (Index r = 0; r < row_elem.size(); ++r)
      src.push_back({remote_gid_[static_cast<std::size_t>(r)], wanted[row_elem[r]], P.size() + r});
  }
  std::sort(src.begin(), src.end(), [](const Source& x, const Source& y) { return x.id < y.id; });
  const Index nn = bonded_count_ > 0 || ranks ? st.nodes.size() : 0;
  const auto conn = hostRead(st.hexes.connectivity());
  std::vector<Index> offset(static_cast<std::size_t>(nn) + 1, 0);
  for (const Source& x : src)
    for (int I = 0; I < 8; ++I) ++offset[conn[8 * x.elem + I] + 1];
  for (Index n = 0; n < nn; ++n) offset[n + 1] += offset[n];
  std::vector<Index> entry(static_cast<std::size_t>(offset[nn]));
  std::vector<Index> nfill(offset.begin(), offset.begin() + nn);
  for (const Source& x : src)
    for (int I = 0; I < 8; ++I) entry[nfill[conn[8 * x.elem + I]]++] = 8 * x.entry + I;
  assignFromHost<Index>(node_bond_offset_, offset);
  assignFromHost<Index>(node_bond_, entry);
}

template <class Exec>
std::vector<std::vector<Real>> SphSystem<Exec>::ownedRowRecords(
    const State& st, const std::function<void(Index, std::vector<Real>&)>& head,
    const std::function<void(Index, std::vector<Real>&)>& row) {
  // Per owned element another rank wants: head(element), then row(particle) for each of its
  // bonded particles with a free neighbour, in id order (the element CSR's).
  const auto count = hostRead(neighbors_.countArray());
  const auto hex_id = hostRead(st.hexes.globalId());
  const auto offset = hostRead(elem_bond_offset_);
  const auto bond = hostRead(elem_bond_);
  return links_->elementRecords([&](GlobalId g, std::vector<Real>& out) {
    const Index e = st.hexes.localIndex(hex_id, g);
    if (head) head(e, out);
    for (Index q = offset[e]; q < offset[e + 1]; ++q)
      if (count[bond[q]] > 0) row(bond[q], out);
  });
}

template <class Exec>
void SphSystem<Exec>::indexRemoteRows(State& st) {
  // Each owned element another rank holds as a ghost sends, per bonded particle with a free
  // neighbour (in id order): id, natural coordinates, mass. The same particles' accelerations
  // follow each cycle (bondedReactions), with the element's heating power.
  const ParticleState& P = st.particles;
  const auto gid = hostRead(P.globalId());
  const auto xi = hostRead(P.naturalCoordinates());
  const auto mass = hostRead(P.mass());
  const std::vector<std::vector<Real>> rec =
      ownedRowRecords(st, nullptr, [&](Index i, std::vector<Real>& out) {
        out.insert(out.end(),
                   {static_cast<Real>(gid[i]), xi[3 * i], xi[3 * i + 1], xi[3 * i + 2], mass[i]});
      });
  remote_gid_.clear();
  std::vector<Index> elem;
  std::vector<Real> r_xi, r_mass;
  for (std::size_t k = 0; k < rec.size(); ++k)
    for (std::size_t at = 0; at + 5 <= rec[k].size(); at += 5) {
      remote_gid_.push_back(static_cast<GlobalId>(rec[k][at]));
      elem.push_back(static_cast<Index>(k));
      r_xi.insert(r_xi.end(), rec[k].begin() + static_cast<std::ptrdiff_t>(at + 1),
                  rec[k].begin() + static_cast<std::ptrdiff_t>(at + 4));
      r_mass.push_back(rec[k][at + 4]);
    }
  assignFromHost<Index>(remote_elem_, elem);
  assignFromHost<Real>(remote_xi_, r_xi);
  assignFromHost<Real>(remote_mass_, r_mass);
  remote_a_.resize(3 * static_cast<Index>(r_mass.size()));
  remote_a_.fill(0.0);
}

template <class Exec>
void SphSystem<Exec>::spreadBuild() {
  elem_volume_limit_.resize(n_elements_);
  elem_volume_limit_.fill(0.0);
  auto lim = hostEdit(elem_volume_limit_);
  const auto elems = hostRead(bond_elems_);
  const auto v = hostRead(volume_limit_);
  for (Index k = 0; k < elems.size() && k < v.size(); ++k) lim[elems[k]] = v[k];
}

template <class Exec>
void SphSystem<Exec>::gatherBuild() {
  if (!restored_build_) return;
  const auto lim = hostRead(elem_volume_limit_);
  const auto elems = hostRead(bond_elems_);
  std::vector<Real> v;
  for (const Index e : elems) v.push_back(lim.size() > 0 ? lim[e] : 0.0);
  assignFromHost<Real>(volume_limit_, v);
  elem_volume_limit_ = Array<Real>("ejecta::sph::archive_volume_limit");
  restored_build_ = false;
}

template <class Exec>
void SphSystem<Exec>::ride(State& st, bool all) {
  rideOwned(st, all);
  // (collective: the ghost copies of other ranks' bonded particles take their owners' ride)
  if (links_ && has_bonding_) links_->refresh(st.particles, ParticleLinks::Fields::Ride);
}

template <class Exec>
void SphSystem<Exec>::rideOwned(State& st, bool all) {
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
  // Cut into one run per thread by the work: with `all` = 0 only the awake elements do any,
  // and they lie together (next to the free particles). That cut holds until markAwake; the
  // rare ride of all is cut for itself.
  auto cutFor = [&](bool every) {
    const auto elems = hostRead(bond_elems_);
    const auto awake = hostRead(awake_);
    const auto offset = hostRead(elem_bond_offset_);
    return weightedCuts(bond_elems_.size(), static_cast<Index>(Exec::concurrency()), [&](Index k) {
      const Index e = elems[k];
      return 1 + ((every || awake[e]) ? 4 * (offset[e + 1] - offset[e]) : 0);
    });
  };
  if (all) {
    parallel_for_cut<Exec>("ejecta::sph::bonded_ride", cutFor(true), r);
    return;
  }
  if (ride_cut_.empty() || ride_cut_.back() != bond_elems_.size()) ride_cut_ = cutFor(false);
  parallel_for_cut<Exec>("ejecta::sph::bonded_ride", ride_cut_, r);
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
  ride_cut_.clear();  // (the next ride cuts the new awake elements)
  parallel_for<Exec>("ejecta::sph::bonded_awake", Range{0, elems.size()}, [=](Index k) {
    const Index e = elems[k];
    for (Index q = offset[e]; q < offset[e + 1]; ++q)
      if (count[bond[q]] > 0) awake[e] = 1;
  });
  // (the pair passes' list: indexPasses, after every build)
  if (!record_build) return;  // (a restart reads them from the file)
  // Every node's (a rank's owned ones are then in its restart rows, whoever owns the bonded
  // elements around them).
  const auto xn = st.nodes.position().cview();
  bond_node_x_build_.resize(3 * st.nodes.size());
  const auto x_build = bond_node_x_build_.view();
  parallel_for<Exec>("ejecta::sph::bonded_node_build", st.nodes.all(), [=](Index n) {
    for (int a = 0; a < 3; ++a) x_build[3 * n + a] = xn[3 * n + a];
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
  // (on ranks every rank decides alike: from the largest of every rank's growth and motion)
  if (bonded_count_ == 0 && !(links_ && has_bonding_)) return false;
  const auto vol = st.hexes.volume().cview();
  const auto elems = bond_elems_.cview();
  const auto limit = volume_limit_.cview();
  Index grown = 0;
  parallel_reduce<Exec>(
      "ejecta::sph::bonded_growth", Range{0, bond_elems_.size()},
      [=](Index k, Index& n) { n += vol[elems[k]] > limit[k] ? 1 : 0; }, Sum<Index>(grown));
  Real moved = 0.0;
  parallel_reduce<Exec>(
      "ejecta::sph::bonded_motion", Range{0, bond_nodes_.size()},
      BondedMotion{bond_nodes_.cview(), st.nodes.position().cview(), bond_node_x_build_.cview()},
      Max<Real>(moved));
  Real any = bonded_count_ > 0 ? 1.0 : 0.0;
  if (links_) {
    Real v[3] = {grown > 0 ? 1.0 : 0.0, moved, any};
    links_->maxInPlace(v, 3);
    grown = v[0] > 0.0 ? 1 : 0, moved = v[1], any = v[2];
  }
  if (!(any > 0.0)) return false;
  if (grown > 0) return true;
  // A free-bonded pair closed by at most free_motion + moved + skin / 4 (h growth).
  return free_motion + moved + 0.25 * skin_ >= skin_;
}

template <class Exec>
void SphSystem<Exec>::bondedReactions(const State& st) {
  const bool ranks = links_ && has_bonding_;  // (collective then)
  if (bonded_count_ == 0 && !ranks) return;
  const ParticleState& P = st.particles;
  parallel_for<Exec, kMinParallelHeavy>(
      "ejecta::sph::bonded_heating", Range{0, bond_elems_.size()},
      BondedHeating{bond_elems_.cview(), awake_.cview(), elem_bond_offset_.cview(),
                    elem_bond_.cview(), P.mass().cview(), P.density().cview(), P.stress().cview(),
                    P.velocityGradient().cview(), P.heating().cview(), parent_power_.view()});
  if (ranks) receiveRemoteReactions(st);
  BondedReaction r;
  r.offset = node_bond_offset_.cview(), r.entry = node_bond_.cview();
  r.xi = P.naturalCoordinates().cview(), r.mass = P.mass().cview();
  r.a = P.acceleration().cview(), r.force = coupling_force_.view();
  r.local = P.size();
  r.remote_xi = remote_xi_.cview(), r.remote_mass = remote_mass_.cview();
  r.remote_a = remote_a_.cview();
  parallel_for<Exec, kMinParallelHeavy>("ejecta::sph::bonded_reaction", st.nodes.all(), r);
}

template <class Exec>
void SphSystem<Exec>::receiveRemoteReactions(const State& st) {
  // Per owned element another rank holds as a ghost: its heating power, then the
  // accelerations of the rows of the last build (indexRemoteRows), in their order.
  const auto a = hostRead(st.particles.acceleration());
  const auto power = hostRead(parent_power_);
  const std::vector<std::vector<Real>> rec = ownedRowRecords(
      st, [&](Index e, std::vector<Real>& out) { out.push_back(power[e]); },
      [&](Index i, std::vector<Real>& out) { out.insert(out.end(), &a[3 * i], &a[3 * i] + 3); });
  const auto wanted = hostRead(wanted_elems_);
  auto ghost_power = hostEdit(parent_power_);
  auto ra = hostEdit(remote_a_);
  Index row = 0;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    ghost_power[wanted[static_cast<Index>(k)]] = rec[k].at(0);
    for (std::size_t at = 1; at + 3 <= rec[k].size(); at += 3, ++row)
      for (int c = 0; c < 3; ++c) ra[3 * row + c] = rec[k][at + c];
  }
  if (row != remote_a_.size() / 3)
    throw std::logic_error("SphSystem: the bonded rows from other ranks changed between builds");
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

#define EJECTA_SPH_BONDED_INSTANTIATE(Exec)                                 \
  template void SphSystem<Exec>::indexBonded(const State&);                 \
  template void SphSystem<Exec>::ride(State&, bool);                        \
  template void SphSystem<Exec>::rideOwned(State&, bool);                   \
  template void SphSystem<Exec>::indexPasses(State&);                       \
  template void SphSystem<Exec>::indexRemoteRows(State&);                   \
  template std::vector<std::vector<Real>> SphSystem<Exec>::ownedRowRecords( \
      const State&, const std::function<void(Index, std::vector<Real>&)>&,  \
      const std::function<void(Index, std::vector<Real>&)>&);               \
  template void SphSystem<Exec>::spreadBuild();                             \
  template void SphSystem<Exec>::gatherBuild();                             \
  template void SphSystem<Exec>::receiveRemoteReactions(const State&);      \
  template void SphSystem<Exec>::markAwake(State&, bool);                   \
  template bool SphSystem<Exec>::bondedStale(const State&, Real) const;     \
  template void SphSystem<Exec>::bondedReactions(const State&);             \
  template void SphSystem<Exec>::heatParents(State&, Real) const;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_SPH_BONDED_INSTANTIATE)

}  // namespace ejecta::sph
