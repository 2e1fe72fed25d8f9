/// \file
/// CSV history writers. Numbers are written with 17 significant digits (round-trip exact).
#include "core/io/histories.hpp"

#include <cstdlib>
#include <iomanip>
#include <string>
#include <vector>

namespace ejecta::io {

namespace {

/// Opens a history file: fresh with its header, or, when resuming at time t_resume, keeping the
/// header and the rows before t_resume (a row at t_resume is the stopped run's final one, not
/// a regular sample; later rows were written after the checkpoint and are recomputed) and
/// appending after them.
void openHistory(std::ofstream& f, const std::filesystem::path& path, const std::string& header,
                 const std::optional<double>& t_resume) {
  std::vector<std::string> keep;
  if (t_resume && std::filesystem::exists(path)) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const double t = std::strtod(line.c_str(), nullptr);
      if (t < *t_resume * (1 - 1e-12)) keep.push_back(line);
    }
  }
  f.open(path, std::ios::trunc);
  f << header << '\n';
  for (const auto& l : keep) f << l << '\n';
  f << std::setprecision(17);
}

}  // namespace

std::vector<NodeSetMotion> nodeSetMotions(const scene::Scene& s, const Real* x, const Real* v,
                                          const Real* a) {
  std::vector<NodeSetMotion> out;
  for (const scene::NodeSet& ns : s.node_sets) {
    if (!ns.history) continue;
    NodeSetMotion m;
    for (Index n : ns.nodes)
      for (int d = 0; d < 3; ++d) {
        m.displacement[d] += x[3 * n + d] - s.mesh.x[3 * n + d];
        m.velocity[d] += v[3 * n + d];
        m.acceleration[d] += a[3 * n + d];
      }
    const Real w = 1.0 / static_cast<Real>(ns.nodes.size());
    for (int d = 0; d < 3; ++d) m.displacement[d] *= w, m.velocity[d] *= w, m.acceleration[d] *= w;
    out.push_back(m);
  }
  return out;
}

HistoryWriter::HistoryWriter(const std::filesystem::path& dir,
                             const std::vector<scene::Part>& parts, bool contacts,
                             std::optional<double> resume_time,
                             std::vector<std::string> node_set_names)
    : node_set_names_(std::move(node_set_names)) {
  if (!node_set_names_.empty())
    openHistory(nodout_, dir / "nodout.csv",
                "time,node_set,displacement_x,displacement_y,displacement_z,velocity_x,"
                "velocity_y,velocity_z,acceleration_x,acceleration_y,acceleration_z",
                resume_time);
  if (contacts)
    openHistory(rcforc_, dir / "rcforc.csv",
                "time,contact,force_x,force_y,force_z,impulse_x,impulse_y,impulse_z,velocity_x,"
                "velocity_y,velocity_z,displacement_x,displacement_y,displacement_z,"
                "active_slaves,mean_force_x,mean_force_y,mean_force_z",
                resume_time);
  for (const auto& p : parts) part_names_.push_back(p.name);
  openHistory(glstat_, dir / "glstat.csv",
              "time,cycle,dt,kinetic_energy,internal_energy,hourglass_energy,contact_energy,"
              "bulk_viscosity_energy,external_work,total_energy,energy_ratio,limiting_element,"
              "eroded_elements,particles,conversion_energy,converted_elements",
              resume_time);
  openHistory(matsum_, dir / "matsum.csv",
              "time,part,kinetic_energy,internal_energy,hourglass_energy,bulk_viscosity_energy,"
              "momentum_x,momentum_y,momentum_z,mass,conversion_energy",
              resume_time);
}

void HistoryWriter::write(const HistoryRow& r) {
  const diagnostics::Energies& e = r.energies;
  glstat_ << r.time << ',' << r.cycle << ',' << r.dt << ',' << e.kinetic << ',' << e.internal << ','
          << e.hourglass << ',' << e.contact << ',' << e.viscous << ',' << e.external_work << ','
          << e.total << ',' << e.ratio << ',' << r.limiting_element << ',' << r.eroded << ','
          << r.particles << ',' << e.conversion << ',' << r.converted << '\n';
  for (std::size_t p = 0; p < r.parts.size(); ++p) {
    const auto& ps = r.parts[p];
    matsum_ << r.time << ',' << part_names_[p] << ',' << ps.kinetic << ',' << ps.internal << ','
            << ps.hourglass << ',' << ps.viscous << ',' << ps.momentum[0] << ',' << ps.momentum[1]
            << ',' << ps.momentum[2] << ',' << ps.mass << ',' << ps.conversion << '\n';
  }
  if (rcforc_.is_open()) {
    // The mean force since the last row: the impulse change over the interval (the
    // instantaneous force of a stiff penalty contact jumps from sample to sample). The first
    // row after the start or a restart has no interval: it repeats the instantaneous force.
    const bool have_last = last_impulse_.size() == r.contacts.size() && r.time > last_time_;
    last_impulse_.resize(r.contacts.size());
    for (std::size_t k = 0; k < r.contacts.size(); ++k) {
      const auto& c = r.contacts[k];
      rcforc_ << r.time << ',' << c.name;
      for (const Real* v : {c.force, c.impulse, c.velocity, c.displacement})
        for (int a = 0; a < 3; ++a) rcforc_ << ',' << v[a];
      rcforc_ << ',' << c.active;
      for (int a = 0; a < 3; ++a)
        rcforc_ << ','
                << (have_last ? (c.impulse[a] - last_impulse_[k][a]) / (r.time - last_time_)
                              : c.force[a]);
      rcforc_ << '\n';
      for (int a = 0; a < 3; ++a) last_impulse_[k][a] = c.impulse[a];
    }
  }
  last_time_ = r.time;
  for (std::size_t k = 0; k < r.node_sets.size() && nodout_.is_open(); ++k) {
    const NodeSetMotion& m = r.node_sets[k];
    nodout_ << r.time << ',' << node_set_names_[k];
    for (const Real* q : {m.displacement, m.velocity, m.acceleration})
      for (int d = 0; d < 3; ++d) nodout_ << ',' << q[d];
    nodout_ << '\n';
  }
  flush();
}

void HistoryWriter::flush() {
  if (rcforc_.is_open()) rcforc_.flush();
  if (nodout_.is_open()) nodout_.flush();
  glstat_.flush();
  matsum_.flush();
}

}  // namespace ejecta::io
