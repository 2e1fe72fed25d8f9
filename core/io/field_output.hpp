/// \file
/// Field output for ParaView: one HDF5 file per snapshot (fields_NNNN.h5, written to a temporary
/// name and renamed) and an XDMF3 index (fields.xdmf: a Temporal collection of Spatial
/// collections holding a `structure` hexahedron grid and an `sph` Polyvertex grid), rewritten
/// atomically after every snapshot with HDF5 paths relative to it. A run killed at any point
/// leaves an index that names only complete files.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/fields/state.hpp"
#include "core/io/h5.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::io {

class FieldWriter {
 public:
  /// resume_time: continue a series already in dir (a restart): snapshots up to it are kept
  /// in the index, later ones are replaced.
  FieldWriter(const std::filesystem::path& dir, const scene::Scene& s,
              std::optional<double> resume_time = std::nullopt);
  /// Writes the state as the next snapshot and rewrites the index.
  void write(const State& state);
  /// Snapshots written so far.
  std::size_t count() const { return steps_.size(); }
  /// Bytes of the last snapshot file.
  std::uintmax_t lastBytes() const { return last_bytes_; }

 private:
  struct Step {
    double time = 0;
    std::string file;
    std::uint64_t nodes = 0, elements = 0, particles = 0;
  };
  bool wants(const std::string& field) const;
  void writeIndex() const;
  /// The mesh's and the particles' datasets of one snapshot (counts into st).
  void writeStructure(H5File& h, const State& state, Step& st) const;
  void writeParticles(H5File& h, const State& state, Step& st) const;

  std::filesystem::path dir_;
  const scene::Scene& scene_;
  std::vector<Step> steps_;
  std::uintmax_t last_bytes_ = 0;
};

}  // namespace ejecta::io
