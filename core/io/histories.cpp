/// \file
/// CSV history writers. Numbers are written with 17 significant digits (round-trip exact).
#include "core/io/histories.hpp"

#include <iomanip>

namespace ejecta::io {

HistoryWriter::HistoryWriter(const std::filesystem::path& dir,
                             const std::vector<scene::Part>& parts, bool contacts)
    : glstat_(dir / "glstat.csv"), matsum_(dir / "matsum.csv") {
  if (contacts) {
    rcforc_.open(dir / "rcforc.csv");
    rcforc_ << "time,contact,force_x,force_y,force_z,impulse_x,impulse_y,impulse_z,velocity_x,"
               "velocity_y,velocity_z,displacement_x,displacement_y,displacement_z,"
               "active_slaves\n";
    rcforc_ << std::setprecision(17);
  }
  for (const auto& p : parts) part_names_.push_back(p.name);
  glstat_ << "time,cycle,dt,kinetic_energy,internal_energy,hourglass_energy,contact_energy,"
             "bulk_viscosity_energy,external_work,total_energy,energy_ratio,limiting_element,"
             "eroded_elements,particles\n";
  matsum_ << "time,part,kinetic_energy,internal_energy,hourglass_energy,bulk_viscosity_energy,"
             "momentum_x,momentum_y,momentum_z,mass\n";
  glstat_ << std::setprecision(17);
  matsum_ << std::setprecision(17);
}

void HistoryWriter::write(const driver::Solver& s, const driver::Energies& e,
                          const std::vector<driver::PartSums>& parts) {
  glstat_ << s.time() << ',' << s.cycle() << ',' << s.nextDt() << ',' << e.kinetic << ','
          << e.internal << ',' << e.hourglass << ',' << e.contact << ',' << e.viscous << ','
          << e.external_work << ',' << e.total << ',' << e.ratio << ',' << s.limitingElement()
          << ',' << s.erodedCount() << ',' << s.particles().size() << '\n';
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const auto& ps = parts[p];
    matsum_ << s.time() << ',' << part_names_[p] << ',' << ps.kinetic << ',' << ps.internal << ','
            << ps.hourglass << ',' << ps.viscous << ',' << ps.momentum[0] << ',' << ps.momentum[1]
            << ',' << ps.momentum[2] << ',' << ps.mass << '\n';
  }
  if (!rcforc_.is_open()) return;
  for (const auto& r : s.contact().reports()) {
    rcforc_ << s.time() << ',' << r.name;
    for (const Real* v : {r.force, r.impulse, r.velocity, r.displacement})
      for (int a = 0; a < 3; ++a) rcforc_ << ',' << v[a];
    rcforc_ << ',' << r.active << '\n';
  }
}

void HistoryWriter::flush() {
  if (rcforc_.is_open()) rcforc_.flush();
  glstat_.flush();
  matsum_.flush();
}

}  // namespace ejecta::io
