/// \file
/// COR probes: tagging at t = 0, sampling every cycle.
#include "core/contact/cor_probe.hpp"

#include <algorithm>
#include <map>

namespace ejecta::contact {

void CorProbes::setup(const scene::Scene& s, const ParticleState& particles) {
  for (const scene::CorProbe& p : s.cor_probes) {
    CorProbeState st;
    st.name = p.name;
    for (int a = 0; a < 3; ++a) st.normal[a] = p.normal[a];
    const auto x = hostRead(particles.position());
    const auto id = hostRead(particles.globalId());
    for (Index i = 0; i < particles.size(); ++i) {
      bool in = true;
      for (int a = 0; a < 3; ++a) in &= x[3 * i + a] >= p.lo[a] && x[3 * i + a] <= p.hi[a];
      if (in) st.ids.push_back(id[i]);
    }
    probes_.push_back(std::move(st));
  }
}

void CorProbes::sample(const ParticleState& particles) {
  if (probes_.empty()) return;
  if (index_stale_) {  // particles were permuted: find the tagged ones again
    std::map<GlobalId, Index> where;
    const auto gid = hostRead(particles.globalId());
    for (Index i = 0; i < particles.size(); ++i) where[gid[i]] = i;
    for (CorProbeState& p : probes_) {
      p.index.clear();
      for (GlobalId id : p.ids) p.index.push_back(where.at(id));
    }
    index_stale_ = false;
  }
  const auto v = hostRead(particles.velocity());
  for (CorProbeState& p : probes_) {
    Real vn = 0.0;
    for (Index i : p.index) {
      for (int a = 0; a < 3; ++a) vn += v[3 * i + a] * p.normal[a];
    }
    vn /= static_cast<Real>(p.ids.size());
    // Inbound: the most negative mean normal velocity; rebound: the latest (damped contact
    // pulls while the slaves leave, so the peak outward velocity overstates the rebound).
    p.inbound = std::min(p.inbound, vn);
    p.rebound = vn;
  }
}

}  // namespace ejecta::contact
