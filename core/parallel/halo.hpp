/// \file
/// The node halo of a distributed hexahedron run (DESIGN.md §4): a plan built once per
/// decomposition (which owned nodes go to which rank, which ghosts come from which), executed
/// after every node update with non-blocking sends and receives; and the step's min-loc over
/// the ranks. Ghost elements are computed on every rank that holds them, from ghost nodes that
/// carry their owners' bits, so they need no messages of their own.
#pragma once

#include <memory>
#include <vector>

#include "core/driver/rank_links.hpp"
#include "core/parallel/comm.hpp"
#include "core/parallel/decomposition.hpp"
#include "core/parallel/particle_halo.hpp"

namespace ejecta::parallel {

class NodeHalo final : public driver::RankLinks, public contact::ContactLinks, public ModelSums {
 public:
  /// The plan for this rank's piece (collective: every rank asks the owners of its ghosts).
  /// contact_only: per local node, 1 for a ghost only a deformable contact surface brings;
  /// those travel only once wantMasterNodes asks for them (D-79; empty: none).
  NodeHalo(const Comm& comm, const Decomposition& d, const Piece& p,
           std::vector<std::uint8_t> contact_only = {});

  void updateGhostNodes(NodeState& nodes) override;
  void beginGhostNodes(NodeState& nodes) override;
  void finishGhostNodes(NodeState& nodes) override;
  void updateGhostMasses(NodeState& nodes) override;
  void reduceStep(driver::StepLimit& limit, const State& st) override;
  sph::ParticleLinks* particleLinks() override { return particles_.get(); }
  contact::ContactLinks* contactLinks() override { return this; }
  const ModelSums* modelSums() const override { return this; }
  Real inIdOrder(const std::vector<std::pair<GlobalId, Real>>& mine) const override;

  // contact::ContactLinks
  int ranks() const override { return comm_.size(); }
  int rank() const override { return comm_.rank(); }
  void maxInPlace(Real* v, int n) const override { comm_.max(v, n); }
  void sumInPlace(Real* v, int n) const override { comm_.sum(v, n); }
  std::vector<Real> allGather(const std::vector<Real>& mine) const override {
    return comm_.allGather(mine);
  }
  std::vector<std::vector<Real>> trade(const std::vector<std::vector<Real>>& send) const override {
    return comm_.allToAll(send);
  }
  int nodeOwner(Index node) const override { return node_owner_[static_cast<std::size_t>(node)]; }
  GlobalId nodeId(Index node) const override { return node_id_[static_cast<std::size_t>(node)]; }
  const GlobalId* nodeIds() const override { return node_id_.data(); }
  void wantMasterNodes(const std::vector<Index>& wanted, NodeState& nodes) override;
  /// A run with particles: their halo (element_rank: the decomposition's, outliving it).
  void addParticles(const std::vector<int>& element_rank) {
    particles_ = std::make_unique<ParticleHalo>(comm_, element_rank);
  }
  const ParticleHalo* particles() const { return particles_.get(); }
  ParticleHalo* particles() { return particles_.get(); }

  /// Global id of the element limiting the step (-1: none), after the last reduceStep.
  GlobalId limitingElement() const { return limiting_; }
  /// Global id of the particle limiting it (-1: none; then limitingElement() says).
  GlobalId limitingParticle() const { return limiting_particle_; }
  void setLimitingElement(GlobalId e) { limiting_ = e; }  ///< a restart's
  void setLimitingParticle(GlobalId p) { limiting_particle_ = p; }
  /// Wall time spent in the halo exchange (packing, posting, waiting for what has not arrived
  /// by the time it is needed, unpacking) and in the step reduction so far (s).
  double haloSeconds() const { return halo_s_; }
  double reduceSeconds() const { return reduce_s_; }
  /// Ranks this one exchanges nodes with, nodes it sends and receives per cycle.
  int links() const { return static_cast<int>(links_.size()); }
  Index sentNodes() const;
  Index receivedNodes() const;
  /// Ghost nodes only contact brings (D-79), and those of them travelling now.
  Index contactOnlyGhosts() const;
  Index contactNodesReceived() const;

 private:
  struct Link {
    int rank = 0;
    std::vector<Index> send, recv;  ///< local node indices: owned ones sent, ghosts received
    std::vector<Real> send_buf, recv_buf;
  };
  /// One rank's share of the plan: owned nodes sent to it, ghosts received from it.
  struct Lists {
    std::vector<Index> send, recv;
  };
  /// links_ anew from the fixed lists and the contact ones, rank by rank.
  void joinLists();
  /// Owned local indices of the global ids a rank asked for (in its order).
  std::vector<Index> ownedIndices(const std::vector<std::int64_t>& ids, int from) const;
  const Comm& comm_;
  Index owned_nodes_ = 0;
  std::vector<std::uint8_t> contact_only_;
  std::vector<Lists> fixed_, contact_;  ///< per rank: every cycle / while contact wants them
  std::vector<int> node_owner_;         ///< per local node
  std::vector<GlobalId> node_id_;       ///< per local node
  std::vector<Link> links_;
  std::vector<Message> sends_, recvs_;  ///< into links_' buffers, built with the plan
  PendingExchange pending_;             ///< the ghost nodes' motion in flight
  GlobalId limiting_ = -1, limiting_particle_ = -1;
  GlobalId elements_ = 0;  ///< in the model: particles' ids in the step's min-loc come after
  std::unique_ptr<ParticleHalo> particles_;
  double halo_s_ = 0.0, reduce_s_ = 0.0;
};

}  // namespace ejecta::parallel
