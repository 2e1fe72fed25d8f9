/// \file
/// Global energies, per-part sums and the state hash, read from the State and the work the
/// systems accumulated (never from a solver).
#pragma once

#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/fields/state.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::diagnostics {

/// Global energies (J). ratio = total / (initial total + external work). contact: the energy
/// the contact springs hold and their dampers dissipated (minus the work of contact forces).
struct Energies {
  Real kinetic = 0, internal = 0, hourglass = 0, viscous = 0, contact = 0, external_work = 0;
  Real conversion = 0;  ///< kinetic energy removed by FEM -> SPH conversion
  Real total = 0;
  Real ratio = 1;
};

/// Per-part sums: energies (J), momentum (kg m/s), mass (kg). Kinetic energy and momentum of a
/// part use each element's m/8 share of its nodes.
/// Eroded: the share of kinetic and internal energy the part's eroded elements hold (they keep
/// their mass; included in kinetic and internal). Converted: what conversion handed from the
/// part's elements to its particles so far (the particles' kinetic energy at birth, the
/// elements' internal energy).
struct PartSums {
  Real kinetic = 0, internal = 0, hourglass = 0, viscous = 0, conversion = 0;
  Real eroded_kinetic = 0, eroded_internal = 0;
  Real converted_kinetic = 0, converted_internal = 0;
  Real momentum[3] = {0, 0, 0};
  Real mass = 0;
  PartSums& operator+=(const PartSums& o) {
    kinetic += o.kinetic;
    internal += o.internal;
    hourglass += o.hourglass;
    viscous += o.viscous;
    conversion += o.conversion;
    eroded_kinetic += o.eroded_kinetic;
    eroded_internal += o.eroded_internal;
    converted_kinetic += o.converted_kinetic;
    converted_internal += o.converted_internal;
    for (int i = 0; i < 3; ++i) momentum[i] += o.momentum[i];
    mass += o.mass;
    return *this;
  }
};

/// Energies held outside the State's fields: hourglass and bulk-viscosity work per hexahedron
/// group (J, accumulated by the hexahedron system), contact energy and the kinetic energy of
/// free rigid targets (whose nodes carry no mass).
struct EnergySources {
  const std::vector<Real>* group_hourglass = nullptr;
  const std::vector<Real>* group_viscous = nullptr;
  const std::vector<Real>* part_conversion = nullptr;  ///< conversion energy per part
  /// Kinetic and internal energy conversion handed to particles so far, per part.
  const std::vector<Real>* part_converted_kinetic = nullptr;
  const std::vector<Real>* part_converted_internal = nullptr;
  Real contact = 0, target_kinetic = 0;
};

template <class Exec>
Energies computeEnergies(const State& s, const EnergySources& src);

/// Sums per part (indexed by part; parts without entities stay zero).
template <class Exec>
std::vector<PartSums> computePartSums(const State& s, const EnergySources& src, Index parts);

/// Hash of the final state (node x, v, element stress; particle x, v, stress): 16 hex digits.
std::string stateHash(const State& s);
/// The same hash of arrays given in that order (a distributed run's, gathered by global id).
std::string hashReals(std::initializer_list<std::pair<const Real*, std::size_t>> arrays);
/// stateHash's of arrays: node x, v and element stress in model order, the n particles' x, v,
/// stress given with their global ids `pid` in any order (hashed in id order: the storage
/// order, a re-sort or a rank's share, does not count). n = 0: no particle part.
std::string stateHashOf(std::span<const Real> x, std::span<const Real> v,
                        std::span<const Real> stress, std::span<const GlobalId> pid, const Real* px,
                        const Real* pv, const Real* ps);

/// Empty when the energies and every node's and particle's position and velocity are finite;
/// otherwise what is not ("particle 12 of part 'sand' has a non-finite velocity", "the kinetic
/// energy is inf"), the first entity found by index.
std::string nonFinite(const State& s, const Energies& e, const std::vector<scene::Part>& parts);

/// Elements eroded so far.
Index erodedCount(const HexState& h);
/// Elements converted to particles so far.
Index convertedCount(const HexState& h);

}  // namespace ejecta::diagnostics
