/// \file
/// SIGINT / SIGTERM as a stop request: a flag set for the duration of a run (the run loop
/// finishes the cycle, writes a restart and exits 4); the old handlers come back after.
#pragma once

#include <csignal>

namespace ejecta::driver {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The signal received (0: none).
  static int received();

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

}  // namespace ejecta::driver
