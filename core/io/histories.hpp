/// \file
/// LS-DYNA-style history files: glstat.csv (global energies), matsum.csv (per part) and
/// rcforc.csv (per contact: force on the surface, impulse, and the rigid target's motion).
#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "core/driver/solver.hpp"

namespace ejecta::io {

class HistoryWriter {
 public:
  /// resume_time: continue the files already in dir (a restart), keeping their rows up to it.
  HistoryWriter(const std::filesystem::path& dir, const std::vector<scene::Part>& parts,
                bool contacts = false, std::optional<double> resume_time = std::nullopt);
  void write(const driver::Solver& solver, const driver::Energies& e,
             const std::vector<driver::PartSums>& parts);
  void flush();

 private:
  std::ofstream glstat_, matsum_, rcforc_;
  std::vector<std::string> part_names_;
};

}  // namespace ejecta::io
