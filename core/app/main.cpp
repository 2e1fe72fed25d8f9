/// \file
/// The ejecta executable.
#include <unistd.h>

#include <iostream>

#include "core/app/cli.hpp"

int main(int argc, char** argv) {
  return ejecta::app::ejectaMain(argc, argv, std::cout, std::cerr, isatty(STDOUT_FILENO) != 0);
}
