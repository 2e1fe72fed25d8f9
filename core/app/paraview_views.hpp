/// \file
/// `ejecta paraview OUT`: PNG views and a ParaView state file of a run's last snapshot.
#pragma once

#include <filesystem>
#include <ostream>

namespace ejecta::app {

/// Renders the standard views of dir's field output with pvpython (xvfb-run without a
/// display): view_structure.png, view_particles.png, view_section.png and views.pvsm. Returns
/// 0, 2 for a folder without fields.xdmf, 1 without pvpython or when it fails (nothing
/// written then but its log).
int paraviewViews(const std::filesystem::path& dir, std::ostream& out, std::ostream& err);

}  // namespace ejecta::app
