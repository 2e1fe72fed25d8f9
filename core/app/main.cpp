/// \file
/// The ejecta executable.
#include <unistd.h>

#include <iostream>

#include "core/app/cli.hpp"
#include "core/parallel/comm.hpp"

int main(int argc, char** argv) {
  // MPI only when a launcher started us; then rank 0 alone speaks (the others' output would
  // repeat it) and only it writes the output folder.
  ejecta::parallel::Comm::init(&argc, &argv);
  if (!ejecta::parallel::Comm::world().root()) {
    std::ostream quiet(nullptr);
    return ejecta::app::ejectaMain(argc, argv, quiet, quiet, false);
  }
  return ejecta::app::ejectaMain(argc, argv, std::cout, std::cerr, isatty(STDOUT_FILENO) != 0);
}
