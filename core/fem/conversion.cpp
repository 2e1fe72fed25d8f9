/// \file
/// FEM -> SPH conversion (core/fem/conversion.hpp).
#include "core/fem/conversion.hpp"

#include <algorithm>
#include <cmath>

#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::fem {

void Conversion::setup(const scene::Scene& s, const State& st) {
  scene_ = &s;
  energy_.assign(s.parts.size(), 0.0);
  particle_ke_.assign(s.parts.size(), 0.0);
  for (const scene::Part& p : s.parts) active_ |= p.conversion.on, erodes_ |= p.erosion.on;
  if (active_) countElements(st);
}

void Conversion::countElements(const State& st) {
  const HexState& H = st.hexes;
  node_elements_.assign(static_cast<std::size_t>(st.nodes.size()), 0);
  for (Index e = 0; e < H.size(); ++e)
    if (H.status()[e] != kConverted)
      for (int I = 0; I < 8; ++I) ++node_elements_[H.connectivity()[8 * e + I]];
}

namespace {

/// Largest principal value of element e's integrated strain.
Real largestPrincipalStrain(const HexState& H, Index e) {
  math::Sym eps;
  for (int k = 0; k < 6; ++k) eps.c[k] = H.strain()[6 * e + k];
  Real lambda[3];
  math::eigenvalues(eps, lambda);
  return lambda[0];
}

/// Alive elements of the parts `wants` selects for which `fires` holds, in index order.
template <class Wants, class Fires>
std::vector<Index> aliveWhere(const HexState& H, Wants wants, Fires fires) {
  std::vector<Index> out;
  for (const HexGroup& g : H.groups()) {
    if (!wants(g.part)) continue;
    for (Index e = g.range.begin; e < g.range.end; ++e)
      if (H.status()[e] == kAlive && fires(g.part, e)) out.push_back(e);
  }
  return out;
}

}  // namespace

std::vector<Index> Conversion::due(const State& st) const {
  const HexState& H = st.hexes;
  const Real t = st.clock.time;
  return aliveWhere(
      H, [&](Index p) { return scene_->parts[p].conversion.on; },
      [&](Index p, Index e) {
        const scene::ConversionSettings& c = scene_->parts[p].conversion;
        return (c.failure_time > 0.0 && t >= c.failure_time) ||
               (c.principal_strain > 0.0 && largestPrincipalStrain(H, e) >= c.principal_strain);
      });
}

std::vector<Index> Conversion::dueForErosion(const State& st) const {
  const HexState& H = st.hexes;
  return aliveWhere(
      H, [&](Index p) { return scene_->parts[p].erosion.on; },
      [&](Index p, Index e) {
        const scene::ErosionSettings& c = scene_->parts[p].erosion;
        return (c.plastic_strain > 0.0 && H.plasticStrain()[e] >= c.plastic_strain) ||
               (c.principal_strain > 0.0 && largestPrincipalStrain(H, e) >= c.principal_strain);
      });
}

Index Conversion::particleCount(const State& st, const std::vector<Index>& elems) const {
  Index n = 0;
  for (Index e : elems) {
    const int q = scene_->parts[st.hexes.part()[e]].conversion.nq;
    n += q * q * q;
  }
  return n;
}

void Conversion::fill(const State& st, const std::vector<Index>& elems, ParticleState& P,
                      Range born) {
  const HexState& H = st.hexes;
  const auto& x = st.nodes.position();
  const auto& v = st.nodes.velocity();
  std::fill(particle_ke_.begin(), particle_ke_.end(), 0.0);
  const int hs = P.historyStride();
  Index i = born.begin;
  for (Index e : elems) {
    const Index part = H.part()[e];
    const scene::Part& pt = scene_->parts[part];
    const int q = pt.conversion.nq;
    const Real share = 1.0 / static_cast<Real>(q * q * q);
    const Real m = H.mass()[e] * share;
    const Real spacing = std::cbrt(H.initialVolume()[e] * share);
    const int mat_history = scene_->materials[pt.material].historyStride();
    for (int c = 0; c < q; ++c)
      for (int b = 0; b < q; ++b)
        for (int a = 0; a < q; ++a, ++i) {
          // Sub-cell centre in the parent's natural coordinates.
          const Real xi = -1.0 + (2.0 * a + 1.0) / q, eta = -1.0 + (2.0 * b + 1.0) / q,
                     zeta = -1.0 + (2.0 * c + 1.0) / q;
          Real N[8];
          hex8ShapeFunctions(xi, eta, zeta, N);
          for (int d = 0; d < 3; ++d) {
            Real xd = 0.0, vd = 0.0;
            for (int I = 0; I < 8; ++I) {
              const Index n = H.connectivity()[8 * e + I];
              xd += N[I] * x[3 * n + d];
              vd += N[I] * v[3 * n + d];
            }
            P.position()[3 * i + d] = xd;
            P.velocity()[3 * i + d] = vd;
            P.acceleration()[3 * i + d] = 0.0;
          }
          const Real* vp = &P.velocity()[3 * i];
          particle_ke_[part] += 0.5 * m * (vp[0] * vp[0] + vp[1] * vp[1] + vp[2] * vp[2]);
          P.mass()[i] = m;
          P.density()[i] = H.density()[e];
          P.volume()[i] = m / H.density()[e];
          P.spacing()[i] = spacing;
          // LS-DYNA's rule: CSLH x the undeformed particle spacing.
          P.initialSmoothingLength()[i] = pt.sph.cslh * spacing;
          P.smoothingLength()[i] = P.initialSmoothingLength()[i];
          P.energy()[i] = H.energy()[e];
          P.heating()[i] = 0.0;
          for (int k = 0; k < 6; ++k) P.stress()[6 * i + k] = H.stress()[6 * e + k];
          P.plasticStrain()[i] = H.plasticStrain()[e];
          P.part()[i] = part;
          P.status()[i] = 0;
          P.fixedAxes()[i] = 0;
          P.parent()[i] = -1;  // a free particle (bonded ones keep their parent)
          for (int k = 0; k < hs; ++k)
            P.history()[hs * i + k] =
                k < mat_history ? H.history()[H.historyStride() * e + k] : 0.0;
        }
  }
}

void Conversion::retire(State& st, const std::vector<Index>& elems) {
  HexState& H = st.hexes;
  auto& nm = st.nodes.mass();
  const auto& v = st.nodes.velocity();
  std::vector<Real> share_ke(energy_.size(), 0.0);
  for (Index e : elems) {
    const Real share = H.mass()[e] / 8.0;
    for (int I = 0; I < 8; ++I) {
      const Index n = H.connectivity()[8 * e + I];
      const Real* vn = &v[3 * n];
      share_ke[H.part()[e]] += 0.5 * share * (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]);
      // A node whose every element has converted keeps no mass (it no longer moves).
      nm[n] = --node_elements_[n] == 0 ? 0.0 : nm[n] - share;
    }
    H.status()[e] = kConverted;
    H.mass()[e] = 0.0;
    for (int k = 0; k < 6; ++k) H.stress()[6 * e + k] = 0.0;
  }
  for (std::size_t p = 0; p < energy_.size(); ++p) {
    const Real de = share_ke[p] - particle_ke_[p];
    energy_[p] += de;
    st.budget.conversion += de;
  }
  converted_ += static_cast<Index>(elems.size());
}

}  // namespace ejecta::fem
