/// \file
/// One rank's part of a distributed run: the decomposition, this rank's piece as a scene of its
/// own (with the model's contact faces and ties), the node and particle halos, and a Solver on
/// that scene. The state hash, energies and part sums are collective and equal on every rank;
/// the hash is the one-rank run's, bit for bit, for any rank count (docs/scaling.md).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/driver/solver.hpp"
#include "core/io/field_output.hpp"
#include "core/io/histories.hpp"
#include "core/parallel/comm.hpp"
#include "core/parallel/decomposition.hpp"
#include "core/parallel/halo.hpp"
#include "core/parallel/rank_archive.hpp"

namespace ejecta::parallel {

/// Each contact's master faces on the whole model (global node ids), in the order the one-rank
/// run has them.
std::vector<std::vector<Index>> contactFaces(const scene::Scene& s);

/// The rank's scene: the global scene with its piece's mesh, node sets and the contacts' master
/// faces (contact_faces, one list per contact) in local indices, for a surface that changes
/// the model's elements it is made from (every node of which the piece must hold), and no
/// gauges.
scene::Scene localScene(const scene::Scene& global, const Piece& p,
                        const std::vector<std::vector<Index>>& contact_faces = {});

class DistributedSolver {
 public:
  /// Collective.
  DistributedSolver(const scene::Scene& global, const Comm& comm, driver::Backend backend,
                    int threads);

  /// Collective.
  void step() {
    solver_->step();
    followGauges();
  }
  bool done() const { return solver_->done(); }
  Real time() const { return solver_->time(); }
  std::int64_t cycle() const { return solver_->cycle(); }
  Real nextDt() const { return solver_->nextDt(); }

  /// Collective: sums over the ranks of the owned entities' energies; ratio from the sums.
  diagnostics::Energies energies() const;
  /// Collective: per part, summed over the ranks.
  std::vector<diagnostics::PartSums> partSums() const;
  /// Collective: per contact, over the ranks' slaves (rcforc, summary.json).
  std::vector<diagnostics::ContactReport> contactReports() const;
  /// Collective: the one-rank run's state hash (node x, v and element stress in global order).
  std::string stateHash() const;
  Index erodedCount() const;  ///< collective
  /// Collective: a history row of the whole model (glstat, matsum).
  io::HistoryRow historyRow() const;
  /// "element N of part 'P'" for the step's global limit.
  std::string limitingDescription() const;
  /// Collective: rank 0's `model` (a State of the whole model, from initializeState on the
  /// global scene; null on the other ranks) gets every rank's owned nodes' and elements' fields
  /// by global id, and the clock: what field output writes (gathered to one rank: its memory
  /// holds the model once more, docs/scaling.md).
  void gatherState(State* model) const;
  /// Collective: the one-rank run's restart file, written by rank 0 (any rank count reads it).
  void writeCheckpoint(const std::string& path);
  /// Collective: continues from a restart file written on any rank count (or one rank).
  /// Throws io::DeckError as Solver::readCheckpoint does.
  void readCheckpoint(const std::string& path, bool allow_changed_deck = false);

  const driver::Solver& local() const { return *solver_; }
  /// The rank's scene (its piece of the mesh, in local indices).
  const scene::Scene& rankScene() const { return local_; }
  /// This rank's share of a per-rank field snapshot: its owned elements (with their global
  /// ids) and owned particles.
  io::FieldPiece fieldPiece() const;
  const NodeHalo& halo() const { return *halo_; }
  const Piece& piece() const { return piece_; }
  const Comm& comm() const { return comm_; }

 private:
  RankLayout rankLayout() const;
  /// Per local node: 1 for a ghost that only a deformable contact surface brings (D-79).
  std::vector<std::uint8_t> contactOnlyNodes() const;
  /// Collective: the history node sets' mean motions and the gauges' samples (rank 0's; empty
  /// on the others).
  std::vector<io::NodeSetMotion> nodeSetMotions() const;
  std::vector<io::GaugeSample> gaugeSamples() const;

  const scene::Scene& global_;
  const Comm& comm_;
  Decomposition decomposition_;
  Piece piece_;
  scene::Scene local_;  ///< outlives solver_, which keeps a reference
  std::shared_ptr<NodeHalo> halo_;
  std::unique_ptr<driver::Solver> solver_;
  /// Collective: a gauge whose element converted in the last pass follows the particle its
  /// element became (born or released: parent the element) nearest its tracer, ties to the
  /// lowest id, as a one-rank run's does.
  void followGauges();

  std::vector<std::vector<scene::TieRecord>> ties_;  ///< each [[tied]]'s, on the model
  std::vector<Index> gauge_element_;          ///< per gauge: its owned element's local index, or -1
  std::vector<std::int64_t> gauge_particle_;  ///< per gauge: the particle it follows, or -1
  std::vector<char> gauge_converts_;          ///< per gauge: its element can convert
};

}  // namespace ejecta::parallel
