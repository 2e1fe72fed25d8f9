/// \file
/// ParticleHalo: ownership by region, migration, ghost choice and the per-cycle refreshes.
#include "core/parallel/particle_halo.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "core/parallel/halo_detail.hpp"

namespace ejecta::parallel {

namespace {

using detail::range;
using detail::since;
using detail::strideOf;
using detail::travels;

/// Owned particles by part, then global id (groups contiguous; any rank count the same order
/// of a part's particles up to the split between ranks).
std::vector<Index> ownedOrder(const ParticleState& P) {
  const auto part = hostRead(P.part());
  const auto gid = hostRead(P.globalId());
  std::vector<Index> order(static_cast<std::size_t>(P.ownedCount()));
  std::iota(order.begin(), order.end(), Index(0));
  std::sort(order.begin(), order.end(), [&](Index a, Index b) {
    return part[a] != part[b] ? part[a] < part[b] : gid[a] < gid[b];
  });
  return order;
}

/// A rank's owned box and largest h: lo[3], hi[3], h_max (lo > hi: it owns nothing).
using Box = std::array<Real, 7>;

Box boxOf(const Real* x, const Real* h, const std::vector<Index>& ids) {
  Box b;
  for (int a = 0; a < 3; ++a)
    b[a] = std::numeric_limits<Real>::max(), b[3 + a] = std::numeric_limits<Real>::lowest();
  b[6] = 0.0;
  for (const Index i : ids) {
    for (int a = 0; a < 3; ++a) {
      b[a] = std::min(b[a], x[3 * i + a]);
      b[3 + a] = std::max(b[3 + a], x[3 * i + a]);
    }
    b[6] = std::max(b[6], h[i]);
  }
  return b;
}

/// Whether a particle at x with smoothing length h, or a mirror or periodic image of it, lies
/// within h + h_max + skin of box b: then it may pair with a particle the box's rank owns
/// before the next list build (the lists' reach is h_i + h_j + skin). Never for an empty box.
bool withinReach(const Real* x, Real h, const Real* b, Real skin, const sph::Mirror& mirror,
                 const sph::Periodic& periodic) {
  if (b[0] > b[3]) return false;
  int on = 0;
  for (int a = 0; a < 3; ++a) on |= mirror.on[a] ? 1 << a : 0;
  const Real R = h + b[6] + skin;
  for (int m = 0; m < 8; ++m) {
    if ((m & on) != m) continue;
    // Per axis, the nearest distance to the box over the images: reflected through the plane
    // (mirror bit), or shifted by a period (periodic axis).
    Real d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const Real p0 = (m >> a) & 1 ? 2.0 * mirror.at[a] - x[a] : x[a];
      Real best = std::numeric_limits<Real>::max();
      for (int k = -1; k <= 1; ++k) {
        if (k != 0 && !periodic.on[a]) continue;
        const Real p = p0 + k * periodic.len[a];
        const Real d = p < b[a] ? b[a] - p : (p > b[3 + a] ? p - b[3 + a] : 0.0);
        best = std::min(best, d);
      }
      d2 += best * best;
    }
    if (d2 < R * R) return true;
  }
  return false;
}

/// Keeps the particles `keep` (in that order) as the owned ones, room for `more` owned after
/// them; ghosts dropped.
void keepOwned(ParticleState& P, const std::vector<Index>& keep, Index more) {
  P.permute(keep);
  P.resize(static_cast<Index>(keep.size()) + more, 0, P.layout());
}

}  // namespace

/// The weighted bisection of every rank's owned points (x: 3 per point; w: integer weights)
/// into `parts` regions, without gathering them. Level by level, for every region of the level
/// at once: its bounding box (one max reduction), its weight (one integer sum), then the cut
/// along its widest axis, found by halving the coordinate interval kCutSteps times until the
/// weight below reaches the lower ranks' share (one integer sum per step), and moved to the
/// middle of the gap between the coordinates on either side (one max reduction). Every rank
/// takes the same decisions from the same reduced integers and extremes; the cut lies between
/// distinct coordinates, as in bisectRegions (which gathers every point: set-up and restarts).
Regions bisectAcrossRanks(const Comm& comm, const std::vector<Real>& x,
                          const std::vector<std::int64_t>& w, int parts) {
  constexpr int kCutSteps = 64;
  constexpr Real kLow = std::numeric_limits<Real>::lowest();
  const std::size_t n = w.size();
  Regions r;
  r.nodes.push_back({});
  std::vector<int> node(n, 0);  // each local point's region node at the current level
  struct Open {
    int node, first, parts;
  };
  std::vector<Open> open = {{0, 0, std::max(parts, 1)}};
  while (!open.empty()) {
    std::vector<Open> split;
    for (const Open& o : open) {
      if (o.parts == 1)
        r.nodes[o.node].rank = o.first;
      else
        split.push_back(o);
    }
    if (split.empty()) break;
    const int m = static_cast<int>(split.size());
    std::vector<int> slot(r.nodes.size(), -1);
    for (int k = 0; k < m; ++k) slot[split[k].node] = k;
    // Bounding boxes: max of x and of -x.
    std::vector<Real> box(6 * static_cast<std::size_t>(m), kLow);
    std::vector<std::int64_t> total(static_cast<std::size_t>(m), 0);
    for (std::size_t i = 0; i < n; ++i) {
      const int k = slot[node[i]];
      if (k < 0) continue;
      for (int a = 0; a < 3; ++a) {
        box[6 * k + a] = std::max(box[6 * k + a], x[3 * i + a]);
        box[6 * k + 3 + a] = std::max(box[6 * k + 3 + a], -x[3 * i + a]);
      }
      total[k] += w[i];
    }
    comm.max(box.data(), 6 * m);
    comm.sum(total.data(), m);
    std::vector<int> axis(static_cast<std::size_t>(m), 0);
    std::vector<Real> lo(static_cast<std::size_t>(m)), hi(static_cast<std::size_t>(m));
    for (int k = 0; k < m; ++k) {
      for (int a = 1; a < 3; ++a)
        if (box[6 * k + a] + box[6 * k + 3 + a] > box[6 * k + axis[k]] + box[6 * k + 3 + axis[k]])
          axis[k] = a;
      hi[k] = box[6 * k + axis[k]], lo[k] = -box[6 * k + 3 + axis[k]];
    }
    // The smallest c (to kCutSteps halvings) with the weight below c at least the share.
    std::vector<Real> share(static_cast<std::size_t>(m));
    for (int k = 0; k < m; ++k)
      share[k] = Real(split[k].parts / 2) / split[k].parts * static_cast<Real>(total[k]);
    std::vector<Real> c_lo = lo, c_hi = hi;
    for (int step = 0; step < kCutSteps; ++step) {
      std::vector<std::int64_t> below(static_cast<std::size_t>(m), 0);
      for (std::size_t i = 0; i < n; ++i) {
        const int k = slot[node[i]];
        if (k >= 0 && x[3 * i + axis[k]] < 0.5 * (c_lo[k] + c_hi[k])) below[k] += w[i];
      }
      comm.sum(below.data(), m);
      for (int k = 0; k < m; ++k) {
        const Real c = 0.5 * (c_lo[k] + c_hi[k]);
        (static_cast<Real>(below[k]) < share[k] ? c_lo[k] : c_hi[k]) = c;
      }
    }
    // The gap around c = c_hi: the largest coordinate below it and the smallest at or above.
    std::vector<Real> gap(2 * static_cast<std::size_t>(m), kLow);
    for (std::size_t i = 0; i < n; ++i) {
      const int k = slot[node[i]];
      if (k < 0) continue;
      const Real v = x[3 * i + axis[k]];
      if (v < c_hi[k])
        gap[2 * k] = std::max(gap[2 * k], v);
      else
        gap[2 * k + 1] = std::max(gap[2 * k + 1], -v);
    }
    comm.max(gap.data(), 2 * m);
    std::vector<Open> next;
    for (int k = 0; k < m; ++k) {
      const int me = split[k].node, left = split[k].parts / 2;
      const int lo_node = static_cast<int>(r.nodes.size());
      r.nodes.push_back({});
      r.nodes.push_back({});
      Regions::Node& nd = r.nodes[me];  // (after the pushes)
      nd.axis = axis[k];
      // No gap (every coordinate equal, or no point): every point below the plane.
      const bool cut = gap[2 * k] > kLow && gap[2 * k + 1] > kLow;
      nd.at = cut ? 0.5 * (gap[2 * k] - gap[2 * k + 1]) : std::numeric_limits<Real>::max();
      nd.lo = lo_node, nd.hi = lo_node + 1;
      next.push_back({lo_node, split[k].first, left});
      next.push_back({lo_node + 1, split[k].first + left, split[k].parts - left});
    }
    for (std::size_t i = 0; i < n; ++i) {
      const int k = slot[node[i]];
      if (k < 0) continue;
      const Regions::Node& nd = r.nodes[split[k].node];
      node[i] = x[3 * i + nd.axis] < nd.at ? nd.lo : nd.hi;
    }
    open = std::move(next);
  }
  return r;
}

void ParticleHalo::pack(const ParticleState& P, const std::vector<Index>& ids, Fields* which,
                        std::vector<Real>& out) {
  out.resize(ids.size() * static_cast<std::size_t>(strideOf(P, which)));
  std::size_t at = 0;
  P.forEachField([&](const char* name, const auto& arr, int stride) {
    if (!travels(name, which) || stride == 0) return;
    const auto a = hostRead(arr);
    for (const Index i : ids)
      for (int c = 0; c < stride; ++c) out[at++] = static_cast<Real>(a[stride * i + c]);
  });
}

void ParticleHalo::unpack(ParticleState& P, const std::vector<Index>& ids, Fields* which,
                          const std::vector<Real>& in) {
  std::size_t at = 0;
  P.forEachField([&](const char* name, auto& arr, int stride) {
    if (!travels(name, which) || stride == 0) return;
    auto a = hostEdit(arr);
    using T = std::remove_reference_t<decltype(a[0])>;
    for (const Index i : ids)
      for (int c = 0; c < stride; ++c) a[stride * i + c] = static_cast<T>(in[at++]);
  });
}

std::vector<std::vector<Real>> ParticleHalo::trade(const std::vector<std::vector<Real>>& out,
                                                   const std::vector<Index>& counts_out,
                                                   std::vector<Index>& counts_in,
                                                   int stride) const {
  const int n = comm_.size();
  std::vector<std::vector<std::int64_t>> c(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) c[r] = {counts_out[r]};
  const std::vector<std::vector<std::int64_t>> got = comm_.allToAll(c);
  counts_in.assign(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<Real>> in(static_cast<std::size_t>(n));
  std::vector<Message> sends, recvs;
  for (int r = 0; r < n; ++r) {
    if (r == comm_.rank()) continue;
    counts_in[r] = static_cast<Index>(got[r].at(0));
    in[r].resize(static_cast<std::size_t>(counts_in[r]) * static_cast<std::size_t>(stride));
    if (!out[r].empty()) sends.push_back({r, const_cast<std::vector<Real>*>(&out[r])});
    if (!in[r].empty()) recvs.push_back({r, &in[r]});
  }
  comm_.exchange(sends, recvs);
  return in;
}

std::vector<Index> ParticleHalo::adopt(ParticleState& P, const Array<Real>& xs_array,
                                       const Array<Real>& hs_array, Real skin,
                                       const sph::Mirror& mirror, const sph::Periodic& periodic) {
  const auto t0 = std::chrono::steady_clock::now();
  const Index n = P.size();
  const int nr = comm_.size(), me = comm_.rank();
  std::vector<std::vector<Index>> owned(static_cast<std::size_t>(nr));
  std::vector<Real> xs, hs;
  {
    const auto xv = hostRead(xs_array), hv = hostRead(hs_array);
    xs.assign(xv.begin(), xv.begin() + 3 * n);
    hs.assign(hv.begin(), hv.begin() + n);
    const auto gid = hostRead(P.globalId());
    const auto part = hostRead(P.part());
    part_of_.assign(static_cast<std::size_t>(n), -1);
    for (Index i = 0; i < n; ++i) {
      if (gid[i] < 0 || gid[i] >= n || part_of_[gid[i]] >= 0)
        throw std::logic_error("ParticleHalo: the particles' ids are not 0 .. n - 1");
      part_of_[gid[i]] = part[i];
    }
    regions_ = bisectRegions(xs, nr);
    const auto status = hostRead(P.status());
    const auto parent = hostRead(P.parent());
    for (Index i = 0; i < n; ++i) owned[ownerOf(status[i], parent[i], &xs[3 * i])].push_back(i);
    for (auto& o : owned)  // each rank's storage order: by part, then id
      std::sort(o.begin(), o.end(), [&](Index a, Index b) {
        return part[a] != part[b] ? part[a] < part[b] : gid[a] < gid[b];
      });
  }
  // Every rank's choice, made here from the same data: the ghosts this rank receives from r
  // (in r's storage order) and the owned particles it sends to r.
  std::vector<Box> box(static_cast<std::size_t>(nr));
  for (int r = 0; r < nr; ++r) box[r] = boxOf(xs.data(), hs.data(), owned[r]);
  std::vector<Index> order = owned[me];
  const Index n_owned = static_cast<Index>(order.size());
  std::vector<std::vector<Index>> send(static_cast<std::size_t>(nr)), recv(send.size());
  for (int r = 0; r < nr; ++r) {
    if (r == me) continue;
    for (const Index i : owned[r])
      if (withinReach(&xs[3 * i], hs[i], box[me].data(), skin, mirror, periodic)) {
        recv[r].push_back(static_cast<Index>(order.size()));
        order.push_back(i);
      }
    for (Index k = 0; k < n_owned; ++k) {
      const Index i = owned[me][k];
      if (withinReach(&xs[3 * i], hs[i], box[r].data(), skin, mirror, periodic))
        send[r].push_back(k);
    }
  }
  P.permute(order);
  P.resize(n_owned, static_cast<Index>(order.size()) - n_owned, P.layout());
  const std::vector<Index> sorted = linkAndSortGhosts(P, send, recv);
  std::vector<Index> composed(sorted.size());
  for (std::size_t k = 0; k < sorted.size(); ++k) composed[k] = order[sorted[k]];
  halo_s_ += since(t0);
  return composed;
}

void ParticleHalo::redistribute(ParticleState& P, Real skin, const sph::Mirror& mirror,
                                const sph::Periodic& periodic, const Array<Index>& work) {
  const auto t0 = std::chrono::steady_clock::now();
  P.resize(P.ownedCount(), 0, P.layout());  // the old ghosts go
  const int nr = comm_.size(), me = comm_.rank();
  rebalance(P, work);
  std::vector<std::vector<Index>> leave(static_cast<std::size_t>(nr));
  std::vector<Index> stay;
  {
    const auto x = hostRead(P.position());
    const auto status = hostRead(P.status());
    const auto parent = hostRead(P.parent());
    for (Index i = 0; i < P.ownedCount(); ++i) {
      const int r = ownerOf(status[i], parent[i], &x[3 * i]);
      (r == me ? stay : leave[r]).push_back(i);
    }
  }
  std::vector<std::vector<Real>> out(static_cast<std::size_t>(nr));
  std::vector<Index> counts(static_cast<std::size_t>(nr), 0), counts_in;
  for (int r = 0; r < nr; ++r) {
    counts[r] = static_cast<Index>(leave[r].size());
    migrated_ += counts[r];
    if (!leave[r].empty()) pack(P, leave[r], nullptr, out[r]);
  }
  const std::vector<std::vector<Real>> in = trade(out, counts, counts_in, strideOf(P, nullptr));
  // Passengers (contact's held springs) leave with their particles, in the same order.
  std::vector<std::vector<Real>> p_in(static_cast<std::size_t>(nr));
  if (passengers_) {
    const auto stride = static_cast<std::size_t>(passengers_->passengerStride());
    std::vector<std::vector<Real>> p_out(static_cast<std::size_t>(nr));
    std::vector<Message> sends, recvs;
    for (int r = 0; r < nr; ++r) {
      if (r == me) continue;
      if (!leave[r].empty()) {
        passengers_->packPassengers(leave[r], p_out[r]);
        sends.push_back({r, &p_out[r]});
      }
      p_in[r].resize(static_cast<std::size_t>(counts_in[r]) * stride);
      if (!p_in[r].empty()) recvs.push_back({r, &p_in[r]});
    }
    comm_.exchange(sends, recvs);
  }
  const Index arriving = std::accumulate(counts_in.begin(), counts_in.end(), Index(0));
  keepOwned(P, stay, arriving);
  Index at = static_cast<Index>(stay.size());
  std::vector<GlobalId> arrived;
  std::vector<Real> arrived_records;
  for (int r = 0; r < nr; ++r) {
    if (counts_in[r] > 0) unpack(P, range(at, at + counts_in[r]), nullptr, in[r]);
    if (passengers_ && counts_in[r] > 0) {
      const auto gid = hostRead(P.globalId());
      arrived.insert(arrived.end(), gid.begin() + at, gid.begin() + at + counts_in[r]);
      arrived_records.insert(arrived_records.end(), p_in[r].begin(), p_in[r].end());
    }
    at += counts_in[r];
  }
  if (passengers_) passengers_->passengersArrived(arrived, arrived_records);
  P.permute(ownedOrder(P));
  halo_s_ += since(t0);
  chooseGhosts(P, skin, mirror, periodic);
}

std::vector<GlobalId> ParticleHalo::birthIds(const std::vector<GlobalId>& parents,
                                             const std::vector<Index>& counts,
                                             const std::vector<Index>& parts) {
  std::vector<std::int64_t> mine;
  for (std::size_t k = 0; k < parents.size(); ++k)
    mine.insert(mine.end(), {parents[k], counts[k], parts[k]});
  const std::vector<std::int64_t> all = comm_.allGather(mine);
  // Every rank's parents by global id (each element is owned once): ids in that order.
  std::vector<std::size_t> order(all.size() / 3);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return all[3 * a] < all[3 * b]; });
  std::vector<std::pair<GlobalId, GlobalId>> first;  // (parent, its first id), ascending
  GlobalId next = totalParticles();
  for (const std::size_t k : order) {
    first.emplace_back(all[3 * k], next);
    part_of_.insert(part_of_.end(), static_cast<std::size_t>(all[3 * k + 1]),
                    static_cast<Index>(all[3 * k + 2]));
    next += all[3 * k + 1];
  }
  std::vector<GlobalId> out;
  for (const GlobalId p : parents)
    out.push_back(std::lower_bound(first.begin(), first.end(), std::pair(p, GlobalId(-1)))->second);
  return out;
}

void ParticleHalo::rebalance(const ParticleState& P, const Array<Index>& work) {
  // Over the particles that go by region: bonded ones stay with their parents' owners.
  const auto count = hostRead(work);
  const auto status = hostRead(P.status());
  const auto x = hostRead(P.position());
  std::vector<Real> xs;
  std::vector<std::int64_t> w;
  for (Index i = 0; i < P.ownedCount(); ++i) {
    if (status[i] == kParticleBonded) continue;
    xs.insert(xs.end(), x.begin() + 3 * i, x.begin() + 3 * i + 3);
    w.push_back(1 + (count.size() > i ? static_cast<std::int64_t>(count[i]) : 0));
  }
  Real total = static_cast<Real>(std::accumulate(w.begin(), w.end(), std::int64_t(0)));
  const Real most = comm_.max(total);
  comm_.sum(&total, 1);
  if (!(most > kRebalance * total / comm_.size())) return;
  // The regions bisected anew by work, from reductions only (no rank gathers the positions).
  regions_ = bisectAcrossRanks(comm_, xs, w, comm_.size());
  ++rebalances_;
}

void ParticleHalo::chooseGhosts(ParticleState& P, Real skin, const sph::Mirror& mirror,
                                const sph::Periodic& periodic) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nr = comm_.size(), me = comm_.rank();
  const Index owned = P.ownedCount();
  std::vector<std::vector<Index>> send(static_cast<std::size_t>(nr));
  {
    const auto x = hostRead(P.position());
    const auto h = hostRead(P.smoothingLength());
    const Box mine = boxOf(x.data(), h.data(), range(0, owned));
    const std::vector<Real> boxes = comm_.allGather(std::vector<Real>(mine.begin(), mine.end()));
    for (int r = 0; r < nr; ++r) {
      if (r == me) continue;
      for (Index i = 0; i < owned; ++i)
        if (withinReach(&x[3 * i], h[i], &boxes[7 * static_cast<std::size_t>(r)], skin, mirror,
                        periodic))
          send[r].push_back(i);
    }
  }
  std::vector<std::vector<Real>> out(static_cast<std::size_t>(nr));
  std::vector<Index> counts(static_cast<std::size_t>(nr), 0), counts_in;
  for (int r = 0; r < nr; ++r) {
    counts[r] = static_cast<Index>(send[r].size());
    if (!send[r].empty()) pack(P, send[r], nullptr, out[r]);
  }
  const std::vector<std::vector<Real>> in = trade(out, counts, counts_in, strideOf(P, nullptr));
  const Index ghosts = std::accumulate(counts_in.begin(), counts_in.end(), Index(0));
  P.resize(owned, ghosts, P.layout());
  std::vector<std::vector<Index>> recv(static_cast<std::size_t>(nr));
  Index at = owned;
  for (int r = 0; r < nr; ++r) {
    recv[r] = range(at, at + counts_in[r]);
    if (counts_in[r] > 0) unpack(P, recv[r], nullptr, in[r]);
    at += counts_in[r];
  }
  linkAndSortGhosts(P, send, recv);
  halo_s_ += since(t0);
}

std::vector<Index> ParticleHalo::linkAndSortGhosts(ParticleState& P,
                                                   std::vector<std::vector<Index>>& send,
                                                   const std::vector<std::vector<Index>>& recv) {
  // Ghosts by part (stable: by sending rank, then its order), so the groups stay one per part.
  const Index owned = P.ownedCount();
  std::vector<Index> order = range(0, P.size());
  {
    const auto part = hostRead(P.part());
    std::stable_sort(order.begin() + owned, order.end(),
                     [&](Index a, Index b) { return part[a] < part[b]; });
  }
  P.permute(order);
  std::vector<Index> where(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) where[order[k]] = static_cast<Index>(k);
  links_.clear();
  const auto status = hostRead(P.status());
  for (std::size_t r = 0; r < send.size(); ++r) {
    if (send[r].empty() && recv[r].empty()) continue;
    Link l;
    l.rank = static_cast<int>(r);
    l.send = std::move(send[r]);  // owned: unmoved by the ghosts' sort
    for (const Index g : recv[r]) l.recv.push_back(where[g]);
    for (const Index i : l.send)
      if (status[i] == kParticleBonded) l.send_bonded.push_back(i);
    for (const Index i : l.recv)
      if (status[i] == kParticleBonded) l.recv_bonded.push_back(i);
    links_.push_back(std::move(l));
  }
  return order;
}

/// The posted refreshes' message tag: no other exchange uses it (the migration's and ghost
/// choice's take the default, the node halo 18), so either may run while a refresh travels.
constexpr int kRefreshTag = 19;

void ParticleHalo::beginRefresh(ParticleState& P, Fields which) {
  if (links_.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const int stride = strideOf(P, &which);
  // The ride's fields of the bonded ones alone.
  const bool bonded = which == Fields::Ride;
  sends_.clear(), recvs_.clear();
  for (Link& l : links_) {
    pack(P, bonded ? l.send_bonded : l.send, &which, l.send_buf);
    l.recv_buf.resize((bonded ? l.recv_bonded : l.recv).size() * static_cast<std::size_t>(stride));
    if (!l.send_buf.empty()) sends_.push_back({l.rank, &l.send_buf});
    if (!l.recv_buf.empty()) recvs_.push_back({l.rank, &l.recv_buf});
  }
  comm_.post(sends_, recvs_, kRefreshTag, pending_);
  pending_fields_ = which;
  halo_s_ += since(t0);
}

void ParticleHalo::finishRefresh(ParticleState& P) {
  if (links_.empty() || !pending_.active()) return;
  const auto t0 = std::chrono::steady_clock::now();
  comm_.wait(pending_);
  Fields which = pending_fields_;
  const bool bonded = which == Fields::Ride;
  for (Link& l : links_) unpack(P, bonded ? l.recv_bonded : l.recv, &which, l.recv_buf);
  halo_s_ += since(t0);
}

Index ParticleHalo::ghosts() const {
  Index n = 0;
  for (const Link& l : links_) n += static_cast<Index>(l.recv.size());
  return n;
}

}  // namespace ejecta::parallel
