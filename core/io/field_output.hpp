/// \file
/// Field output for ParaView: one HDF5 file per snapshot (fields_NNNN.h5, written to a temporary
/// name and renamed), the hexahedra's connectivity once per run (fields_mesh.h5: the mesh's
/// topology never changes, eroded and converted elements keep their cells and say so in
/// `status`), and an XDMF3 index (fields.xdmf: a Temporal collection of Spatial collections,
/// each holding a `structure` collection with one hexahedron grid per part and an `sph`
/// collection with one Polyvertex grid per part, named after the parts; each attribute carries
/// its unit as XDMF Information), rewritten atomically after every snapshot with HDF5 paths
/// relative to it. A part's grid selects its contiguous rows of the shared datasets by
/// HyperSlab (a part's hexahedra use a range of the nodes: its grid holds those points only).
/// A run killed at any point leaves an index that names only complete files.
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
  /// A part's contiguous rows of the element or particle arrays at one snapshot.
  struct Run {
    std::int64_t part = 0, begin = 0, count = 0;
  };
  struct Step {
    double time = 0;
    std::string file;
    std::uint64_t nodes = 0, elements = 0, particles = 0;
    std::vector<Run> hex_runs, sph_runs;
  };
  bool wants(const std::string& field) const;
  void writeIndex() const;
  /// The mesh's and the particles' datasets of one snapshot (counts into st).
  void writeStructure(H5File& h, const State& state, Step& st) const;
  void writeParticles(H5File& h, const State& state, Step& st) const;
  /// fields_mesh.h5: the hexahedra's connectivity (int32 where it fits).
  void writeMesh(const State& state);

  std::filesystem::path dir_;
  const scene::Scene& scene_;
  std::vector<Step> steps_;
  std::uintmax_t last_bytes_ = 0;
  bool mesh_written_ = false;
  /// Per run of the hexahedra (they never change): the first node and node count the run's
  /// cells use (its grid's points; fields_mesh.h5 stores each run's connectivity from there).
  std::vector<Run> node_slabs_;
  bool conn32_ = true;  ///< the connectivity is stored as int32
};

}  // namespace ejecta::io
