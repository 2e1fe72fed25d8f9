/// \file
/// COR probes: tagging at t = 0, sampling every cycle.
#include "core/contact/cor_probe.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

namespace ejecta::contact {

void CorProbes::setup(const scene::Scene& s, const ParticleState& particles,
                      const ContactLinks* links) {
  links_ = links;
  for (const scene::CorProbe& p : s.cor_probes) {
    CorProbeState st;
    st.name = p.name;
    for (int a = 0; a < 3; ++a) st.normal[a] = p.normal[a];
    const auto x = hostRead(particles.position());
    const auto id = hostRead(particles.globalId());
    for (Index i = 0; i < particles.ownedCount(); ++i) {
      bool in = true;
      for (int a = 0; a < 3; ++a) in &= x[3 * i + a] >= p.lo[a] && x[3 * i + a] <= p.hi[a];
      if (in) st.ids.push_back(id[i]);
    }
    if (links_) {  // every rank's tags, by id
      std::vector<Real> mine(st.ids.begin(), st.ids.end());
      const std::vector<Real> all = links_->allGather(mine);
      st.ids.assign(all.begin(), all.end());
      std::sort(st.ids.begin(), st.ids.end());
    }
    probes_.push_back(std::move(st));
  }
}

void CorProbes::sample(const ParticleState& particles) {
  if (probes_.empty()) return;
  if (index_stale_) {  // particles were permuted: find the tagged ones again
    std::map<GlobalId, Index> where;
    const auto gid = hostRead(particles.globalId());
    for (Index i = 0; i < particles.ownedCount(); ++i) where[gid[i]] = i;
    for (CorProbeState& p : probes_) {
      p.index.clear();
      for (GlobalId id : p.ids) {
        const auto it = where.find(id);
        if (it != where.end())
          p.index.push_back(it->second);  // on ranks: the owned ones
        else if (!links_)
          throw std::logic_error("COR probe: tagged particle " + std::to_string(id) + " is gone");
      }
    }
    index_stale_ = false;
  }
  const auto v = hostRead(particles.velocity());
  std::vector<Real> sums;
  for (const CorProbeState& p : probes_) {
    Real vn = 0.0;
    for (Index i : p.index) {
      for (int a = 0; a < 3; ++a) vn += v[3 * i + a] * p.normal[a];
    }
    sums.push_back(vn);
  }
  if (links_) links_->sumInPlace(sums.data(), static_cast<int>(sums.size()));
  for (std::size_t k = 0; k < probes_.size(); ++k) {
    CorProbeState& p = probes_[k];
    const Real vn = sums[k] / static_cast<Real>(p.ids.size());
    // Inbound: the most negative mean normal velocity; rebound: the latest (damped contact
    // pulls while the slaves leave, so the peak outward velocity overstates the rebound).
    p.inbound = std::min(p.inbound, vn);
    p.rebound = vn;
  }
}

}  // namespace ejecta::contact
