/// \file
/// ParticleHalo, the bonded particles' side (D-72): owners by parent, the set-up's sharing of
/// every rank's bonded particles with the model's ids, and the per-element records between an
/// element's owner and the ranks that hold it as a ghost.
#include <algorithm>
#include <chrono>
#include <numeric>

#include "core/parallel/halo_detail.hpp"
#include "core/parallel/particle_halo.hpp"

namespace ejecta::parallel {

using detail::range;
using detail::since;

int ParticleHalo::ownerOf(std::uint8_t status, Index parent, const Real* x) const {
  if (status == kParticleBonded) return element_rank_.at(static_cast<std::size_t>(parent));
  return regions_.rankOf(x);
}

void ParticleHalo::shareBonded(ParticleState& P, Index deck) {
  // The deck's particles first, then this rank's bonded ones (the sort by part mixed them).
  {
    std::vector<Index> first;
    const auto status = hostRead(P.status());
    for (const bool bonded : {false, true})
      for (Index i = 0; i < P.size(); ++i)
        if ((status[i] == kParticleBonded) == bonded) first.push_back(i);
    P.permute(first);
  }
  const Index mine = P.size() - deck;
  std::vector<Real> out;
  pack(P, range(deck, P.size()), nullptr, out);
  const std::vector<std::int64_t> counts = comm_.allGather(std::vector<std::int64_t>{mine});
  const std::vector<Real> all = comm_.allGather(out);
  const auto total = static_cast<Index>(std::accumulate(counts.begin(), counts.end(), 0LL));
  if (total == 0) return;
  P.resize(deck + total, 0, P.layout());
  {  // every rank's, in rank order (each rank's buffer field by field)
    const auto stride = static_cast<std::ptrdiff_t>(detail::strideOf(P, nullptr));
    Index at = deck;
    std::ptrdiff_t from = 0;
    for (const std::int64_t n : counts) {
      const auto k = static_cast<Index>(n);
      unpack(P, range(at, at + k), nullptr,
             std::vector<Real>(all.begin() + from, all.begin() + from + stride * k));
      at += k, from += stride * k;
    }
  }
  // The model's order: by parent (a parent's particles came from its owner, in the order
  // made), then the ids one rank gives them.
  std::vector<Index> order = range(0, deck + total);
  {
    const auto parent = hostRead(P.parent());
    std::stable_sort(order.begin() + deck, order.end(),
                     [&](Index a, Index b) { return parent[a] < parent[b]; });
  }
  P.permute(order);
  {
    auto id = hostEdit(P.globalId());
    for (Index i = deck; i < deck + total; ++i) id[i] = i;
  }
  P.sortByPart();
}

void ParticleHalo::wantElements(std::vector<GlobalId> ghosts) {
  std::sort(ghosts.begin(), ghosts.end());
  wanted_ = std::move(ghosts);
  std::vector<std::vector<std::int64_t>> ask(static_cast<std::size_t>(comm_.size()));
  for (const GlobalId e : wanted_) ask[element_rank_.at(static_cast<std::size_t>(e))].push_back(e);
  wanted_by_ = comm_.allToAll(ask);  // (each list ascending)
}

std::vector<std::vector<Real>> ParticleHalo::elementRecords(
    const std::function<void(GlobalId, std::vector<Real>&)>& record) {
  const auto t0 = std::chrono::steady_clock::now();
  // Per rank: each wanted element's record with its length before it.
  std::vector<std::vector<Real>> out(static_cast<std::size_t>(comm_.size()));
  std::vector<Real> one;
  for (std::size_t r = 0; r < out.size(); ++r)
    for (const GlobalId e : wanted_by_[r]) {
      one.clear();
      record(e, one);
      out[r].push_back(static_cast<Real>(one.size()));
      out[r].insert(out[r].end(), one.begin(), one.end());
    }
  const std::vector<std::vector<Real>> in = comm_.allToAll(out);
  // Each owner sent its elements ascending; wanted_ is ascending: merge by owner.
  std::vector<std::size_t> at(in.size(), 0);
  std::vector<std::vector<Real>> records(wanted_.size());
  for (std::size_t k = 0; k < wanted_.size(); ++k) {
    const auto r = static_cast<std::size_t>(element_rank_[static_cast<std::size_t>(wanted_[k])]);
    const auto n = static_cast<std::size_t>(in[r].at(at[r]));
    records[k].assign(in[r].begin() + static_cast<std::ptrdiff_t>(at[r] + 1),
                      in[r].begin() + static_cast<std::ptrdiff_t>(at[r] + 1 + n));
    at[r] += 1 + n;
  }
  halo_s_ += since(t0);
  return records;
}

}  // namespace ejecta::parallel
