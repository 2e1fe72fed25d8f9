/// \file
/// CSV history writers. Numbers are written with 17 significant digits (round-trip exact).
#include "core/io/histories.hpp"

#include <iomanip>

namespace ejecta::io {

HistoryWriter::HistoryWriter(const std::filesystem::path& dir,
                             const std::vector<scene::Part>& parts)
    : glstat_(dir / "glstat.csv"), matsum_(dir / "matsum.csv") {
  for (const auto& p : parts) part_names_.push_back(p.name);
  glstat_ << "time,cycle,dt,kinetic_energy,internal_energy,hourglass_energy,contact_energy,"
             "bulk_viscosity_energy,external_work,total_energy,energy_ratio,limiting_element,"
             "eroded_elements\n";
  matsum_ << "time,part,kinetic_energy,internal_energy,hourglass_energy,bulk_viscosity_energy,"
             "momentum_x,momentum_y,momentum_z,mass\n";
  glstat_ << std::setprecision(17);
  matsum_ << std::setprecision(17);
}

void HistoryWriter::write(const driver::Solver& s, const driver::Energies& e,
                          const std::vector<driver::PartSums>& parts) {
  glstat_ << s.time() << ',' << s.cycle() << ',' << s.nextDt() << ',' << e.kinetic << ','
          << e.internal << ',' << e.hourglass << ',' << 0.0 << ',' << e.viscous << ','
          << e.external_work << ',' << e.total << ',' << e.ratio << ',' << s.limitingElement()
          << ',' << s.erodedCount() << '\n';
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const auto& ps = parts[p];
    matsum_ << s.time() << ',' << part_names_[p] << ',' << ps.kinetic << ',' << ps.internal << ','
            << ps.hourglass << ',' << ps.viscous << ',' << ps.momentum[0] << ',' << ps.momentum[1]
            << ',' << ps.momentum[2] << ',' << ps.mass << '\n';
  }
}

void HistoryWriter::flush() {
  glstat_.flush();
  matsum_.flush();
}

}  // namespace ejecta::io
