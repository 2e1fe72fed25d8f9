/// \file
/// The particle halo of a distributed SPH run (DESIGN.md §4; docs/decisions.md D-64): regions
/// from a bisection of the initial particles; at every list build the owned particles that
/// left the region migrate and the ghosts (every particle within reach of an owned one) are
/// chosen anew with all their fields; every cycle the ghosts' motion after the integration and
/// their rates after the gradient pass come from their owners (non-blocking, one message per
/// neighbouring rank). The plan is rebuilt at each list build, which every rank does at the
/// same cycle (the largest motion over the ranks decides).
#pragma once

#include <vector>

#include "core/parallel/comm.hpp"
#include "core/parallel/decomposition.hpp"
#include "core/sph/particle_links.hpp"

namespace ejecta::parallel {

/// The weighted bisection of every rank's owned points (x: 3 per point; w: integer weights)
/// into `parts` regions from reductions only (D-68): collective, the same Regions on every
/// rank; each cut between distinct coordinates, splitting its region's weight in proportion to
/// the ranks on either side (to within the weight of the points at the cut's coordinate).
Regions bisectAcrossRanks(const Comm& comm, const std::vector<Real>& x,
                          const std::vector<std::int64_t>& w, int parts);

class ParticleHalo final : public sph::ParticleLinks {
 public:
  /// element_rank: every element's owner (global ids; outlives the halo): a bonded particle's
  /// owner is its parent's.
  ParticleHalo(const Comm& comm, const std::vector<int>& element_rank)
      : comm_(comm), element_rank_(element_rank) {}

  Real max(Real v) const override { return comm_.max(v); }
  void maxInPlace(Real* v, int n) const override { comm_.max(v, n); }
  void sumInPlace(Real* v, int n) const override { comm_.sum(v, n); }
  std::vector<Index> adopt(ParticleState& P, const Array<Real>& xs, const Array<Real>& hs,
                           Real skin, const sph::Mirror& mirror,
                           const sph::Periodic& periodic) override;
  void redistribute(ParticleState& P, Real skin, const sph::Mirror& mirror,
                    const sph::Periodic& periodic, const Array<Index>& work) override;
  /// Largest over mean of the ranks' pair work (1 + list length per owned particle) that
  /// makes a build bisect the regions anew, weighted by that work.
  static constexpr Real kRebalance = 1.1;
  /// Times the regions were bisected anew.
  std::int64_t rebalances() const { return rebalances_; }
  void refresh(ParticleState& P, Fields which) override {
    beginRefresh(P, which);
    finishRefresh(P);
  }
  void beginRefresh(ParticleState& P, Fields which) override;
  void finishRefresh(ParticleState& P) override;
  void carryPassengers(sph::ParticlePassengers* p) override { passengers_ = p; }
  std::vector<GlobalId> birthIds(const std::vector<GlobalId>& parents,
                                 const std::vector<Index>& counts,
                                 const std::vector<Index>& parts) override;

  void shareBonded(ParticleState& P, Index deck) override;
  /// Collective, once: this rank's ghost elements (global ids) that carry bonded particles;
  /// their owners learn who wants their records.
  void wantElements(std::vector<GlobalId> ghosts);
  const std::vector<GlobalId>& wantedElements() const override { return wanted_; }
  std::vector<std::vector<Real>> elementRecords(
      const std::function<void(GlobalId, std::vector<Real>&)>& record) override;

  /// The part of particle `gid` (every particle's, kept from the set-up).
  Index partOf(GlobalId gid) const { return part_of_[static_cast<std::size_t>(gid)]; }
  Index totalParticles() const { return static_cast<Index>(part_of_.size()); }
  /// Ghosts received per cycle's refresh; particles migrated so far.
  Index ghosts() const;
  std::int64_t migrated() const { return migrated_; }
  double haloSeconds() const { return halo_s_; }

 private:
  struct Link {
    int rank = 0;
    std::vector<Index> send, recv;  ///< local indices: owned ones sent, ghosts received
    /// The bonded ones among them (the ride's refresh; statuses change only at a release,
    /// which a new ghost choice follows).
    std::vector<Index> send_bonded, recv_bonded;
    std::vector<Real> send_buf, recv_buf;
  };
  /// Every field of the `ids` of P to `out` (values as doubles: integer fields stay below 2^53).
  static void pack(const ParticleState& P, const std::vector<Index>& ids, Fields* which,
                   std::vector<Real>& out);
  static void unpack(ParticleState& P, const std::vector<Index>& ids, Fields* which,
                     const std::vector<Real>& in);
  /// Sends each rank's buffer and receives each rank's, sizes first (collective).
  std::vector<std::vector<Real>> trade(const std::vector<std::vector<Real>>& out,
                                       const std::vector<Index>& counts_out,
                                       std::vector<Index>& counts_in, int stride) const;
  void chooseGhosts(ParticleState& P, Real skin, const sph::Mirror& mirror,
                    const sph::Periodic& periodic);
  /// Bisects the regions anew by the particles' work when the ranks' differs by more than
  /// kRebalance (collective).
  void rebalance(const ParticleState& P, const Array<Index>& work);
  /// Sorts the ghosts by part (P permuted; returns the permutation, new k is old order[k]) and
  /// makes the links: sends send[r] (owned local indices), receives recv[r] (ghosts' local
  /// indices before the sort).
  std::vector<Index> linkAndSortGhosts(ParticleState& P, std::vector<std::vector<Index>>& send,
                                       const std::vector<std::vector<Index>>& recv);

  /// The rank that owns particle i of P (every rank holding every particle): its parent's
  /// owner when bonded, else its region's at x.
  int ownerOf(std::uint8_t status, Index parent, const Real* x) const;

  const Comm& comm_;
  const std::vector<int>& element_rank_;
  std::vector<GlobalId> wanted_;                  ///< ghost elements, ascending
  std::vector<std::vector<GlobalId>> wanted_by_;  ///< per rank: owned elements it wants
  Regions regions_;
  std::vector<Index> part_of_;  ///< by global id
  std::vector<Link> links_;
  /// The refresh in flight (beginRefresh ... finishRefresh) and which fields it carries.
  PendingExchange pending_;
  Fields pending_fields_ = Fields::Motion;
  std::vector<Message> sends_, recvs_;
  sph::ParticlePassengers* passengers_ = nullptr;
  std::int64_t migrated_ = 0, rebalances_ = 0;
  double halo_s_ = 0.0;
};

}  // namespace ejecta::parallel
