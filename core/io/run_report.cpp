/// \file
/// Banner and summary.json.
#include "core/io/run_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>

#include <nlohmann/json.hpp>

#include "core/io/log.hpp"
#include "core/scene/mesh_quality.hpp"
#include "ejecta_version.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::io {

namespace fs = std::filesystem;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string duration(double s) {
  if (!std::isfinite(s)) return "--";
  if (s < 60) return fmt("%.1f s", s);
  if (s < 3600) return fmt("%.1f min", s / 60);
  return fmt("%.2f h", s / 3600);
}

std::vector<std::string> bannerLines(const scene::Scene& s, const State& st, const RunFacts& f) {
  std::vector<std::string> out;
  const Index ne = st.hexes.size(), nn = st.nodes.size(), np = st.particles.size();
  out.push_back(std::string("Ejecta ") + build::kVersion + " (commit " + build::kCommit + ", " +
                build::kBuildType + ") - explicit FEM-SPH for buried-charge loading");
  if (!s.run.title.empty()) out.push_back("  title:    " + s.run.title);
  out.push_back("  deck:     " + s.deck_path + " (hash " + s.deck_hash + ")");
  out.push_back("  backend:  " + f.backend + ", " + std::to_string(f.threads) +
                " thread(s) x 1 rank");
  out.push_back("  mesh:     " + std::to_string(nn) + " nodes, " + std::to_string(ne) +
                " hexahedra, " + std::to_string(np) + " SPH particles");
  std::vector<Index> count(s.parts.size(), 0), pcount(s.parts.size(), 0), bonded(s.parts.size(), 0);
  {
    const auto part = hostRead(st.hexes.part());
    const auto status = hostRead(st.hexes.status());
    for (Index e = 0; e < ne; ++e) count[part[e]] += status[e] == fem::kAlive;
  }
  {
    const auto part = hostRead(st.particles.part());
    const auto status = hostRead(st.particles.status());
    for (Index i = 0; i < np; ++i) {
      ++pcount[part[i]];
      bonded[part[i]] += status[i] == kParticleBonded;
    }
  }
  bool converts = false;
  for (std::size_t p = 0; p < s.parts.size(); ++p) {
    std::string what;
    if (count[p] > 0 || pcount[p] == 0) what = std::to_string(count[p]) + " elements";
    if (pcount[p] > 0)
      what += (what.empty() ? "" : ", ") + std::to_string(pcount[p]) + " particles" +
              (bonded[p] > 0 ? " (" + std::to_string(bonded[p]) + " bonded)" : "");
    converts |= s.parts[p].conversion.on;
    out.push_back("    part '" + s.parts[p].name + "': " + what + ", material '" +
                  s.materials[s.parts[p].material].name + "' (" +
                  s.materials[s.parts[p].material].modelName() + ")" +
                  (s.parts[p].conversion.on ? ", converts" : ""));
  }
  const char* method = s.run.method == scene::Method::Fem   ? "fem (no conversion)"
                       : s.run.method == scene::Method::Sph ? "sph (convertible elements are "
                                                              "particles from t = 0)"
                                                            : "hybrid";
  if (converts || s.run.method != scene::Method::Hybrid)
    out.push_back(std::string("  method:   ") + method);
  for (const std::string& ph : f.phases) out.push_back("  phase    " + ph);
  if (!s.symmetry.empty()) {
    std::string planes;
    for (const scene::SymmetryPlane& p : s.symmetry)
      planes += std::string(planes.empty() ? "" : ", ") + char('x' + p.axis) + " = " +
                fmt("%.4g", p.at) + " m";
    out.push_back("  symmetry: " + planes + " (the model is 1/" +
                  std::to_string(1 << s.symmetry.size()) +
                  " of the full one: impulses, masses and energies below are the model's)");
  }
  if (f.neighbors && np > 0) {
    const auto& n = *f.neighbors;
    out.push_back("  SPH:      " + std::to_string(n.levels) + " smoothing-length level(s), " +
                  fmt("%.1f", double(n.pairs) / double(np)) + " neighbours per particle (max " +
                  std::to_string(n.max_count) + ", " + std::to_string(n.overflow) +
                  " dropped by the budgets)");
  }
  out.push_back("  initial dt " + fmt("%.4e", f.dt_next) + " s, limited by " + f.limiting +
                " (TSSF " + fmt("%.3g", s.run.tssf) +
                (np > 0 ? ", SPH CFL " + fmt("%.3g", s.sph.cfl) : std::string()) + ")");
  out.push_back("  end time " + fmt("%.4e", s.run.end_time) + " s; state " +
                fmt("%.1f", double(st.bytes()) / 1048576.0) + " MiB");
  if (ne > 0) {
    const auto quality = scene::meshQuality(s.mesh, s.parts.size());
    out.push_back("  mesh quality (per part: elements, edge min / max, min scaled Jacobian):");
    for (std::size_t p = 0; p < s.parts.size(); ++p) {
      const auto& q = quality[p];
      if (q.elements == 0) continue;
      out.push_back("    '" + s.parts[p].name + "': " + std::to_string(q.elements) + ", " +
                    fmt("%.4g", q.min_edge) + " / " + fmt("%.4g", q.max_edge) + " m, " +
                    fmt("%.3f", q.min_scaled_jacobian) +
                    (q.min_scaled_jacobian < 0.2 ? "  (WARNING: distorted elements)" : ""));
    }
  }
  for (const auto& c : s.contacts)
    out.push_back("  contact '" + c.name + "': surface '" + s.parts[c.surface].name +
                  "', damping " + fmt("%.3g", c.damping) + " % of critical, stiffness scale " +
                  fmt("%.3g", c.stiffness_scale));
  return out;
}

void writeSummary(const fs::path& path, const scene::Scene& s, const State& st, const RunFacts& f,
                  const RunOutcome& o) {
  const Index ne = f.ranks ? f.ranks->elements : st.hexes.size();
  const Index nn = f.ranks ? f.ranks->nodes : st.nodes.size();
  const Index np = f.ranks ? f.ranks->particles : st.particles.size();
  nlohmann::json j;
  j["status"] = o.status;
  if (!o.restarted_from.empty()) j["restarted_from"] = o.restarted_from;
  j["checkpoints"] = o.checkpoints;
  if (!o.failure.empty()) j["failure"] = o.failure;
  if (!o.end_reason.empty()) j["end_reason"] = o.end_reason;
  j["version"] = build::kVersion;
  j["commit"] = build::kCommit;
  j["deck"] = s.deck_path;
  j["deck_hash"] = s.deck_hash;
  j["title"] = s.run.title;
  j["method"] = s.run.method == scene::Method::Fem   ? "fem"
                : s.run.method == scene::Method::Sph ? "sph"
                                                     : "hybrid";
  j["backend"] = f.backend;
  j["threads"] = f.threads;
  j["ranks"] = f.ranks ? f.ranks->ranks : 1;
  if (f.ranks)
    j["distributed"] = {{"decomposition", "recursive coordinate bisection"},
                        {"halo_time_s", f.ranks->halo_s},
                        {"reduction_time_s", f.ranks->reduce_s},
                        {"max_ghost_nodes", f.ranks->max_ghost_nodes},
                        {"element_imbalance", f.ranks->imbalance}};
  if (f.ranks && f.ranks->max_contact_ghosts > 0)
    j["distributed"].update({{"max_contact_ghost_nodes", f.ranks->max_contact_ghosts},
                             {"max_contact_nodes_travelling", f.ranks->max_contact_travelling}});
  if (f.ranks && f.ranks->particles > 0)
    j["distributed"].update({{"particle_decomposition", "bisection regions, owner at list builds"},
                             {"particle_halo_time_s", f.ranks->particle_halo_s},
                             {"max_ghost_particles", f.ranks->max_ghost_particles},
                             {"migrated_particles", f.ranks->migrated},
                             {"particle_rebalances", f.ranks->rebalances},
                             {"particle_imbalance", f.ranks->particle_imbalance}});
  if (!s.symmetry.empty()) {
    nlohmann::json planes = nlohmann::json::array();
    for (const scene::SymmetryPlane& p : s.symmetry)
      planes.push_back({{"axis", std::string(1, char('x' + p.axis))},
                        {"at_m", p.at},
                        {"keep", p.side > 0 ? "+" : "-"}});
    // Every extensive figure here is the model's; the full model's is this many times it.
    j["symmetry"] = {{"planes", planes}, {"full_model_factor", 1 << s.symmetry.size()}};
  }
  j["wall_time_s"] = o.wall_seconds;
  j["loop_time_s"] = o.loop_seconds;
  j["cycles"] = o.cycles;
  j["end_time_s"] = st.clock.time;
  j["ns_per_element_cycle"] = o.ns_per_element_cycle;
  if (np > 0 && o.cycles > 0)
    j["ns_per_particle_cycle"] = 1e9 * o.loop_seconds / (double(o.cycles) * double(np));
  else
    j["ns_per_particle_cycle"] = nullptr;
  if (f.neighbors && np > 0) {
    const auto& n = *f.neighbors;
    j["neighbours"] = {{"per_particle", double(n.pairs) / double(np)},
                       {"max", n.max_count},
                       {"dropped_by_budget", n.overflow},
                       {"list_builds", n.builds}};
  }
  j["counts"] = {{"nodes", nn},
                 {"elements", ne},
                 {"particles", np},
                 {"bonded_particles", f.ranks ? f.ranks->bonded_particles
                                              : st.particles.countWithStatus(kParticleBonded)},
                 {"eroded_elements", f.eroded},
                 {"converted_elements",
                  f.ranks ? f.ranks->converted_elements : diagnostics::convertedCount(st.hexes)}};
  const diagnostics::Energies& e = o.energies;
  j["energies_J"] = {{"kinetic", e.kinetic},     {"internal", e.internal},
                     {"hourglass", e.hourglass}, {"bulk_viscosity", e.viscous},
                     {"contact", e.contact},     {"external_work", e.external_work},
                     {"total", e.total},         {"energy_ratio", e.ratio}};
  j["energy_balance_error"] = std::fabs(e.ratio - 1.0);
  j["impulse_per_target_Ns"] = nlohmann::json::object();
  for (const auto& r : f.contacts) {
    j["impulse_per_target_Ns"][r.name] = r.impulse;
    j["contacts"][r.name] = {{"impulse_Ns", r.impulse},
                             {"final_force_N", r.force},
                             {"target_velocity_m_s", r.velocity},
                             {"target_displacement_m", r.displacement},
                             {"max_penetration_m", r.max_penetration},
                             {"punched_through", r.punched},
                             {"energy_J", r.energy},
                             {"searches", r.builds}};
  }
  for (const auto& c : s.contacts)
    if (c.impulse_reference) j["contacts"][c.name]["impulse_reference_Ns"] = *c.impulse_reference;
  for (const auto& p : f.probes)
    j["cor_probes"][p.name] = {{"inbound_m_s", p.inbound},
                               {"rebound_m_s", p.rebound},
                               {"cor", p.cor},
                               {"particles", p.particles}};
  j["warnings"] = nlohmann::json::array();
  for (const auto& w : o.warnings) {
    nlohmann::json jw = {{"name", w.name},
                         {"message", w.message},
                         {"time_s", w.time},
                         {"cycle", w.cycle},
                         {"count", w.count}};
    if (w.entity >= 0) jw["entity"] = w.entity;
    if (w.part >= 0) jw["part"] = s.parts[w.part].name;
    j["warnings"].push_back(jw);
  }
  j["conversion_energy_J"] = o.energies.conversion;
  for (std::size_t p = 0; p < o.parts.size(); ++p)
    j["parts"][s.parts[p].name] = {{"mass_kg", o.parts[p].mass},
                                   {"kinetic_J", o.parts[p].kinetic},
                                   {"internal_J", o.parts[p].internal},
                                   {"conversion_J", o.parts[p].conversion}};
  // Nodes and particles (a particle-only deck has no node to bound it).
  std::array<Real, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  auto bound = [&](const Array<Real>& array, Index n) {
    const auto x = hostRead(array);
    for (Index i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], x[3 * i + a]);
        hi[a] = std::max(hi[a], x[3 * i + a]);
      }
  };
  bound(st.nodes.position(), st.nodes.size());
  bound(st.particles.position(), st.particles.size());
  if (f.ranks) lo = f.ranks->lo, hi = f.ranks->hi;  // the state is one rank's piece
  if (nn + np > 0)
    j["final_bounding_box_m"] = {{"min", lo}, {"max", hi}};
  else
    j["final_bounding_box_m"] = nullptr;
  if (o.field_snapshots > 0)
    j["fields"] = {{"snapshots", o.field_snapshots},
                   {"index", "fields.xdmf"},
                   {"seconds", o.field_seconds},
                   {"last_snapshot_bytes", o.field_last_bytes}};
  j["state_hash"] = o.state_hash;
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << std::setw(2) << j << '\n';
  }
  fs::rename(tmp, path);
}

std::vector<std::string> contactLines(const scene::Scene& s,
                                      const std::vector<diagnostics::ContactReport>& contacts) {
  // The full model's: the factor times it along the symmetry planes, none across them.
  const Real factor = Real(1 << s.symmetry.size());
  auto vec = [](const Real* v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v[0], v[1], v[2]);
    return std::string(buf);
  };
  std::vector<std::string> lines;
  for (const diagnostics::ContactReport& r : contacts) {
    std::string line = "contact '" + r.name + "': impulse " + vec(r.impulse) + " N s";
    if (factor > 1.0) {
      Real full[3] = {factor * r.impulse[0], factor * r.impulse[1], factor * r.impulse[2]};
      for (const scene::SymmetryPlane& p : s.symmetry) full[p.axis] = 0.0;
      line += ", the full model's " + vec(full) + " N s";
    }
    lines.push_back(line + "; energy " + fmt("%.4g", r.energy) + " J");
  }
  return lines;
}

std::vector<CorReport> corReports(const std::vector<contact::CorProbeState>& probes) {
  std::vector<CorReport> out;
  for (const contact::CorProbeState& p : probes)
    out.push_back({p.name, p.inbound, p.rebound, p.cor(), p.ids.size()});
  return out;
}

std::vector<std::string> probeLines(const std::vector<CorReport>& probes) {
  std::vector<std::string> lines;
  for (const CorReport& p : probes)
    lines.push_back("COR probe '" + p.name + "': inbound " + fmt("%.4g", p.inbound) +
                    " m/s, rebound " + fmt("%.4g", p.rebound) + " m/s, COR " + fmt("%.4f", p.cor));
  return lines;
}

}  // namespace ejecta::io
