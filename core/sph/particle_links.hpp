/// \file
/// What the SPH system asks of the other ranks of a distributed run (core/parallel/
/// particle_halo.hpp): ownership by region, the ghost particles within reach of the owned ones,
/// their fields from their owners, and the largest motion over every rank. A one-rank run has
/// none, and the system skips every call.
#pragma once

#include <functional>
#include <vector>

#include "core/fields/particle_state.hpp"
#include "kernels/sph/neighbors.hpp"

namespace ejecta::sph {

/// Per-particle records another system keeps outside the ParticleState (contact's held
/// springs, keyed by global id): what leaves with an owned particle that changes owner.
class ParticlePassengers {
 public:
  virtual ~ParticlePassengers() = default;
  /// Values per particle.
  virtual int passengerStride() const = 0;
  /// The records of owned particles `ids` (local indices), stride() each, appended to out.
  virtual void packPassengers(const std::vector<Index>& ids, std::vector<Real>& out) const = 0;
  /// Records that arrived with particles `gids` (global ids), stride() each.
  virtual void passengersArrived(const std::vector<GlobalId>& gids,
                                 const std::vector<Real>& in) = 0;
};

class ParticleLinks {
 public:
  virtual ~ParticleLinks() = default;
  /// The largest of every rank's v; in place, element by element; sums in place (rank order).
  virtual Real max(Real v) const = 0;
  virtual void maxInPlace(Real* v, int n) const = 0;
  virtual void sumInPlace(Real* v, int n) const = 0;
  /// When every rank holds every particle (set-up; a restart): keeps this rank's share, with no
  /// message: the owned particles, those of its region of a bisection of the positions `xs`,
  /// then the ghosts (redistribute's choice, made with xs and smoothing lengths `hs`: the
  /// positions of the lists' build). Returns the kept particles' old indices in their new order.
  virtual std::vector<Index> adopt(ParticleState& P, const Array<Real>& xs, const Array<Real>& hs,
                                   Real skin, const Mirror& mirror, const Periodic& periodic) = 0;
  /// At a list build: owned particles that have left this rank's region go to their new owners
  /// (every field); then the ghosts are chosen anew, every particle of another rank that may be
  /// within reach of an owned one (|x_i - x_j| < h_i + h_j + skin, mirror and periodic images
  /// included),
  /// with every field from its owner. Owned particles first (by part, then global id), ghosts
  /// after (by part).
  /// `work`: each particle's list length at the build before (its pair work); when the ranks'
  /// work differs by more than kRebalance, the regions are bisected anew by it first.
  virtual void redistribute(ParticleState& P, Real skin, const Mirror& mirror,
                            const Periodic& periodic, const Array<Index>& work) = 0;
  /// Ghost fields a cycle changes on their owners: Motion (position, velocity, internal
  /// energy, after the integration), Rates (what the gradient pass writes: velocity gradient,
  /// gradient correction, summed density), Status (after the owners mark dead particles at a
  /// list build). The material pass is recomputed on the ghosts from these, bit for bit as on
  /// their owners.
  /// Ride (what the ride onto the parents writes: position, velocity, density, volume,
  /// energy, stress, plastic strain, sound speed, h), of the bonded ghosts alone.
  enum class Fields { Motion, Rates, Status, Ride };
  virtual void refresh(ParticleState& P, Fields which) = 0;
  /// The same refresh in two halves, so that work that reads no ghost's `which` fields runs
  /// while the messages travel: beginRefresh posts them, finishRefresh (a no-op when none is
  /// in flight) writes the ghosts. One at a time; the population must not change in between.
  virtual void beginRefresh(ParticleState& P, Fields which) = 0;
  virtual void finishRefresh(ParticleState& P) = 0;
  /// Births (collective): each of this rank's parents (global element ids, ascending) makes
  /// counts[k] particles of part parts[k]. Returns the global id of each one's first: the
  /// model's particle count so far plus the particles of the parents of lower id on every rank
  /// (the one-rank run's birth order).
  virtual std::vector<GlobalId> birthIds(const std::vector<GlobalId>& parents,
                                         const std::vector<Index>& counts,
                                         const std::vector<Index>& parts) = 0;
  /// Records that travel with migrating particles (null: none); the caller keeps it alive.
  virtual void carryPassengers(ParticlePassengers* p) = 0;

  // Bonded particles (D-72). A bonded particle is owned by its parent element's owner and
  // never migrates by region.
  /// Set-up (collective): each rank made the bonded particles of its owned elements after the
  /// `deck` particles of the deck (which every rank holds). Afterwards every rank holds every
  /// particle, the bonded ones with the model's ids (after the deck's, by parent, a parent's in
  /// the order made, as one rank numbers them), sorted by part: what adopt() shares out.
  virtual void shareBonded(ParticleState& P, Index deck) = 0;
  /// The ghost elements (global ids, ascending) whose owners send them records in
  /// elementRecords(): the rank's ghost elements that carry bonded particles.
  virtual const std::vector<GlobalId>& wantedElements() const = 0;
  /// Collective: record(gid, out) appends owned element gid's record to out, for each owned
  /// element another rank wants; returns the record of each wanted element, in
  /// wantedElements() order.
  virtual std::vector<std::vector<Real>> elementRecords(
      const std::function<void(GlobalId, std::vector<Real>&)>& record) = 0;
};

}  // namespace ejecta::sph
