/// \file
/// DistributedSolver: the rank's scene, the collectives over the owned entities.
#include "core/parallel/distributed_solver.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "core/contact/contact_system.hpp"
#include "core/contact/surfaces.hpp"
#include "core/io/deck.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::parallel {

namespace {

/// Some part converts to SPH: the run has particles, whatever the deck starts with.
bool converts(const scene::Scene& s) {
  for (const scene::Part& p : s.parts)
    if (p.conversion.on) return true;
  return false;
}

}  // namespace

std::string distributedUnsupported(const scene::Scene& s) {
  auto convertingSurface = [&] {  // (the faces of plain elements never change)
    for (const scene::ContactDef& c : s.contacts)
      if (s.parts[c.surface].conversion.on && c.faces != scene::ContactFaces::Plain) return true;
    return false;
  };
  auto erodingSurface = [&] {
    for (const scene::ContactDef& c : s.contacts) {
      const scene::Part& p = s.parts[c.surface];
      if (p.erode_on_failure || p.erosion.on) return true;
    }
    return false;
  };
  const std::pair<bool, const char*> reasons[] = {
      {scene::hasBondedZones(s), "bonded particles (transition zones)"},
      {convertingSurface(), "contact on a surface whose elements convert to SPH"},
      {erodingSurface(),
       "contact on a surface whose elements erode ([[part]] erosion, "
       "erode_on_failure)"},
  };
  for (const auto& [no, what] : reasons)
    if (no) return what;
  return {};
}

std::vector<std::vector<Index>> contactFaces(const scene::Scene& s) {
  std::vector<std::uint8_t> plain;
  std::vector<std::vector<Index>> faces;
  for (const scene::ContactDef& def : s.contacts) {
    if (def.faces == scene::ContactFaces::Plain && plain.empty()) plain = scene::plainElements(s);
    faces.push_back(contact::masterFaces(s, def, plain.data()));
  }
  return faces;
}

scene::Scene localScene(const scene::Scene& global, const Piece& p,
                        const std::vector<std::vector<Index>>& contact_faces) {
  scene::Scene s = global;
  s.mesh = localMesh(global.mesh, p);
  std::vector<Index> local(static_cast<std::size_t>(global.mesh.nodeCount()), -1);
  for (std::size_t k = 0; k < p.nodes.size(); ++k) local[p.nodes[k]] = static_cast<Index>(k);
  for (std::size_t c = 0; c < s.contacts.size() && c < contact_faces.size(); ++c) {
    scene::ContactDef& def = s.contacts[c];
    def.segments.clear();
    for (const Index n : contact_faces[c]) def.segments.push_back(local[n]);
    // The converting parts whose particles will be slaves, and their thickness, from the model.
    def.born_thickness = contact::ContactSystem::adoptConvertingParts(global, def);
  }
  for (scene::NodeSet& set : s.node_sets) {
    std::vector<Index> mine;
    for (const Index n : set.nodes)
      if (local[n] >= 0) mine.push_back(local[n]);
    std::sort(mine.begin(), mine.end());
    set.nodes = std::move(mine);
  }
  s.gauges.clear();
  return s;
}

namespace {

/// The viscosity limiter reads face neighbours' rates: a second ghost layer.
bool needsSecondLayer(const scene::Scene& s) {
  return s.run.bulk.limiter == fem::ViscosityLimiter::Monotonic;
}

}  // namespace

DistributedSolver::DistributedSolver(const scene::Scene& global, const Comm& comm,
                                     driver::Backend backend, int threads)
    : global_(global), comm_(comm) {
  if (const std::string why = distributedUnsupported(global); !why.empty())
    throw io::DeckError(
        global.deck_path + ":1:1: error: " + why + " cannot run on " + std::to_string(comm.size()) +
        " ranks yet (docs/scaling.md lists what runs on ranks); run it on one rank");
  decomposition_ = decompose(global.mesh, comm.size());
  // Every rank holds every contact master node (D-69): its slaves may touch any face; and
  // every tied node and the nodes it is tied to, every rank computing every tie (their forces
  // on an owned node add up in the one-rank order).
  const std::vector<std::vector<Index>> faces = contactFaces(global);
  ties_ = contact::TiedContact::project(global);
  std::vector<GlobalId> masters;
  for (const std::vector<Index>& f : faces) masters.insert(masters.end(), f.begin(), f.end());
  for (const std::vector<scene::TieRecord>& ties : ties_)
    for (const scene::TieRecord& t : ties) {
      masters.push_back(t.slave);
      masters.insert(masters.end(), t.master, t.master + 4);
    }
  std::sort(masters.begin(), masters.end());
  masters.erase(std::unique(masters.begin(), masters.end()), masters.end());
  piece_ =
      parallel::piece(global.mesh, decomposition_, comm.rank(), needsSecondLayer(global), masters);
  local_ = parallel::localScene(global, piece_, faces);
  {  // the ties in the rank's numbering
    std::vector<Index> local(static_cast<std::size_t>(global.mesh.nodeCount()), -1);
    for (std::size_t k = 0; k < piece_.nodes.size(); ++k)
      local[piece_.nodes[k]] = static_cast<Index>(k);
    for (std::size_t i = 0; i < local_.ties.size(); ++i) {
      scene::TiedDef& def = local_.ties[i];
      def.prebuilt = true;
      def.records = ties_[i];
      for (scene::TieRecord& t : def.records) {
        t.slave = local[t.slave];
        for (Index& m : t.master) m = local[m];
      }
    }
  }
  halo_ = std::make_shared<NodeHalo>(comm, decomposition_, piece_);
  if (global.particles.size() > 0 || converts(global)) halo_->addParticles();
  solver_ = driver::makeSolver(local_, backend, threads, halo_);
  // Each gauge's element among this rank's owned ones (elements never change owner).
  gauge_element_.assign(global.gauges.size(), -1);
  gauge_particle_.assign(global.gauges.size(), -1);
  {
    const std::vector<scene::ElementRole> roles = scene::elementRoles(global);
    for (const scene::Gauge& g : global.gauges) {
      const scene::ElementRole r = roles[static_cast<std::size_t>(g.element)];
      gauges_may_follow_ |=
          r == scene::ElementRole::Uncoupled || r == scene::ElementRole::Adaptable;
    }
  }
  for (Index e = 0; e < piece_.owned_elements; ++e)
    for (std::size_t k = 0; k < global.gauges.size(); ++k)
      if (global.gauges[k].element == piece_.elements[e]) gauge_element_[k] = e;
  followGauges(static_cast<GlobalId>(global.particles.size()));  // method = "sph": at set-up
}

void DistributedSolver::followGauges(GlobalId born_from) {
  if (!gauges_may_follow_) return;
  const State& st = solver_->state();
  const std::size_t n = global_.gauges.size();
  // Which gauges' elements converted in this pass (their owners know), and their tracers.
  std::vector<Real> due(n, 0.0), at(3 * n, 0.0);
  {
    const auto status = hostRead(st.hexes.status());
    for (std::size_t k = 0; k < n; ++k) {
      const Index e = gauge_element_[k];
      if (gauge_particle_[k] >= 0 || e < 0 || status[e] != fem::kConverted) continue;
      due[k] = 1.0;
      const io::GaugeSample q = io::gaugeSample(global_.gauges[k], e, st);
      for (int a = 0; a < 3; ++a) at[3 * k + a] = q.x[a];
    }
  }
  comm_.max(due.data(), static_cast<int>(n));
  comm_.sum(at.data(), static_cast<int>(3 * n));  // one rank's values and zeros: exact
  const ParticleState& P = st.particles;
  const auto x = hostRead(P.position());
  const auto id = hostRead(P.globalId());
  for (std::size_t k = 0; k < n; ++k) {
    if (!(due[k] > 0.0)) continue;
    Real best = std::numeric_limits<Real>::infinity();
    std::int64_t best_id = std::numeric_limits<std::int64_t>::max();
    for (Index i = 0; i < P.ownedCount(); ++i) {
      if (id[i] < born_from) continue;  // born in this pass: the ids after the model's count
      Real d2 = 0.0;
      for (int a = 0; a < 3; ++a)
        d2 += (x[3 * i + a] - at[3 * k + a]) * (x[3 * i + a] - at[3 * k + a]);
      if (d2 < best || (d2 == best && id[i] < best_id)) best = d2, best_id = id[i];
    }
    const auto [d, gid] = comm_.minLoc(best, best_id);
    if (gid != std::numeric_limits<std::int64_t>::max()) gauge_particle_[k] = gid;
  }
}

diagnostics::Energies DistributedSolver::energies() const {
  diagnostics::Energies e = solver_->energies();
  Real v[8] = {e.kinetic, e.internal,      e.hourglass,  e.viscous,
               e.contact, e.external_work, e.conversion, solver_->state().budget.initial_total};
  comm_.sum(v, 8);
  e.kinetic = v[0], e.internal = v[1], e.hourglass = v[2], e.viscous = v[3];
  e.contact = v[4], e.external_work = v[5], e.conversion = v[6];
  e.total = e.kinetic + e.internal + e.hourglass + e.viscous + e.contact + e.conversion;
  const Real reference = v[7] + e.external_work;
  e.ratio = reference != 0.0 ? e.total / reference : 1.0;
  return e;
}

std::vector<diagnostics::PartSums> DistributedSolver::partSums() const {
  std::vector<diagnostics::PartSums> parts = solver_->partSums();
  constexpr int kFields = 13;
  std::vector<Real> v;
  for (const diagnostics::PartSums& p : parts)
    v.insert(v.end(), {p.kinetic, p.internal, p.hourglass, p.viscous, p.conversion,
                       p.eroded_kinetic, p.eroded_internal, p.converted_kinetic,
                       p.converted_internal, p.momentum[0], p.momentum[1], p.momentum[2], p.mass});
  comm_.sum(v.data(), static_cast<int>(v.size()));
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Real* q = &v[kFields * k];
    diagnostics::PartSums& p = parts[k];
    p.kinetic = q[0], p.internal = q[1], p.hourglass = q[2], p.viscous = q[3];
    p.conversion = q[4], p.eroded_kinetic = q[5], p.eroded_internal = q[6];
    p.converted_kinetic = q[7], p.converted_internal = q[8];
    p.momentum[0] = q[9], p.momentum[1] = q[10], p.momentum[2] = q[11], p.mass = q[12];
  }
  return parts;
}

std::vector<diagnostics::ContactReport> DistributedSolver::contactReports() const {
  // Each rank's share is what its owned slaves did: forces, impulses, moments, counts and
  // energy add up (rank order), the deepest penetration is the largest; the searches are the
  // same on every rank (the ranks decide them together).
  std::vector<diagnostics::ContactReport> reports = solver_->contact().reports();
  constexpr int kSums = 12;
  std::vector<Real> v, deepest;
  for (const diagnostics::ContactReport& r : reports) {
    v.insert(v.end(),
             {r.force[0], r.force[1], r.force[2], r.impulse[0], r.impulse[1], r.impulse[2],
              r.moment[0], r.moment[1], r.moment[2], Real(r.active), Real(r.punched), r.energy});
    deepest.push_back(r.max_penetration);
  }
  comm_.sum(v.data(), static_cast<int>(v.size()));
  comm_.max(deepest.data(), static_cast<int>(deepest.size()));
  for (std::size_t k = 0; k < reports.size(); ++k) {
    diagnostics::ContactReport& r = reports[k];
    const Real* q = &v[kSums * k];
    for (int a = 0; a < 3; ++a) r.force[a] = q[a], r.impulse[a] = q[3 + a], r.moment[a] = q[6 + a];
    r.active = static_cast<Index>(q[9]);
    r.punched = static_cast<std::int64_t>(q[10]);
    r.energy = q[11];
    r.max_penetration = deepest[k];
  }
  return reports;
}

namespace {

/// Fields every rank has by construction (connectivity in local indices, ids) stay out.
bool gathered(const char* name) {
  const std::string n = name;
  return n != "connectivity" && n != "global_id";
}

/// One entity state's fields of the owned entities, to rank 0's `model` by global id. Values
/// travel as doubles (the integer fields are below 2^53).
template <class S>
void gatherFields(const Comm& comm, const S& local, S* model, const std::vector<GlobalId>& ids,
                  Index owned, const std::vector<Index>* model_index = nullptr) {
  std::vector<Real> values;
  std::vector<int> strides;
  local.forEachField([&](const char* name, const auto& arr, int stride) {
    if (!gathered(name) || stride == 0) return;
    strides.push_back(stride);
    const auto a = hostRead(arr);
    for (Index k = 0; k < owned * stride; ++k) values.push_back(static_cast<Real>(a[k]));
  });
  const std::vector<std::int64_t> counts = comm.gatherToRoot(std::vector<std::int64_t>{owned});
  const std::vector<std::int64_t> all_ids =
      comm.gatherToRoot(std::vector<std::int64_t>(ids.begin(), ids.begin() + owned));
  const std::vector<Real> all = comm.gatherToRoot(values);
  if (!model) return;
  std::size_t at = 0, id_at = 0;
  for (const std::int64_t n : counts) {
    std::size_t f = 0;
    model->forEachField([&](const char* name, auto& arr, int stride) {
      if (!gathered(name) || stride == 0) return;
      if (f >= strides.size() || strides[f++] != stride)
        throw std::logic_error(std::string("gatherState: field '") + name + "' differs");
      auto a = hostEdit(arr);
      using T = std::remove_reference_t<decltype(a[0])>;
      for (std::int64_t k = 0; k < n; ++k) {
        auto g = static_cast<Index>(all_ids[id_at + static_cast<std::size_t>(k)]);
        if (model_index) g = (*model_index)[static_cast<std::size_t>(g)];
        for (int c = 0; c < stride; ++c) a[stride * g + c] = static_cast<T>(all[at++]);
      }
    });
    id_at += static_cast<std::size_t>(n);
  }
}

}  // namespace

void DistributedSolver::gatherState(State* model) const {
  const State& st = solver_->state();
  gatherFields(comm_, st.nodes, model ? &model->nodes : nullptr, piece_.nodes,
               st.nodes.ownedCount());
  gatherFields(comm_, st.hexes, model ? &model->hexes : nullptr, piece_.elements,
               st.hexes.ownedCount());
  if (const ParticleHalo* ph = halo_->particles()) {
    // The model's particles in its own order (by part), found by global id.
    std::vector<Index> at;
    if (model && model->particles.size() < ph->totalParticles()) {
      // Births since: room for the newborn (ids continue; their fields come with the gather).
      ParticleState& P = model->particles;
      const Index old = P.size();
      P.resize(ph->totalParticles(), 0, P.layout());
      auto id = hostEdit(P.globalId());
      for (Index i = old; i < P.size(); ++i) id[i] = i;
    }
    if (model) {
      const auto gid = hostRead(model->particles.globalId());
      at.assign(static_cast<std::size_t>(ph->totalParticles()), -1);
      for (Index i = 0; i < model->particles.size(); ++i) at[gid[i]] = i;
    }
    const auto gid = hostRead(st.particles.globalId());
    gatherFields(comm_, st.particles, model ? &model->particles : nullptr,
                 std::vector<GlobalId>(gid.begin(), gid.begin() + st.particles.ownedCount()),
                 st.particles.ownedCount(), &at);
  }
  if (model) {
    model->clock = st.clock;
    model->particles.sortByPart();  // the gathered parts (births append out of part order)
  }
}

io::FieldPiece DistributedSolver::fieldPiece() const {
  io::FieldPiece p;
  p.rank = comm_.rank();
  p.elements = solver_->state().hexes.ownedCount();
  p.particles = solver_->state().particles.ownedCount();
  p.element_ids.assign(piece_.elements.begin(), piece_.elements.begin() + p.elements);
  return p;
}

RankLayout DistributedSolver::rankLayout() const {
  RankLayout l;
  l.comm = &comm_;
  l.piece = &piece_;
  l.hexes = &solver_->state().hexes;
  l.model_nodes = global_.mesh.nodeCount();
  l.model_elements = global_.mesh.elementCount();
  std::vector<char> has(global_.parts.size(), 0);
  for (const Index p : global_.mesh.part) has[p] = 1;
  for (std::size_t p = 0; p < has.size(); ++p)
    if (has[p]) l.model_group_parts.push_back(static_cast<Index>(p));
  l.limiting = halo_->limitingElement();
  if (const ParticleHalo* ph = halo_->particles()) {
    l.particles = &solver_->state().particles;
    l.model_particles = ph->totalParticles();
    l.limiting_particle = halo_->limitingParticle();
  }
  return l;
}

void DistributedSolver::writeCheckpoint(const std::string& path) {
  const Index particles = halo_->particles() ? halo_->particles()->totalParticles() : 0;
  driver::writeRestart(path, global_, global_.mesh.nodeCount(), global_.mesh.elementCount(),
                       particles, comm_.root(), [&](io::H5File* h) {
                         RankArchiveWriter w(rankLayout(), h);
                         solver_->archiveTo(w);
                         // The rank's solver has no gauges: this layer follows them.
                         for (std::size_t k = 0; k < global_.gauges.size(); ++k)
                           w.scalar("gauge/" + std::to_string(k) + "/particle", gauge_particle_[k]);
                       });
  comm_.barrier();  // the file is complete before any rank goes on (a next run may read it)
}

void DistributedSolver::readCheckpoint(const std::string& path, bool allow_changed_deck) {
  std::int64_t np = 0;
  const io::H5File h = driver::openRestart(path, global_, global_.mesh.nodeCount(),
                                           global_.mesh.elementCount(), allow_changed_deck, &np);
  const Index particles = halo_->particles() ? halo_->particles()->totalParticles() : 0;
  // Births (conversion) add particles after set-up: the file may hold more than the deck makes.
  if (np < particles || (np > particles && !converts(global_)))
    throw io::DeckError(path + ":1:1: error: cannot restart from this file on " +
                        std::to_string(comm_.size()) + " ranks: it holds " + std::to_string(np) +
                        " particles, the deck " + std::to_string(particles));
  RankLayout layout = rankLayout();
  layout.model_particles = static_cast<Index>(np);  // every rank reads every row
  RankArchiveReader r(layout, h);
  solver_->archiveFrom(r);
  for (std::size_t k = 0; k < global_.gauges.size(); ++k)
    r.scalar("gauge/" + std::to_string(k) + "/particle", gauge_particle_[k]);
  halo_->setLimitingElement(r.limiting());
  halo_->setLimitingParticle(r.limitingParticle());
}

namespace {

/// The owned particles' ids, positions, velocities and stresses of every rank, on rank 0.
struct ParticleRows {
  std::vector<std::int64_t> gid;
  std::vector<Real> x, v, stress;
};

ParticleRows gatherParticleRows(const Comm& comm, const ParticleState& P) {
  const Index n = P.ownedCount();
  const auto gid = hostRead(P.globalId());
  const auto x = hostRead(P.position()), v = hostRead(P.velocity()), s = hostRead(P.stress());
  ParticleRows r;
  r.gid = comm.gatherToRoot(std::vector<std::int64_t>(gid.begin(), gid.begin() + n));
  r.x = comm.gatherToRoot(std::vector<Real>(x.begin(), x.begin() + 3 * n));
  r.v = comm.gatherToRoot(std::vector<Real>(v.begin(), v.begin() + 3 * n));
  r.stress = comm.gatherToRoot(std::vector<Real>(s.begin(), s.begin() + 6 * n));
  return r;
}

}  // namespace

std::string DistributedSolver::stateHash() const {
  // Owned entities' ids and values to rank 0, which lays them out by global id.
  const State& st = solver_->state();
  const Index nn = st.nodes.ownedCount(), ne = st.hexes.ownedCount();
  std::vector<std::int64_t> ids(piece_.nodes.begin(), piece_.nodes.begin() + nn);
  ids.insert(ids.end(), piece_.elements.begin(), piece_.elements.begin() + ne);
  std::vector<Real> vals;
  {
    const auto x = hostRead(st.nodes.position()), v = hostRead(st.nodes.velocity());
    const auto s = hostRead(st.hexes.stress());
    vals.assign(x.begin(), x.begin() + 3 * nn);
    vals.insert(vals.end(), v.begin(), v.begin() + 3 * nn);
    vals.insert(vals.end(), s.begin(), s.begin() + 6 * ne);
  }
  const std::vector<std::int64_t> counts = comm_.gatherToRoot(std::vector<std::int64_t>{nn, ne});
  const std::vector<std::int64_t> all_ids = comm_.gatherToRoot(ids);
  const std::vector<Real> all_vals = comm_.gatherToRoot(vals);
  ParticleRows particles = gatherParticleRows(comm_, st.particles);
  std::string hash;
  if (comm_.root()) {
    const Index gn = global_.mesh.nodeCount(), ge = global_.mesh.elementCount();
    std::vector<Real> x(3 * static_cast<std::size_t>(gn)), v(x.size()),
        s(6 * static_cast<std::size_t>(ge));
    std::size_t id_at = 0, val_at = 0;
    for (std::size_t r = 0; r < counts.size() / 2; ++r) {
      const std::int64_t rn = counts[2 * r], re = counts[2 * r + 1];
      for (std::int64_t k = 0; k < rn; ++k) {
        const std::int64_t g = all_ids[id_at + static_cast<std::size_t>(k)];
        for (int a = 0; a < 3; ++a) {
          x[3 * g + a] = all_vals[val_at + static_cast<std::size_t>(3 * k + a)];
          v[3 * g + a] = all_vals[val_at + static_cast<std::size_t>(3 * (rn + k) + a)];
        }
      }
      id_at += static_cast<std::size_t>(rn);
      val_at += static_cast<std::size_t>(6 * rn);
      for (std::int64_t k = 0; k < re; ++k) {
        const std::int64_t g = all_ids[id_at + static_cast<std::size_t>(k)];
        for (int c = 0; c < 6; ++c)
          s[6 * g + c] = all_vals[val_at + static_cast<std::size_t>(6 * k + c)];
      }
      id_at += static_cast<std::size_t>(re);
      val_at += static_cast<std::size_t>(6 * re);
    }
    hash = diagnostics::stateHashOf(x, v, s, particles.gid, particles.x.data(), particles.v.data(),
                                    particles.stress.data());
  }
  comm_.broadcast(hash);
  return hash;
}

Index DistributedSolver::erodedCount() const {
  return static_cast<Index>(comm_.sum(static_cast<std::int64_t>(solver_->erodedCount())));
}

io::HistoryRow DistributedSolver::historyRow() const {
  io::HistoryRow r;
  r.time = time();
  r.dt = nextDt();
  r.cycle = cycle();
  if (const GlobalId e = halo_->limitingElement(); e >= 0) {
    r.limiting_kind = "element";
    r.limiting_name = global_.parts[global_.mesh.part[e]].name;
    r.limiting_id = e;
  } else if (const GlobalId p = halo_->limitingParticle(); p >= 0) {
    r.limiting_kind = "particle";
    r.limiting_name = global_.parts[halo_->particles()->partOf(p)].name;
    r.limiting_id = p;
  }
  r.eroded = erodedCount();
  r.converted = static_cast<Index>(
      comm_.sum(std::int64_t(diagnostics::convertedCount(solver_->state().hexes))));
  r.particles = halo_->particles() ? halo_->particles()->totalParticles() : 0;
  r.energies = energies();
  r.parts = partSums();
  r.contacts = contactReports();
  r.node_sets = nodeSetMotions();
  r.gauges = gaugeSamples();
  return r;
}

std::vector<io::NodeSetMotion> DistributedSolver::nodeSetMotions() const {
  // The owned nodes of each history set, (set, global id, 9 values) to rank 0, which sums them
  // in the set's (ascending global id) order: the one-rank sums, bit for bit.
  const NodeState& N = solver_->state().nodes;
  const auto x = hostRead(N.position()), v = hostRead(N.velocity()), a = hostRead(N.acceleration());
  std::vector<std::int64_t> keys;
  std::vector<Real> vals;
  std::size_t set = 0;
  for (const scene::NodeSet& ns : local_.node_sets) {
    if (!ns.history) continue;
    for (const Index n : ns.nodes) {
      if (n >= N.ownedCount()) continue;
      keys.insert(keys.end(), {std::int64_t(set), std::int64_t(piece_.nodes[n])});
      for (int d = 0; d < 3; ++d) vals.push_back(x[3 * n + d] - local_.mesh.x[3 * n + d]);
      vals.insert(vals.end(), {v[3 * n], v[3 * n + 1], v[3 * n + 2]});
      vals.insert(vals.end(), {a[3 * n], a[3 * n + 1], a[3 * n + 2]});
    }
    ++set;
  }
  const std::vector<std::int64_t> all_keys = comm_.gatherToRoot(keys);
  const std::vector<Real> all_vals = comm_.gatherToRoot(vals);
  std::vector<io::NodeSetMotion> out;
  if (!comm_.root() || set == 0) return out;
  std::vector<std::size_t> order(all_keys.size() / 2);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return std::pair(all_keys[2 * p], all_keys[2 * p + 1]) <
           std::pair(all_keys[2 * q], all_keys[2 * q + 1]);
  });
  out.resize(set);
  std::vector<std::int64_t> count(set, 0);
  for (const std::size_t k : order) {
    const auto t = static_cast<std::size_t>(all_keys[2 * k]);
    const Real* q = &all_vals[9 * k];
    for (int d = 0; d < 3; ++d) {
      out[t].displacement[d] += q[d];
      out[t].velocity[d] += q[3 + d];
      out[t].acceleration[d] += q[6 + d];
    }
    ++count[t];
  }
  for (std::size_t t = 0; t < set; ++t) {
    const Real w = 1.0 / static_cast<Real>(count[t]);
    for (int d = 0; d < 3; ++d)
      out[t].displacement[d] *= w, out[t].velocity[d] *= w, out[t].acceleration[d] *= w;
  }
  return out;
}

std::vector<io::GaugeSample> DistributedSolver::gaugeSamples() const {
  // Each gauge's element owner samples it and, once the gauge follows a particle, that
  // particle's owner samples the particle; both send (gauge, kind, 13 values) to rank 0, where
  // the particle's values replace the element's, as on one rank.
  constexpr int kValues = 13;
  if (global_.gauges.empty()) return {};
  const State& st = solver_->state();
  std::vector<Real> mine;
  auto add = [&](std::size_t k, Real kind, const io::GaugeSample& q) {
    mine.insert(mine.end(), {Real(k), kind, Real(q.status), q.x[0], q.x[1], q.x[2]});
    mine.insert(mine.end(), q.stress, q.stress + 6);
    mine.insert(mine.end(), {q.plastic_strain, q.density, q.energy});
  };
  for (std::size_t k = 0; k < global_.gauges.size(); ++k)
    if (gauge_element_[k] >= 0)
      add(k, 0.0, io::gaugeSample(global_.gauges[k], gauge_element_[k], st));
  if (gauges_may_follow_) {
    const ParticleState& P = st.particles;
    const auto id = hostRead(P.globalId());
    const auto x = hostRead(P.position()), sigma = hostRead(P.stress());
    const auto eps = hostRead(P.plasticStrain()), rho = hostRead(P.density());
    const auto e = hostRead(P.energy());
    for (std::size_t k = 0; k < global_.gauges.size(); ++k) {
      if (gauge_particle_[k] < 0) continue;
      for (Index i = 0; i < P.ownedCount(); ++i) {
        if (id[i] != gauge_particle_[k]) continue;
        io::GaugeSample q;
        for (int a = 0; a < 3; ++a) q.x[a] = x[3 * i + a];
        for (int c = 0; c < 6; ++c) q.stress[c] = sigma[6 * i + c];
        q.plastic_strain = eps[i], q.density = rho[i], q.energy = e[i];
        add(k, 1.0, q);
      }
    }
  }
  const std::vector<Real> all = comm_.gatherToRoot(mine);
  std::vector<io::GaugeSample> out;
  if (!comm_.root()) return out;
  out.resize(global_.gauges.size());
  constexpr std::size_t kRow = kValues + 2;
  for (int pass = 0; pass < 2; ++pass)  // the elements' samples, then the particles' over them
    for (std::size_t at = 0; at < all.size(); at += kRow) {
      if (static_cast<int>(all[at + 1]) != pass) continue;
      const auto k = static_cast<std::size_t>(all[at]);
      io::GaugeSample& q = out[k];
      const Real* v = &all[at + 2];
      if (pass == 0) {
        q.element = global_.gauges[k].element;
        q.status = static_cast<std::uint8_t>(v[0]);
      } else {
        q.particle = gauge_particle_[k];
      }
      for (int a = 0; a < 3; ++a) q.x[a] = v[1 + a];
      for (int c = 0; c < 6; ++c) q.stress[c] = v[4 + c];
      q.plastic_strain = v[10], q.density = v[11], q.energy = v[12];
    }
  return out;
}

std::string DistributedSolver::limitingDescription() const {
  const GlobalId e = halo_->limitingElement();
  if (const GlobalId p = halo_->limitingParticle(); e < 0 && p >= 0)
    return "particle " + std::to_string(p) + " of part '" +
           global_.parts[halo_->particles()->partOf(p)].name + "'";
  if (e < 0) return "nothing";
  return "element " + std::to_string(e) + " of part '" + global_.parts[global_.mesh.part[e]].name +
         "'";
}

}  // namespace ejecta::parallel
