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
  role_ = scene::elementRoles(s);
  if (active_) countElements(st);
}

namespace {

bool isBonded(scene::ElementRole r) {
  return r == scene::ElementRole::Adaptable || r == scene::ElementRole::Transition;
}

/// Places particle i at natural coordinates xi of element e: position and velocity by the
/// shape functions (x^{n+1}, v^{n+1/2} of the nodes).
void placeOnParent(const State& st, Index e, const Real xi[3], ParticleState& P, Index i) {
  const auto& x = st.nodes.position();
  const auto& v = st.nodes.velocity();
  const auto& conn = st.hexes.connectivity();
  Real N[8];
  hex8ShapeFunctions(xi[0], xi[1], xi[2], N);
  for (int d = 0; d < 3; ++d) {
    Real xd = 0.0, vd = 0.0;
    for (int I = 0; I < 8; ++I) {
      const Index n = conn[8 * e + I];
      xd += N[I] * x[3 * n + d];
      vd += N[I] * v[3 * n + d];
    }
    P.position()[3 * i + d] = xd;
    P.velocity()[3 * i + d] = vd;
  }
}

/// Particle i as sub-cell (a, b, c) of q^3 of element e at the state's configuration: the
/// position and velocity by the shape functions at the sub-cell centre, the element's mass
/// share, density, energy, stress, plastic strain and material history; h0 = CSLH x the
/// undeformed particle spacing (LS-DYNA's rule). A free particle just born (no parent).
/// Returns its kinetic energy.
Real fromParent(const scene::Scene& sc, const State& st, Index e, int a, int b, int c,
                ParticleState& P, Index i) {
  const HexState& H = st.hexes;
  const scene::Part& pt = sc.parts[H.part()[e]];
  const int q = pt.conversion.nq;
  const Real share = 1.0 / static_cast<Real>(q * q * q);
  const Real m = H.mass()[e] * share;
  const Real spacing = std::cbrt(H.initialVolume()[e] * share);
  const int mat_history = sc.materials[pt.material].historyStride();
  const int hs = P.historyStride();
  // Sub-cell centre in the parent's natural coordinates.
  const Real xi[3] = {-1.0 + (2.0 * a + 1.0) / q, -1.0 + (2.0 * b + 1.0) / q,
                      -1.0 + (2.0 * c + 1.0) / q};
  placeOnParent(st, e, xi, P, i);
  for (int d = 0; d < 3; ++d) {
    P.acceleration()[3 * i + d] = 0.0;
    P.naturalCoordinates()[3 * i + d] = xi[d];
  }
  const Real* u = &P.velocity()[3 * i];
  P.mass()[i] = m;
  P.density()[i] = H.density()[e];
  P.volume()[i] = m / H.density()[e];
  P.spacing()[i] = spacing;
  const Real h_spacing =
      pt.conversion.h_from_current_volume ? std::cbrt(H.volume()[e] * share) : spacing;
  P.initialSmoothingLength()[i] = pt.sph.cslh * h_spacing;
  P.smoothingLength()[i] = P.initialSmoothingLength()[i];
  P.energy()[i] = H.energy()[e];
  P.heating()[i] = 0.0;
  for (int k = 0; k < 6; ++k) P.stress()[6 * i + k] = H.stress()[6 * e + k];
  P.plasticStrain()[i] = H.plasticStrain()[e];
  P.part()[i] = H.part()[e];
  P.status()[i] = kParticleBorn;
  P.fixedAxes()[i] = 0;
  P.parent()[i] = -1;
  for (int k = 0; k < hs; ++k)
    P.history()[hs * i + k] = k < mat_history ? H.history()[H.historyStride() * e + k] : 0.0;
  return 0.5 * m * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
}

}  // namespace

void Conversion::addBonded(State& st) const {
  const HexState& H = st.hexes;
  Index count = 0;
  for (Index e = 0; e < H.size(); ++e)
    if (isBonded(role_[e])) {
      const int q = scene_->parts[H.part()[e]].conversion.nq;
      count += q * q * q;
    }
  if (count == 0) return;
  ParticleState& P = st.particles;
  Index i = P.append(count).begin;
  for (Index e = 0; e < H.size(); ++e) {
    if (!isBonded(role_[e])) continue;
    const int q = scene_->parts[H.part()[e]].conversion.nq;
    for (int c = 0; c < q; ++c)
      for (int b = 0; b < q; ++b)
        for (int a = 0; a < q; ++a, ++i) {
          fromParent(*scene_, st, e, a, b, c, P, i);
          P.status()[i] = kParticleBonded;
          P.parent()[i] = e;
        }
  }
  P.sortByPart();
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
        const scene::ElementRole r = role_[e];
        if (r != scene::ElementRole::Uncoupled && r != scene::ElementRole::Adaptable) return false;
        const scene::ConversionSettings& c = scene_->parts[p].conversion;
        return (c.failure_time > 0.0 && t >= c.failure_time) ||
               (c.principal_strain > 0.0 && largestPrincipalStrain(H, e) >= c.principal_strain) ||
               (c.min_time_step > 0.0 && H.stableStep()[e] < c.min_time_step);
      });
}

std::vector<Index> Conversion::convertible(const State& st) const {
  return aliveWhere(
      st.hexes, [&](Index p) { return scene_->parts[p].conversion.on; },
      [&](Index, Index e) {
        return role_[e] == scene::ElementRole::Uncoupled ||
               role_[e] == scene::ElementRole::Adaptable;
      });
}

std::vector<Index> Conversion::dueForErosion(const State& st) const {
  const HexState& H = st.hexes;
  return aliveWhere(
      H, [&](Index p) { return scene_->parts[p].erosion.on; },
      [&](Index p, Index e) {
        const scene::ErosionSettings& c = scene_->parts[p].erosion;
        return (c.plastic_strain > 0.0 && H.plasticStrain()[e] >= c.plastic_strain) ||
               (c.principal_strain > 0.0 && largestPrincipalStrain(H, e) >= c.principal_strain) ||
               (c.min_time_step > 0.0 && H.stableStep()[e] < c.min_time_step);
      });
}

Index Conversion::particleCount(const State& st, const std::vector<Index>& elems) const {
  Index n = 0;
  for (Index e : elems) {
    if (role_[e] != scene::ElementRole::Uncoupled) continue;
    const int q = scene_->parts[st.hexes.part()[e]].conversion.nq;
    n += q * q * q;
  }
  return n;
}

void Conversion::fill(const State& st, const std::vector<Index>& elems, ParticleState& P,
                      Range born) {
  const HexState& H = st.hexes;
  Index i = born.begin;
  for (Index e : elems) {
    if (role_[e] != scene::ElementRole::Uncoupled) continue;
    const int q = scene_->parts[H.part()[e]].conversion.nq;
    for (int c = 0; c < q; ++c)
      for (int b = 0; b < q; ++b)
        for (int a = 0; a < q; ++a, ++i)
          particle_ke_[H.part()[e]] += fromParent(*scene_, st, e, a, b, c, P, i);
  }
}

Index Conversion::release(State& st, const std::vector<Index>& elems) {
  ParticleState& P = st.particles;
  const HexState& H = st.hexes;
  std::vector<char> converting(static_cast<std::size_t>(H.size()), 0);
  bool any = false;
  for (Index e : elems)
    if (role_[e] == scene::ElementRole::Adaptable) converting[e] = 1, any = true;
  if (!any) return 0;
  const int hs = P.historyStride();
  Index n = 0;
  for (Index i = 0; i < P.size(); ++i) {
    const Index e = P.parent()[i];
    if (P.status()[i] != kParticleBonded || !converting[e]) continue;
    // On the parent at this state (a bonded particle of a parent far from free particles is
    // not ridden each cycle): as SphSystem::ride places it.
    const Real xi[3] = {P.naturalCoordinates()[3 * i], P.naturalCoordinates()[3 * i + 1],
                        P.naturalCoordinates()[3 * i + 2]};
    placeOnParent(st, e, xi, P, i);
    P.density()[i] = H.density()[e];
    P.volume()[i] = P.mass()[i] / H.density()[e];
    P.energy()[i] = H.energy()[e];
    for (int k = 0; k < 6; ++k) P.stress()[6 * i + k] = H.stress()[6 * e + k];
    P.plasticStrain()[i] = H.plasticStrain()[e];
    // h0 was CSLH x the undeformed spacing (the bonded particle's); `h = "current"` takes the
    // spacing of the parent's current volume instead.
    const scene::Part& pt = scene_->parts[H.part()[e]];
    if (pt.conversion.h_from_current_volume)
      P.initialSmoothingLength()[i] *= std::cbrt(H.volume()[e] / H.initialVolume()[e]);
    P.smoothingLength()[i] = P.initialSmoothingLength()[i];
    const Real* u = &P.velocity()[3 * i];
    particle_ke_[H.part()[e]] += 0.5 * P.mass()[i] * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const int mat_history = scene_->materials[scene_->parts[H.part()[e]].material].historyStride();
    for (int k = 0; k < hs; ++k)
      P.history()[hs * i + k] = k < mat_history ? H.history()[H.historyStride() * e + k] : 0.0;
    P.status()[i] = kParticleBorn;
    P.parent()[i] = -1;
    P.acceleration()[3 * i] = P.acceleration()[3 * i + 1] = P.acceleration()[3 * i + 2] = 0.0;
    P.heating()[i] = 0.0;
    ++n;
  }
  return n;
}

void Conversion::retire(State& st, const std::vector<Index>& elems) {
  HexState& H = st.hexes;
  auto& nm = st.nodes.mass();
  const auto& v = st.nodes.velocity();
  std::vector<Real> share_ke(energy_.size(), 0.0);
  for (Index e : elems) {
    const Real share = H.mass()[e] / 8.0;
    // (particle_ke_ holds the new and released particles' kinetic energy of this event)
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
  std::fill(particle_ke_.begin(), particle_ke_.end(), 0.0);
  converted_ += static_cast<Index>(elems.size());
}

}  // namespace ejecta::fem
