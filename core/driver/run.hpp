/// \file
/// The main loop of a run: cycles, histories, progress, end summary and summary.json.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>

#include "core/driver/solver.hpp"

namespace ejecta::driver {

struct RunOptions {
  std::filesystem::path out_dir;
  Backend backend = Backend::OpenMP;
  int threads = 0;        ///< 0: the OpenMP default
  bool terminal = false;  ///< status line with carriage return, throttled to 4 Hz
  bool quiet = false;     ///< no progress lines (banner and summary still go to log.txt)
  std::string restart;    ///< restart file to continue from (empty: start at t = 0)
  bool restart_changed_deck = false;  ///< accept a restart file written by a different deck
};

/// Exit code of a run stopped on request (STOP file, SIGINT, SIGTERM) after its checkpoint.
inline constexpr int kStoppedExitCode = 4;

struct RunResult {
  int exit_code = 0;  ///< 0 done, 3 numerical failure
  std::int64_t cycles = 0;
  double wall_seconds = 0;
  double ns_per_element_cycle = 0;
  Energies energies;
  std::string state_hash;
};

/// "restart_NNNN.h5": the k-th restart file of an output folder.
std::string restartFileName(std::size_t k);

/// Runs a validated scene, writing outputs into opts.out_dir (created here).
RunResult runScene(const scene::Scene& s, const RunOptions& opts, std::ostream& out,
                   std::ostream& err);

}  // namespace ejecta::driver
