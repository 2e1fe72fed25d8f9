/// \file
/// Restart archives of a distributed run in the one-rank layout (D-57): the same visitor
/// interface as io::CheckpointWriter / CheckpointReader, driven by the solver's own archive().
/// Node, element and particle arrays ("nodes/...", "hexes/...", "particles/...",
/// "contact/node_force") travel by global id; contact's other arrays ("contact/...") are the
/// model's already (the contact system lays them out, D-69): rank 0's are written, every rank
/// reads them whole. The writer gathers
/// every rank's owned rows to rank 0, which writes the model's array (connectivity in global
/// node ids); the reader gives each rank its piece's rows (owned and ghost). The per-group work
/// sums become per-part sums (a one-rank run has one group per part); the step's limiting
/// element is written by global id. So a restart written on any rank count is the one-rank
/// run's file, and continues on any rank count bit for bit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "backends/array.hpp"
#include "core/fields/state.hpp"
#include "core/io/h5.hpp"
#include "core/parallel/comm.hpp"
#include "core/parallel/decomposition.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::parallel {

/// What both directions need to map a rank's rows to the model's.
struct RankLayout {
  const Comm* comm = nullptr;
  const Piece* piece = nullptr;
  const HexState* hexes = nullptr;  ///< the rank's elements (groups, parts)
  Index model_nodes = 0, model_elements = 0;
  /// The parts with elements in the model, ascending: the one-rank run's groups.
  std::vector<Index> model_group_parts;
  /// The global id of the element limiting the step (-1: none).
  GlobalId limiting = -1;
  /// SPH (D-64): the rank's particles (owned first), the model's count, the global id of the
  /// particle limiting the step (-1: none). Particle arrays ("particles/...", the lists' build
  /// positions "neighbors/x_build", "neighbors/h_build") travel by global id; every rank reads
  /// every row and the SPH restore keeps its share.
  const ParticleState* particles = nullptr;
  Index model_particles = 0;
  GlobalId limiting_particle = -1;
};

class RankArchiveWriter {
 public:
  static constexpr bool kReads = false;
  /// h: the file on rank 0, null on the others.
  RankArchiveWriter(RankLayout layout, io::H5File* h) : l_(std::move(layout)), h_(h) {}

  template <class T, class S>
  void operator()(const std::string& name, const Array<T, S>& a) {
    const auto m = hostRead(a);
    std::vector<Real> v(m.begin(), m.end());
    const std::vector<Real> model = gather(name, v);
    if (!h_) return;
    std::vector<T> typed(model.begin(), model.end());
    h_->write("/" + name, typed.data(), {static_cast<std::uint64_t>(typed.size())});
  }
  void vector(const std::string& name, const std::vector<Real>& v);
  void scalar(const std::string& name, const Real& v);
  void scalar(const std::string& name, const std::int64_t& v);
  void scalar(const std::string& name, const Index& v);
  void scalar(const std::string& name, const bool& v);

 private:
  /// The model's array of an entity array (collective; the result on rank 0 only).
  std::vector<Real> gather(const std::string& name, const std::vector<Real>& local) const;
  RankLayout l_;
  io::H5File* h_;
};

class RankArchiveReader {
 public:
  static constexpr bool kReads = true;
  RankArchiveReader(RankLayout layout, const io::H5File& h) : l_(std::move(layout)), h_(h) {}

  template <class T, class S>
  void operator()(const std::string& name, Array<T, S>& a) {
    const std::vector<Real> mine = rows(name, h_.readDouble("/" + name));
    a.resize(static_cast<Index>(mine.size()));
    auto m = hostEdit(a);
    for (std::size_t k = 0; k < mine.size(); ++k)
      m[static_cast<Index>(k)] = static_cast<T>(mine[k]);
  }
  void vector(const std::string& name, std::vector<Real>& v);
  void scalar(const std::string& name, Real& v);
  void scalar(const std::string& name, std::int64_t& v) {
    v = h_.attributeInt64(name);
    if (name == "conversion/elements" && !l_.comm->root()) v = 0;  // rank 0 carries the count
  }
  void scalar(const std::string& name, Index& v);
  void scalar(const std::string& name, bool& v) { v = h_.attributeInt64(name) != 0; }

  /// Global id of the limiting element the file names (-1: none), after the archive is read.
  GlobalId limiting() const { return limiting_; }
  /// Global id of the limiting particle it names (-1: none).
  GlobalId limitingParticle() const { return limiting_particle_; }
  Index modelParticles() const { return l_.model_particles; }

 private:
  /// This rank's rows of a model array.
  std::vector<Real> rows(const std::string& name, const std::vector<Real>& model) const;
  RankLayout l_;
  const io::H5File& h_;
  GlobalId limiting_ = -1, limiting_particle_ = -1;
  Index limit_kind_ = 0;
};

}  // namespace ejecta::parallel
