/// \file
/// The ejecta command line: run, check, --version. A library function so tests can call it.
#pragma once

#include <ostream>

namespace ejecta::app {

/// Exit codes: 0 success, 2 bad input (one message, nothing written), 3 numerical failure.
int ejectaMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err,
               bool terminal = false);

}  // namespace ejecta::app
