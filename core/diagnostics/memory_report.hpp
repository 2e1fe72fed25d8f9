/// \file
/// What the arrays hold (backends/memory_ledger.hpp), as `ejecta check` prints it: bytes per
/// element (element and node arrays), per particle (particle fields, SPH system, lists), the
/// rest, and the largest arrays by label.
#pragma once

#include <string>

#include "backends/types.hpp"

namespace ejecta::diagnostics {

/// Two lines ("  memory: ...", "  largest arrays: ..."), each ending in a newline.
std::string memoryReport(Index elements, Index particles);

/// Every array, largest first, one line each: its label, MiB, and bytes per element (element,
/// node and FEM-system arrays) or per particle (SPH arrays) — `ejecta check --memory`.
std::string memoryTable(Index elements, Index particles);

}  // namespace ejecta::diagnostics
