/// \file
/// FEM -> SPH conversion (core/fem/conversion.hpp).
#include "core/fem/conversion.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::fem {

void Conversion::setup(const scene::Scene& s, const State& st) {
  scene_ = &s;
  energy_.assign(s.parts.size(), 0.0);
  handed_kinetic_.assign(s.parts.size(), 0.0);
  handed_internal_.assign(s.parts.size(), 0.0);
  particle_ke_.assign(s.parts.size(), 0.0);
  for (const scene::Part& p : s.parts) active_ |= p.conversion.on, erodes_ |= p.erosion.on;
  role_ = scene::elementRoles(s);
  if (active_) countElements(st);
}

namespace {

bool isBonded(scene::ElementRole r) {
  return r == scene::ElementRole::Adaptable || r == scene::ElementRole::Transition;
}

/// Host windows onto the element and node fields a conversion event reads.
struct ParentRows {
  explicit ParentRows(const State& st)
      : x(hostRead(st.nodes.position())),
        v(hostRead(st.nodes.velocity())),
        conn(hostRead(st.hexes.connectivity())),
        part(hostRead(st.hexes.part())),
        mass(hostRead(st.hexes.mass())),
        v0(hostRead(st.hexes.initialVolume())),
        vol(hostRead(st.hexes.volume())),
        rho(hostRead(st.hexes.density())),
        e(hostRead(st.hexes.energy())),
        sigma(hostRead(st.hexes.stress())),
        eps_p(hostRead(st.hexes.plasticStrain())),
        history(hostRead(st.hexes.history())),
        history_stride(st.hexes.historyStride()),
        gid(hostRead(st.hexes.globalId())) {}
  ReadMirror<Real> x, v;
  ReadMirror<Index> conn, part;
  ReadMirror<Real> mass, v0, vol, rho, e, sigma, eps_p, history;
  int history_stride;
  ReadMirror<GlobalId> gid;
};

/// Host windows onto the particle fields a conversion event writes.
struct ParticleRows {
  explicit ParticleRows(ParticleState& P)
      : x(hostEdit(P.position())),
        v(hostEdit(P.velocity())),
        a(hostEdit(P.acceleration())),
        xi(hostEdit(P.naturalCoordinates())),
        mass(hostEdit(P.mass())),
        rho(hostEdit(P.density())),
        vol(hostEdit(P.volume())),
        spacing(hostEdit(P.spacing())),
        h0(hostEdit(P.initialSmoothingLength())),
        h(hostEdit(P.smoothingLength())),
        e(hostEdit(P.energy())),
        heating(hostEdit(P.heating())),
        sigma(hostEdit(P.stress())),
        eps_p(hostEdit(P.plasticStrain())),
        history(hostEdit(P.history())),
        part(hostEdit(P.part())),
        parent(hostEdit(P.parent())),
        status(hostEdit(P.status())),
        fixed(hostEdit(P.fixedAxes())),
        shape(hostEdit(P.smoothingShape())),
        history_stride(P.historyStride()) {}
  EditMirror<Real> x, v, a, xi, mass, rho, vol, spacing, h0, h, e, heating, sigma, eps_p, history;
  EditMirror<Index> part, parent;
  EditMirror<std::uint8_t> status, fixed;
  EditMirror<Real> shape;  ///< empty: every h isotropic
  int history_stride;
};

/// Places particle i at natural coordinates xi of element e: position and velocity by the
/// shape functions (x^{n+1}, v^{n+1/2} of the nodes).
void placeOnParent(const ParentRows& H, Index e, const Real xi[3], ParticleRows& P, Index i) {
  Real N[8];
  hex8ShapeFunctions(xi[0], xi[1], xi[2], N);
  for (int d = 0; d < 3; ++d) {
    Real xd = 0.0, vd = 0.0;
    for (int I = 0; I < 8; ++I) {
      const Index n = H.conn[8 * e + I];
      xd += N[I] * H.x[3 * n + d];
      vd += N[I] * H.v[3 * n + d];
    }
    P.x[3 * i + d] = xd;
    P.v[3 * i + d] = vd;
  }
}

/// Particle i takes element e's density, energy, stress, plastic strain and material history
/// (the history slots the particle has beyond the material's are zero).
void takeMaterialPoint(const scene::Scene& sc, const ParentRows& H, Index e, ParticleRows& P,
                       Index i) {
  P.rho[i] = H.rho[e];
  P.vol[i] = P.mass[i] / H.rho[e];
  P.e[i] = H.e[e];
  for (int k = 0; k < 6; ++k) P.sigma[6 * i + k] = H.sigma[6 * e + k];
  P.eps_p[i] = H.eps_p[e];
  const int mat_history = sc.materials[sc.parts[H.part[e]].material].historyStride();
  const int hs = P.history_stride;
  for (int k = 0; k < hs; ++k)
    P.history[hs * i + k] = k < mat_history ? H.history[H.history_stride * e + k] : 0.0;
}

/// h = "auto": particle i's ellipsoidal h from element e's current shape. The element's
/// Jacobian at its centre, J = dx/dxi, maps the sub-cell lattice of the particles: its columns
/// times 2/q are the lattice's spacing vectors. The semi-axis tensor is CSLH x the left stretch
/// of that map, sqrt((2/q)^2 J J^T), scaled so that its determinant is CSLH^3 x the particle's
/// share of the element's current volume (the neighbour budget of the isotropic h of that
/// volume, `h = "current"`); for a cube deformed by F it is CSLH x the undeformed spacing x
/// the left stretch of F, the kernel stretched as the material was. The shortest semi-axis is
/// held to at least the longest over max_aspect. h0 = h = the longest, S = the tensor / h.
void autoSmoothing(const scene::Part& pt, const ParentRows& H, Index e, ParticleRows& P, Index i) {
  Real J[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int I = 0; I < 8; ++I) {
    const Index n = H.conn[8 * e + I];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) J[a][b] += 0.125 * H.x[3 * n + a] * hex8NodeNatural(I, b);
  }
  auto jj = [&](int a, int b) { return J[a][0] * J[b][0] + J[a][1] * J[b][1] + J[a][2] * J[b][2]; };
  const math::Sym B{{jj(0, 0), jj(1, 1), jj(2, 2), jj(0, 1), jj(1, 2), jj(2, 0)}};
  Real w[3], Q[3][3];
  math::symmetricEigen(B, w, Q);
  const int q = pt.conversion.nq;
  const Real share = H.vol[e] / static_cast<Real>(q * q * q);
  Real ax[3], top = 0.0, product = 1.0;
  for (int k = 0; k < 3; ++k) ax[k] = std::sqrt(std::max(w[k], 0.0)), product *= ax[k];
  const Real scale = product > 0.0 ? pt.sph.cslh * std::cbrt(share / product) : 0.0;
  for (int k = 0; k < 3; ++k) ax[k] *= scale, top = std::max(top, ax[k]);
  if (!(top > 0.0)) {  // a degenerate element: the isotropic h of its volume
    P.h0[i] = P.h[i] = pt.sph.cslh * std::cbrt(share);
    return;
  }
  for (int k = 0; k < 3; ++k) ax[k] = std::max(ax[k], top / pt.conversion.max_aspect) / top;
  const math::Sym shape = math::fromEigen(ax, Q);
  for (int k = 0; k < 6; ++k) P.shape[6 * i + k] = shape.c[k];
  P.h0[i] = P.h[i] = top;
}

Real kineticEnergy(const ParticleRows& P, Index i) {
  const Real* u = &P.v[3 * i];
  return 0.5 * P.mass[i] * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
}

/// Particle i as sub-cell (a, b, c) of q^3 of element e at the state's configuration: the
/// position and velocity by the shape functions at the sub-cell centre, the element's mass
/// share and material point; h0 = CSLH x the undeformed particle spacing (LS-DYNA's rule; the
/// part's `h` rule may take another). A
/// free particle just born, its parent the element's global id (where it came from). Returns
/// its kinetic energy.
Real fromParent(const scene::Scene& sc, const ParentRows& H, Index e, int a, int b, int c,
                ParticleRows& P, Index i) {
  const scene::Part& pt = sc.parts[H.part[e]];
  const int q = pt.conversion.nq;
  const Real share = 1.0 / static_cast<Real>(q * q * q);
  const Real spacing = std::cbrt(H.v0[e] * share);
  // Sub-cell centre in the parent's natural coordinates.
  const Real xi[3] = {-1.0 + (2.0 * a + 1.0) / q, -1.0 + (2.0 * b + 1.0) / q,
                      -1.0 + (2.0 * c + 1.0) / q};
  placeOnParent(H, e, xi, P, i);
  for (int d = 0; d < 3; ++d) {
    P.a[3 * i + d] = 0.0;
    P.xi[3 * i + d] = xi[d];
  }
  P.mass[i] = H.mass[e] * share;
  takeMaterialPoint(sc, H, e, P, i);
  P.spacing[i] = spacing;
  const Real h_spacing =
      pt.conversion.h_from_current_volume ? std::cbrt(H.vol[e] * share) : spacing;
  P.h0[i] = pt.sph.cslh * h_spacing;
  P.h[i] = P.h0[i];
  if (pt.conversion.max_aspect > 0.0) autoSmoothing(pt, H, e, P, i);
  P.heating[i] = 0.0;
  P.part[i] = H.part[e];
  P.status[i] = kParticleBorn;
  P.fixed[i] = 0;
  P.parent[i] = static_cast<Index>(H.gid[e]);
  return kineticEnergy(P, i);
}

}  // namespace

void Conversion::addBonded(State& st) const {
  // (a rank of a distributed run makes its owned elements' only)
  const Index n_owned = st.hexes.ownedCount();
  Index count = 0;
  {
    const auto part = hostRead(st.hexes.part());
    for (Index e = 0; e < n_owned; ++e)
      if (isBonded(role_[e])) {
        const int q = scene_->parts[part[e]].conversion.nq;
        count += q * q * q;
      }
  }
  if (count == 0) return;
  ParticleState& P = st.particles;
  Index i = P.append(count).begin;
  {
    const ParentRows H(st);
    ParticleRows R(P);
    for (Index e = 0; e < n_owned; ++e) {
      if (!isBonded(role_[e])) continue;
      const int q = scene_->parts[H.part[e]].conversion.nq;
      for (int c = 0; c < q; ++c)
        for (int b = 0; b < q; ++b)
          for (int a = 0; a < q; ++a, ++i) {
            fromParent(*scene_, H, e, a, b, c, R, i);
            R.status[i] = kParticleBonded;
          }
    }
  }
  P.sortByPart();
}

void Conversion::countElements(const State& st) {
  const auto status = hostRead(st.hexes.status());
  const auto conn = hostRead(st.hexes.connectivity());
  node_elements_.assign(static_cast<std::size_t>(st.nodes.size()), 0);
  for (Index e = 0; e < st.hexes.size(); ++e)
    if (status[e] != kConverted)
      for (int I = 0; I < 8; ++I) ++node_elements_[conn[8 * e + I]];
}

namespace {

/// Largest principal value of element e's integrated strain (strain: the elements' 6 per
/// element, on the host).
Real largestPrincipalStrain(const ReadMirror<Real>& strain, Index e) {
  math::Sym eps;
  for (int k = 0; k < 6; ++k) eps.c[k] = strain[6 * e + k];
  Real lambda[3];
  math::eigenvalues(eps, lambda);
  return lambda[0];
}

/// Alive elements of the parts `wants` selects for which `fires` holds, in index order.
template <class Wants, class Fires>
std::vector<Index> aliveWhere(const HexState& H, Wants wants, Fires fires) {
  const auto status = hostRead(H.status());
  std::vector<Index> out;
  for (const HexGroup& g : H.groups()) {
    if (!wants(g.part)) continue;
    for (Index e = g.range.begin; e < g.range.end; ++e)
      if (status[e] == kAlive && fires(g.part, e)) out.push_back(e);
  }
  return out;
}

}  // namespace

std::vector<Index> Conversion::due(const State& st) const {
  const HexState& H = st.hexes;
  const Real t = st.clock.time;
  const auto strain = hostRead(H.strain());
  const auto stable = hostRead(H.stableStep());
  return aliveWhere(
      H, [&](Index p) { return scene_->parts[p].conversion.on; },
      [&](Index p, Index e) {
        const scene::ElementRole r = role_[e];
        if (r != scene::ElementRole::Uncoupled && r != scene::ElementRole::Adaptable) return false;
        const scene::ConversionSettings& c = scene_->parts[p].conversion;
        return (c.failure_time > 0.0 && t >= c.failure_time) ||
               (c.principal_strain > 0.0 &&
                largestPrincipalStrain(strain, e) >= c.principal_strain) ||
               (c.min_time_step > 0.0 && stable[e] < c.min_time_step);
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
  const auto strain = hostRead(H.strain());
  const auto stable = hostRead(H.stableStep());
  const auto eps_p = hostRead(H.plasticStrain());
  return aliveWhere(
      H, [&](Index p) { return scene_->parts[p].erosion.on; },
      [&](Index p, Index e) {
        const scene::ErosionSettings& c = scene_->parts[p].erosion;
        return (c.plastic_strain > 0.0 && eps_p[e] >= c.plastic_strain) ||
               (c.principal_strain > 0.0 &&
                largestPrincipalStrain(strain, e) >= c.principal_strain) ||
               (c.min_time_step > 0.0 && stable[e] < c.min_time_step);
      });
}

std::vector<Index> Conversion::particlesPerElement(const State& st,
                                                   const std::vector<Index>& elems) const {
  const auto part = hostRead(st.hexes.part());
  std::vector<Index> n;
  for (Index e : elems) {
    const int q = scene_->parts[part[e]].conversion.nq;
    n.push_back(role_[e] == scene::ElementRole::Uncoupled ? q * q * q : 0);
  }
  return n;
}

Index Conversion::particleCount(const State& st, const std::vector<Index>& elems) const {
  const std::vector<Index> n = particlesPerElement(st, elems);
  return std::accumulate(n.begin(), n.end(), Index(0));
}

void Conversion::fill(const State& st, const std::vector<Index>& elems, ParticleState& P,
                      Range born) {
  const ParentRows H(st);
  ParticleRows R(P);
  Index i = born.begin;
  for (Index e : elems) {
    if (role_[e] != scene::ElementRole::Uncoupled) continue;
    const int q = scene_->parts[H.part[e]].conversion.nq;
    for (int c = 0; c < q; ++c)
      for (int b = 0; b < q; ++b)
        for (int a = 0; a < q; ++a, ++i)
          particle_ke_[H.part[e]] += fromParent(*scene_, H, e, a, b, c, R, i);
  }
}

Index Conversion::release(State& st, const std::vector<Index>& elems) {
  std::vector<char> converting(static_cast<std::size_t>(st.hexes.size()), 0);
  bool any = false;
  for (Index e : elems)
    if (role_[e] == scene::ElementRole::Adaptable) converting[e] = 1, any = true;
  if (!any) return 0;
  const ParentRows H(st);
  ParticleRows P(st.particles);
  Index n = 0;
  // (a rank of a distributed run frees its owned ones; the ghosts' copies are chosen anew)
  for (Index i = 0; i < st.particles.ownedCount(); ++i) {
    if (P.status[i] != kParticleBonded) continue;
    const Index e = st.hexes.localIndex(H.gid, P.parent[i]);
    if (e < 0 || !converting[e]) continue;
    // On the parent at this state (a bonded particle of a parent far from free particles is
    // not ridden each cycle): as SphSystem::ride places it.
    const Real xi[3] = {P.xi[3 * i], P.xi[3 * i + 1], P.xi[3 * i + 2]};
    placeOnParent(H, e, xi, P, i);
    takeMaterialPoint(*scene_, H, e, P, i);
    // h0 was CSLH x the undeformed spacing (the bonded particle's); `h = "current"` takes the
    // spacing of the parent's current volume instead, `h = "auto"` its ellipsoidal form.
    const scene::Part& pt = scene_->parts[H.part[e]];
    if (pt.conversion.h_from_current_volume) P.h0[i] *= std::cbrt(H.vol[e] / H.v0[e]);
    P.h[i] = P.h0[i];
    if (pt.conversion.max_aspect > 0.0) autoSmoothing(pt, H, e, P, i);
    particle_ke_[H.part[e]] += kineticEnergy(P, i);
    P.status[i] = kParticleBorn;  // (the parent stays: where it came from)
    P.a[3 * i] = P.a[3 * i + 1] = P.a[3 * i + 2] = 0.0;
    P.heating[i] = 0.0;
    ++n;
  }
  return n;
}

void Conversion::retire(State& st, const std::vector<Index>& elems) {
  HexState& H = st.hexes;
  auto nm = hostEdit(st.nodes.mass());
  const auto v = hostRead(st.nodes.velocity());
  const auto conn = hostRead(H.connectivity());
  const auto part = hostRead(H.part());
  auto mass = hostEdit(H.mass());
  const auto energy = hostRead(H.energy());
  auto status = hostEdit(H.status());
  auto sigma = hostEdit(H.stress());
  std::vector<Real> share_ke(energy_.size(), 0.0);
  Index retired = 0;
  for (Index e : elems) {
    const Real share = mass[e] / 8.0;
    // A rank's ghost elements retire too (their nodes' masses); their owners book them.
    const bool owned = e < H.ownedCount();
    retired += owned ? 1 : 0;
    // (particle_ke_ holds the new and released particles' kinetic energy of this event)
    for (int I = 0; I < 8; ++I) {
      const Index n = conn[8 * e + I];
      const Real* vn = &v[3 * n];
      if (owned) share_ke[part[e]] += 0.5 * share * (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]);
      // A node whose every element has converted keeps no mass (it no longer moves).
      nm[n] = --node_elements_[n] == 0 ? 0.0 : nm[n] - share;
    }
    status[e] = kConverted;
    if (owned) handed_internal_[part[e]] += mass[e] * energy[e];
    mass[e] = 0.0;
    for (int k = 0; k < 6; ++k) sigma[6 * e + k] = 0.0;
  }
  for (std::size_t p = 0; p < energy_.size(); ++p) {
    const Real de = share_ke[p] - particle_ke_[p];
    energy_[p] += de;
    handed_kinetic_[p] += particle_ke_[p];
    st.budget.conversion += de;
  }
  std::fill(particle_ke_.begin(), particle_ke_.end(), 0.0);
  converted_ += retired;
}

}  // namespace ejecta::fem
