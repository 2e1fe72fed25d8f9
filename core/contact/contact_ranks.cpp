/// \file
/// ContactSystem on the ranks of a distributed run (D-69): the pass's springs traded to the
/// owners of the faces they touch, and the restart archive in the one-rank layout.
#include <algorithm>
#include <numeric>

#include "core/contact/contact_system.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::contact {

Index ContactSystem::tradeSlots(const Contact& c, Side& sd) const {
  // A record: key, segment, force (3), natural coordinates (2).
  constexpr int kValues = 7;
  const Index local = kContactSlots * sd.ids.size();
  std::vector<std::vector<Real>> out(static_cast<std::size_t>(links_->ranks()));
  {
    const auto seg = hostRead(sd.seg);
    const auto key = hostRead(sd.slot_key);
    const auto force = hostRead(sd.force), coord = hostRead(sd.coord);
    for (Index e = 0; e < local; ++e) {
      const Index g = seg[e];
      if (g < 0) continue;
      for (int k = 0; k < 4; ++k) {
        const int r = c.seg_ranks[static_cast<std::size_t>(4 * g + k)];
        if (r < 0) break;
        out[r].insert(out[r].end(),
                      {static_cast<Real>(key[e]), static_cast<Real>(g), force[3 * e],
                       force[3 * e + 1], force[3 * e + 2], coord[2 * e], coord[2 * e + 1]});
      }
    }
  }
  const std::vector<std::vector<Real>> in = links_->trade(out);
  Index total = local;
  for (const std::vector<Real>& v : in) total += static_cast<Index>(v.size() / kValues);
  sd.all_seg.resize(total), sd.all_key.resize(total);
  sd.all_force.resize(3 * total), sd.all_coord.resize(2 * total);
  auto seg = hostEdit(sd.all_seg);
  auto key = hostEdit(sd.all_key);
  auto force = hostEdit(sd.all_force), coord = hostEdit(sd.all_coord);
  {
    const auto s0 = hostRead(sd.seg);
    const auto k0 = hostRead(sd.slot_key);
    const auto f0 = hostRead(sd.force), c0 = hostRead(sd.coord);
    std::copy(s0.begin(), s0.begin() + local, seg.begin());
    std::copy(k0.begin(), k0.begin() + local, key.begin());
    std::copy(f0.begin(), f0.begin() + 3 * local, force.begin());
    std::copy(c0.begin(), c0.begin() + 2 * local, coord.begin());
  }
  Index e = local;
  for (const std::vector<Real>& v : in)
    for (std::size_t at = 0; at < v.size(); at += kValues, ++e) {
      key[e] = static_cast<GlobalId>(v[at]);
      seg[e] = static_cast<Index>(v[at + 1]);
      for (int a = 0; a < 3; ++a) force[3 * e + a] = v[at + 2 + a];
      for (int a = 0; a < 2; ++a) coord[2 * e + a] = v[at + 5 + a];
    }
  return total;
}

std::vector<Real> ContactSystem::searchesOnRanks(std::vector<Real> moves, NodeState& nodes,
                                                 const ParticleState& particles) {
  moves.push_back(stale_ ? 1.0 : 0.0);  // (the last entry: some rank's lists are stale)
  links_->maxInPlace(moves.data(), static_cast<int>(moves.size()));
  std::vector<Real> redo(contacts_.size(), 0.0);
  bool any = false;
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    const Contact& c = contacts_[i];
    bool again = moves.back() > 0.0;
    for (int k = 0; k < c.n_sides; ++k)
      again = again || moves[3 * i + 1 + k] + moves[3 * i] >= c.skin;
    redo[i] = c.seg.size() > 0 && again ? 1.0 : 0.0;
    any = any || redo[i] > 0.0;
  }
  if (any) chooseFaces(redo, nodes, particles, false);
  return redo;
}

void ContactSystem::chooseFaces(const std::vector<Real>& redo, NodeState& nodes,
                                const ParticleState& particles, bool springs) {
  const int ranks = links_->ranks(), me = links_->rank();
  // The contacts that choose: a deformable surface that does not change (a rigid body's nodes
  // move on every rank; a changing surface keeps every node of its part current, D-77).
  std::vector<std::size_t> choosing;
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    const Contact& c = contacts_[i];
    if (redo[i] > 0.0 && c.target < 0 && c.model.ids.empty()) choosing.push_back(i);
  }
  const std::size_t nc = choosing.size();
  if (nc > 0) {
    // Each rank's slave box per choosing contact (empty: lo above hi).
    std::vector<Real> boxes(6 * nc);
    for (std::size_t j = 0; j < nc; ++j) {
      const Contact& c = contacts_[choosing[j]];
      Real* b = &boxes[6 * j];
      for (int a = 0; a < 3; ++a) b[a] = 1e300, b[3 + a] = -1e300;
      for (int k = 0; k < c.n_sides; ++k) {
        const Side& sd = c.sides[k];
        const auto x = hostRead(sd.particles ? particles.position() : nodes.position());
        const auto ids = hostRead(sd.ids);
        for (Index q = 0; q < ids.size(); ++q)
          for (int a = 0; a < 3; ++a) {
            b[a] = std::min(b[a], x[3 * ids[q] + a]);
            b[3 + a] = std::max(b[3 + a], x[3 * ids[q] + a]);
          }
      }
    }
    const std::vector<Real> all = links_->allGather(boxes);  // rank r's at 6 nc r
    // The segments whose first node this rank owns (it holds all four current: every element
    // at an owned node is here), boxed and padded as the search boxes them, against the slave
    // boxes of the ranks that meet their union (the others cannot meet any of them).
    std::vector<std::vector<Real>> out(static_cast<std::size_t>(ranks));
    const auto x = hostRead(nodes.position());
    auto meets = [](const Real* b, const Real* s) {
      for (int a = 0; a < 3; ++a)
        if (!(b[a] <= s[3 + a] && s[a] <= b[3 + a])) return false;
      return true;
    };
    std::vector<Real> boxed;  // per owned segment: its padded box (6), then its index
    std::vector<int> near_ranks;
    for (std::size_t j = 0; j < nc; ++j) {
      const Contact& c = contacts_[choosing[j]];
      const auto seg = hostRead(c.seg);
      boxed.clear();
      Real hull[6] = {1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
      for (Index g = 0; g < seg.size() / 4; ++g) {
        if (links_->nodeOwner(seg[4 * g]) != me) continue;
        Real b[6] = {1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
        for (int k = 0; k < 4; ++k)
          for (int a = 0; a < 3; ++a) {
            b[a] = std::min(b[a], x[3 * seg[4 * g + k] + a]);
            b[3 + a] = std::max(b[3 + a], x[3 * seg[4 * g + k] + a]);
          }
        const Real pad = std::max(c.reach, 0.5 * std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]}));
        for (int a = 0; a < 3; ++a) {
          b[a] -= pad, b[3 + a] += pad;
          hull[a] = std::min(hull[a], b[a]), hull[3 + a] = std::max(hull[3 + a], b[3 + a]);
        }
        boxed.insert(boxed.end(), b, b + 6);
        boxed.push_back(static_cast<Real>(g));
      }
      near_ranks.clear();
      for (int r = 0; r < ranks; ++r)
        if (meets(hull, &all[6 * (nc * static_cast<std::size_t>(r) + j)])) near_ranks.push_back(r);
      for (std::size_t f = 0; f < boxed.size(); f += 7)
        for (const int r : near_ranks)
          if (meets(&boxed[f], &all[6 * (nc * static_cast<std::size_t>(r) + j)]))
            out[r].insert(out[r].end(), {static_cast<Real>(choosing[j]), boxed[f + 6]});
    }
    const std::vector<std::vector<Real>> in = links_->trade(out);
    for (const std::size_t i : choosing)
      contacts_[i].near.assign(static_cast<std::size_t>(contacts_[i].seg.size() / 4), 0);
    for (const std::vector<Real>& v : in)
      for (std::size_t at = 0; at + 1 < v.size(); at += 2)
        contacts_[static_cast<std::size_t>(v[at])].near[static_cast<std::size_t>(v[at + 1])] = 1;
    if (springs)  // and the faces of the held springs (a restart's first step reads them)
      for (const std::size_t i : choosing) {
        Contact& c = contacts_[i];
        for (int k = 0; k < c.n_sides; ++k) {
          const auto seg = hostRead(c.sides[k].seg);
          for (Index e = 0; e < seg.size(); ++e)
            if (seg[e] >= 0) c.near[static_cast<std::size_t>(seg[e])] = 1;
        }
      }
  }
  // From now on the nodes of every contact's near segments travel.
  std::vector<Index> wanted;
  for (const Contact& c : contacts_) {
    if (c.near.empty()) continue;
    const auto seg = hostRead(c.seg);
    for (Index g = 0; g < seg.size() / 4; ++g)
      if (c.near[static_cast<std::size_t>(g)])
        wanted.insert(wanted.end(), &seg[4 * g], &seg[4 * g + 4]);
  }
  links_->wantMasterNodes(wanted, nodes);
}

void ContactSystem::restoredOnRanks(NodeState& nodes, const ParticleState& particles) {
  chooseFaces(std::vector<Real>(contacts_.size(), 1.0), nodes, particles, true);
}

namespace {

/// A slave's row in the model layout: key, thickness, then per slot segment, force (3),
/// natural coordinates (2), penetration, stiffness.
constexpr int kRowHead = 2, kRowSlot = 9;
constexpr int kRow = kRowHead + kRowSlot * static_cast<int>(kContactSlots);

}  // namespace

std::vector<ContactSystem::Contact> ContactSystem::modelContacts(const std::vector<Contact>& mine,
                                                                 bool shells) {
  constexpr Index K = kContactSlots;
  const bool root = links_->rank() == 0;
  std::vector<Contact> model(mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i) {
    const Contact& c = mine[i];
    Contact& m = model[i];
    m.def = c.def;
    m.n_sides = c.n_sides;
    for (int k = 0; k < c.n_sides; ++k) m.sides[k].particles = c.sides[k].particles;
    if (shells) continue;
    {  // the faces in global node ids (the same on every rank)
      const auto seg = hostRead(c.seg);
      std::vector<Index> global(seg.begin(), seg.end());
      for (Index& n : global) n = static_cast<Index>(links_->nodeId(n));
      assignFromHost<Index>(m.seg, global);
      m.master_x_build.resize(3 * c.master_nodes.size(), 0.0);  // the reader searches anew
    }
    // The ranks' shares: sums, the deepest penetration, the (common) search count.
    Real sums[10] = {c.force[0],   c.force[1],     c.force[2],      c.impulse[0], c.impulse[1],
                     c.impulse[2], Real(c.active), Real(c.punched), c.energy,     c.power_old};
    links_->sumInPlace(sums, 10);
    Real deepest = c.max_penetration;
    links_->maxInPlace(&deepest, 1);
    for (int a = 0; a < 3; ++a) m.force[a] = sums[a], m.impulse[a] = sums[3 + a];
    m.active = static_cast<Index>(sums[6]);
    m.punched = static_cast<std::int64_t>(sums[7]);
    m.energy = sums[8], m.power_old = sums[9];
    m.max_penetration = deepest, m.builds = c.builds;
    for (int k = 0; k < c.n_sides; ++k) {
      const Side& sd = c.sides[k];
      Side& ms = m.sides[k];
      const Index n = sd.ids.size();
      std::vector<std::vector<Real>> out(static_cast<std::size_t>(links_->ranks()));
      {
        std::vector<Real>& rows = out[0];
        const auto key = hostRead(sd.key);
        const auto thickness = hostRead(sd.thickness);
        const auto seg = hostRead(sd.seg);
        const auto force = hostRead(sd.force), coord = hostRead(sd.coord);
        const auto pen = hostRead(sd.penetration), stiff = hostRead(sd.stiffness);
        const auto rest = hostRead(sd.rest);
        for (Index q = 0; q < n; ++q) {
          rows.insert(rows.end(), {static_cast<Real>(key[q]), thickness[q]});
          for (Index j = 0; j < K; ++j) {
            const Index e = K * q + j;
            rows.insert(rows.end(), {static_cast<Real>(seg[e]), force[3 * e], force[3 * e + 1],
                                     force[3 * e + 2], coord[2 * e], coord[2 * e + 1], pen[e],
                                     stiff[e], rest[e]});
          }
        }
      }
      const std::vector<std::vector<Real>> in = links_->trade(out);
      if (!root) continue;
      std::vector<Real> rows;
      for (const std::vector<Real>& r : in) rows.insert(rows.end(), r.begin(), r.end());
      const Index total = static_cast<Index>(rows.size() / kRow);
      std::vector<Index> order(static_cast<std::size_t>(total));
      std::iota(order.begin(), order.end(), Index(0));
      std::sort(order.begin(), order.end(),
                [&](Index a, Index b) { return rows[kRow * a] < rows[kRow * b]; });
      // The one-rank side: slaves by global id (a particle's row in the file is its id), no
      // candidates yet (the file says stale).
      ms.ids.resize(total), ms.key.resize(total), ms.thickness.resize(total);
      ms.count.resize(total, 0), ms.offset.resize(total + 1, 0);
      ms.x_build.resize(3 * total, 0.0);
      sizeSlaveRecords(ms);
      auto ids = hostEdit(ms.ids);
      auto key = hostEdit(ms.key);
      auto thickness = hostEdit(ms.thickness);
      auto seg = hostEdit(ms.seg);
      auto force = hostEdit(ms.force), coord = hostEdit(ms.coord);
      auto pen = hostEdit(ms.penetration), stiff = hostEdit(ms.stiffness);
      auto rest = hostEdit(ms.rest);
      for (Index q = 0; q < total; ++q) {
        const Real* r = &rows[static_cast<std::size_t>(kRow * order[q])];
        key[q] = static_cast<GlobalId>(r[0]);
        ids[q] = static_cast<Index>(key[q]);
        thickness[q] = r[1];
        for (Index j = 0; j < K; ++j) {
          const Real* t = r + kRowHead + kRowSlot * j;
          const Index e = K * q + j;
          seg[e] = static_cast<Index>(t[0]);
          for (int a = 0; a < 3; ++a) force[3 * e + a] = t[1 + a];
          for (int a = 0; a < 2; ++a) coord[2 * e + a] = t[4 + a];
          pen[e] = t[6], stiff[e] = t[7], rest[e] = t[8];
        }
      }
    }
  }
  if (!shells) {
    links_->sumInPlace(&energy_, 1);
    links_->sumInPlace(&power_old_, 1);
    stale_ = true;  // the file holds no candidate lists
  }
  return model;
}

void ContactSystem::adoptModel(std::vector<Contact>& mine) {
  constexpr Index K = kContactSlots;
  const bool root = links_->rank() == 0;
  const std::size_t stride = static_cast<std::size_t>(passengerStride());
  arrived_at_.clear();
  arrived_.clear();
  std::size_t side_at = 0;  // a particle side's records in a passenger's
  for (std::size_t i = 0; i < mine.size(); ++i) {
    const Contact& m = contacts_[i];
    Contact& c = mine[i];
    if (!c.model.ids.empty()) {
      // A changing surface takes the file's faces (global node ids; every node is here) and
      // relearns its elements' statuses at the next elementsEroded, which finds these faces.
      std::unordered_map<GlobalId, Index> local;
      for (const Index n : c.model.conn) local.emplace(links_->nodeId(n), n);
      const auto seg = hostRead(m.seg);
      std::vector<Index> faces(static_cast<std::size_t>(seg.size()));
      for (Index k = 0; k < seg.size(); ++k) faces[k] = local.at(seg[k]);
      assignFromHost<Index>(c.seg, faces);
      setMasterNodes(c);
      std::fill(c.model.status.begin(), c.model.status.end(), fem::kAlive);
    }
    // Rank 0 carries the model's sums on, the others start their shares from zero.
    const Real share = root ? 1.0 : 0.0;
    for (int a = 0; a < 3; ++a)
      c.force[a] = share * m.force[a], c.impulse[a] = share * m.impulse[a];
    c.active = root ? m.active : 0;
    c.punched = root ? m.punched : 0;
    c.energy = share * m.energy, c.power_old = share * m.power_old;
    c.max_penetration = m.max_penetration, c.builds = m.builds;
    for (int k = 0; k < c.n_sides; ++k) {
      const Side& ms = m.sides[k];
      Side& sd = c.sides[k];
      const auto mkey = hostRead(ms.key);
      const auto mthick = hostRead(ms.thickness);
      const auto mseg = hostRead(ms.seg);
      const auto mforce = hostRead(ms.force), mcoord = hostRead(ms.coord);
      const auto mpen = hostRead(ms.penetration), mstiff = hostRead(ms.stiffness);
      const auto mrest = hostRead(ms.rest);
      if (sd.particles) {
        // Every particle of the file may become this rank's: the records wait by global id
        // until the SPH restore has chosen the share (particlesChanged).
        for (Index q = 0; q < mkey.size(); ++q) {
          auto [it, fresh] = arrived_at_.try_emplace(mkey[q], arrived_.size());
          if (fresh) {
            arrived_.resize(arrived_.size() + stride, 0.0);
            for (std::size_t at = it->second; at < it->second + stride; at += kRowSlot)
              arrived_[at] = -1.0;  // no spring in any slot yet
          }
          Real* r = &arrived_[it->second + side_at];
          for (Index j = 0; j < K; ++j, r += kRowSlot) {
            const Index e = K * q + j;
            r[0] = static_cast<Real>(mseg[e]);
            for (int a = 0; a < 3; ++a) r[1 + a] = mforce[3 * e + a];
            for (int a = 0; a < 2; ++a) r[4 + a] = mcoord[2 * e + a];
            r[6] = mpen[e], r[7] = mstiff[e], r[8] = mrest[e];
          }
        }
        side_at += static_cast<std::size_t>(K * kRowSlot);
        sd = Side{};  // no slave until then (its set-up ones must not be found by id)
        sd.particles = true;
        continue;
      }
      // FEM nodes: this rank's slaves (its owned nodes of the sets) take their rows.
      std::unordered_map<GlobalId, Index> row_of;
      for (Index q = 0; q < mkey.size(); ++q) row_of.emplace(mkey[q], q);
      sizeSlaveRecords(sd);
      sd.seg.fill(-1), sd.force.fill(0.0), sd.coord.fill(0.0);
      sd.penetration.fill(0.0), sd.stiffness.fill(0.0), sd.rest.fill(0.0);
      const auto key = hostRead(sd.key);
      auto thickness = hostEdit(sd.thickness);
      auto seg = hostEdit(sd.seg);
      auto force = hostEdit(sd.force), coord = hostEdit(sd.coord);
      auto pen = hostEdit(sd.penetration), stiff = hostEdit(sd.stiffness);
      auto rest = hostEdit(sd.rest);
      for (Index q = 0; q < key.size(); ++q) {
        const auto it = row_of.find(key[q]);
        if (it == row_of.end()) continue;
        const Index r = it->second;
        thickness[q] = mthick[r];
        for (Index j = 0; j < K; ++j) {
          const Index e = K * q + j, f = K * r + j;
          seg[e] = mseg[f], pen[e] = mpen[f], stiff[e] = mstiff[f], rest[e] = mrest[f];
          for (int a = 0; a < 3; ++a) force[3 * e + a] = mforce[3 * f + a];
          for (int a = 0; a < 2; ++a) coord[2 * e + a] = mcoord[2 * f + a];
        }
      }
    }
  }
  if (!root) energy_ = 0.0, power_old_ = 0.0;
  stale_ = true;  // candidate lists anew
}

}  // namespace ejecta::contact
