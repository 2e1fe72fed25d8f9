/// \file
/// Bonded (ghost) particles of the hybrid method (DESIGN.md 5.4): particles that ride on a
/// parent hexahedron of an adaptable or transition zone. They take their place and velocity from
/// the parent's nodes through the shape functions at their natural coordinates and their
/// density, energy, stress and sound speed from the parent's integration point; they appear in
/// the SPH sums as neighbours of free particles, and the SPH force on them goes back to the
/// parent's nodes through the same shape functions (so the power it does on the nodes is the
/// power it would do on the particle). The stress work and heating the SPH sums give them go to
/// the parent's internal energy: the pair's work is booked in full, as between two free
/// particles.
#pragma once

#include <cmath>
#include <cstdint>

#include "backends/macros.hpp"
#include "backends/view.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/sph/neighbors.hpp"

namespace ejecta::sph {

/// Per-part h bounds read by the ride: [hmin, hmax] as multiples of h0.
inline constexpr int kBondStride = 2;

/// Places the bonded particles of one parent element on it at the state's configuration: x, v by
/// the shape functions at their xi (positions x^{n+1}, velocities v^{n+1/2}, as for free
/// particles), density, volume m / rho, specific energy, stress, plastic strain and sound speed
/// from the parent, h = h0 (V / V0)^(1/3) within the part's bounds. Runs over the elements that
/// carry bonded particles (`elems`); with `all` = 0 only over those awake (some bonded particle
/// of theirs had a free neighbour at the last list build: the others are read by nobody).
struct BondedRide {
  View<const Index> elems;         ///< elements with bonded particles
  View<const std::uint8_t> awake;  ///< per element
  int all;
  View<const Index> offset, particle;  ///< element -> its bonded particles
  View<const Index> part;
  View<const Real> xi, mass, h0;
  View<Real> x, v, density, volume, energy, stress, plastic_strain, sound_speed, h;
  View<const Index> conn;
  View<const Real> node_x, node_v;
  View<const Real> e_density, e_energy, e_stress, e_plastic, e_sound, e_volume, e_volume0;
  View<const Real> bounds;  ///< kBondStride per part
  EJ_HD void operator()(Index k) const {
    const Index e = elems[k];
    if (!all && !awake[e]) return;
    Real X[3][8], U[3][8];
    for (int I = 0; I < 8; ++I) {
      const Index n = conn[8 * e + I];
      for (int a = 0; a < 3; ++a) X[a][I] = node_x[3 * n + a], U[a][I] = node_v[3 * n + a];
    }
    const Real rho = e_density[e], en = e_energy[e], ep = e_plastic[e], c = e_sound[e];
    const Real hr = std::cbrt(e_volume[e] / e_volume0[e]);
    for (Index q = offset[e]; q < offset[e + 1]; ++q) {
      const Index i = particle[q];
      Real N[8];
      fem::hex8ShapeFunctions(xi[3 * i], xi[3 * i + 1], xi[3 * i + 2], N);
      for (int a = 0; a < 3; ++a) {
        Real p = 0.0, u = 0.0;
        for (int I = 0; I < 8; ++I) p += N[I] * X[a][I], u += N[I] * U[a][I];
        x[3 * i + a] = p, v[3 * i + a] = u;
      }
      density[i] = rho;
      volume[i] = mass[i] / rho;
      energy[i] = en;
      for (int m = 0; m < 6; ++m) stress[6 * i + m] = e_stress[6 * e + m];
      plastic_strain[i] = ep;
      sound_speed[i] = c;
      const Real* b = &bounds[kBondStride * part[i]];
      const Real r = hr < b[0] ? b[0] : (hr > b[1] ? b[1] : hr);
      h[i] = r * h0[i];
    }
  }
};

/// How far a bonded particle may have moved or grown since the last list build, without riding
/// it: a bonded particle is a convex combination of its parent's nodes, so it moved no more
/// than the farthest of them; its h grows with the parent's volume, which is tested against
/// the volume at which h would have grown by a quarter skin. Reduces max |x_n - x_n^build| over
/// the nodes of bonded elements (`nodes`), or a huge value when some parent passed its volume
/// limit.
struct BondedMotion {
  View<const Index> nodes;
  View<const Real> x, x_build;  ///< 3 per node
  EJ_HD void operator()(Index k, Real& worst) const {
    const Index n = nodes[k];
    Real d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const Real d = x[3 * n + a] - x_build[3 * n + a];
      d2 += d * d;
    }
    const Real d = std::sqrt(d2);
    if (d > worst) worst = d;
  }
};

/// The bonded particles' SPH forces on the nodes, gathered per node through a node -> (particle,
/// corner) CSR (deterministic, no atomics): f_n = sum N_I(xi_j) m_j a_j over the bonded
/// particles j whose parent has node n as corner I, in the particles' global id order. a_j is
/// the SPH acceleration alone (the nodes take gravity themselves). On a rank of a distributed
/// run, entries j >= `local` are rows of other ranks' particles on its ghost elements.
struct BondedReaction {
  View<const Index> offset;  ///< nodes + 1
  View<const Index> entry;   ///< 8 j + I
  View<const Real> xi, mass, a;
  View<Real> force;  ///< 3 per node
  Index local = 0;   ///< particles; rows after them
  View<const Real> remote_xi, remote_mass, remote_a;
  EJ_HD void operator()(Index n) const {
    Real f[3] = {0, 0, 0};
    for (Index k = offset[n]; k < offset[n + 1]; ++k) {
      const Index j = entry[k] / 8;
      const int I = static_cast<int>(entry[k] % 8);
      const bool row = j >= local;
      const Index r = row ? j - local : j;
      const Real* x = row ? &remote_xi[3 * r] : &xi[3 * r];
      const Real* acc = row ? &remote_a[3 * r] : &a[3 * r];
      const Real m = row ? remote_mass[r] : mass[r];
      const Real w = m * 0.125 * (1.0 + x[0] * fem::hex8NodeNatural(I, 0)) *
                     (1.0 + x[1] * fem::hex8NodeNatural(I, 1)) *
                     (1.0 + x[2] * fem::hex8NodeNatural(I, 2));
      for (int c = 0; c < 3; ++c) f[c] += w * acc[c];
    }
    for (int c = 0; c < 3; ++c) force[3 * n + c] = f[c];
  }
};

/// The energy rate the SPH sums give the bonded particles of each element with bonded
/// particles, gathered per element through an element -> particle CSR: m_j (sigma_j : L_j / rho_j +
/// heating_j), with L_j the velocity gradient over j's list (free neighbours only). Over the step
/// the parent's specific energy grows by dt_avg times this over its mass.
struct BondedHeating {
  View<const Index> elems;         ///< elements with bonded particles
  View<const std::uint8_t> awake;  ///< per element: asleep ones get 0
  View<const Index> offset;        ///< elements + 1
  View<const Index> particle;
  View<const Real> mass, density, stress, grad_v, heating;
  View<Real> power;  ///< W per element
  EJ_HD void operator()(Index k) const {
    const Index e = elems[k];
    Real sum = 0.0;
    if (!awake[e]) {
      power[e] = 0.0;
      return;
    }
    for (Index q = offset[e]; q < offset[e + 1]; ++q) {
      const Index j = particle[q];
      const Real* s = &stress[6 * j];
      const Real* L = &grad_v[9 * j];
      // sigma : L with sigma symmetric (xx, yy, zz, xy, yz, zx).
      const Real sl = s[0] * L[0] + s[1] * L[4] + s[2] * L[8] + s[3] * (L[1] + L[3]) +
                      s[4] * (L[5] + L[7]) + s[5] * (L[6] + L[2]);
      sum += mass[j] * (sl / density[j] + heating[j]);
    }
    power[e] = sum;
  }
};

}  // namespace ejecta::sph
