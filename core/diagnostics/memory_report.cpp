/// \file
/// The memory report (see memory_report.hpp).
#include "core/diagnostics/memory_report.hpp"

#include <string_view>

#include "backends/memory_ledger.hpp"
#include "core/io/log.hpp"

namespace ejecta::diagnostics {

namespace {

/// The labels counted per element (element, node and FEM-system arrays) and per particle.
constexpr std::string_view kMeshPrefixes[] = {"ejecta::hex::", "ejecta::nodes::", "ejecta::fem::"};
constexpr std::string_view kSphPrefix = "ejecta::sph::";

}  // namespace

std::string memoryReport(Index elements, Index particles) {
  const memory::Ledger& m = memory::ledger();
  double mesh = 0.0;
  for (std::string_view p : kMeshPrefixes) mesh += double(m.bytes(p));
  const double sph = double(m.bytes(kSphPrefix)), all = double(m.bytes());
  std::string out = "  memory: " + io::fmt("%.1f", all / 1048576.0) + " MiB in arrays";
  if (elements > 0)
    out += "; " + io::fmt("%.0f", mesh / elements) + " B per element (elements and nodes)";
  if (particles > 0)
    out += "; " + io::fmt("%.0f", sph / particles) + " B per particle (fields, SPH system, lists)";
  out += "; other " + io::fmt("%.1f", (all - mesh - sph) / 1048576.0) + " MiB\n  largest arrays:";
  for (const auto& [label, b] : m.largest(4))
    out += " " + label + " " + io::fmt("%.1f", double(b) / 1048576.0) + " MiB";
  return out + "\n";
}

std::string memoryTable(Index elements, Index particles) {
  const memory::Ledger& m = memory::ledger();
  std::string out = "  arrays (largest first; B per element or per particle):\n";
  for (const auto& [label, b] : m.largest(std::size_t(-1))) {
    const std::string_view l(label);
    const bool sph = l.starts_with(kSphPrefix);
    bool mesh = false;
    for (std::string_view p : kMeshPrefixes) mesh = mesh || l.starts_with(p);
    const Index per = sph ? particles : mesh ? elements : 0;
    out += "    " + label + std::string(label.size() < 44 ? 44 - label.size() : 1, ' ') +
           io::fmt("%9.3f MiB", double(b) / 1048576.0);
    if (per > 0) out += io::fmt(" %7.1f B per ", double(b) / per) + (sph ? "particle" : "element");
    out += "\n";
  }
  return out;
}

}  // namespace ejecta::diagnostics
