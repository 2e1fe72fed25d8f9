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
#include "core/scene/element_roles.hpp"
#include "kernels/fem/hex8_element_update.hpp"

namespace ejecta::parallel {

namespace {

/// The model's elements whose faces can become contact def's master faces when its surface
/// changes: its part's (with faces = "plain", the plain ones), in increasing id.
std::vector<GlobalId> surfaceElements(const scene::Scene& s, const scene::ContactDef& def) {
  const std::vector<std::uint8_t> plain = def.faces == scene::ContactFaces::Plain
                                              ? scene::plainElements(s)
                                              : std::vector<std::uint8_t>{};
  std::vector<GlobalId> elems;
  for (Index e = 0; e < s.mesh.elementCount(); ++e)
    if (s.mesh.part[e] == def.surface && (plain.empty() || plain[e])) elems.push_back(e);
  return elems;
}

/// Some part converts to SPH: the run has particles, whatever the deck starts with.
bool converts(const scene::Scene& s) {
  for (const scene::Part& p : s.parts)
    if (p.conversion.on) return true;
  return false;
}

}  // namespace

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
    if (!contact::surfaceChanges(global, def)) continue;
    for (const GlobalId e : surfaceElements(global, def)) {
      for (int k = 0; k < 8; ++k) def.model_hexes.push_back(local[global.mesh.conn[8 * e + k]]);
      def.model_hex_ids.push_back(e);
    }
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
  decomposition_ = decompose(global.mesh, comm.size());
  // Every rank holds every contact master node (D-69): its slaves may touch any face; and
  // every tied node and the nodes it is tied to, every rank computing every tie (their forces
  // on an owned node add up in the one-rank order).
  const std::vector<std::vector<Index>> faces = contactFaces(global);
  ties_ = contact::TiedContact::project(global);
  std::vector<GlobalId> masters;
  for (const std::vector<Index>& f : faces) masters.insert(masters.end(), f.begin(), f.end());
  // A surface that erodes or converts exposes inner faces: every node of its elements.
  for (const scene::ContactDef& def : global.contacts)
    if (contact::surfaceChanges(global, def))
      for (const GlobalId e : surfaceElements(global, def))
        masters.insert(masters.end(), &global.mesh.conn[8 * e], &global.mesh.conn[8 * e + 8]);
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
  halo_ = std::make_shared<NodeHalo>(comm, decomposition_, piece_, contactOnlyNodes());
  if (global.particles.size() > 0 || converts(global)) {
    halo_->addParticles(decomposition_.element_rank);
    // The ghost elements with bonded particles: their owners send the particles' reactions
    // on the ghosts' nodes and the SPH heating of the elements (D-72).
    const std::vector<scene::ElementRole> roles = scene::elementRoles(global);
    std::vector<GlobalId> bonded;
    for (std::size_t k = static_cast<std::size_t>(piece_.owned_elements);
         k < piece_.elements.size(); ++k) {
      const scene::ElementRole r = roles[static_cast<std::size_t>(piece_.elements[k])];
      if (r == scene::ElementRole::Adaptable || r == scene::ElementRole::Transition)
        bonded.push_back(piece_.elements[k]);
    }
    halo_->particles()->wantElements(bonded);
  }
  solver_ = driver::makeSolver(local_, backend, threads, halo_);
  // Each gauge's element among this rank's owned ones (elements never change owner).
  gauge_element_.assign(global.gauges.size(), -1);
  gauge_particle_.assign(global.gauges.size(), -1);
  {
    const std::vector<scene::ElementRole> roles = scene::elementRoles(global);  // (again: rare)
    for (const scene::Gauge& g : global.gauges) {
      const scene::ElementRole r = roles[static_cast<std::size_t>(g.element)];
      gauge_converts_.push_back(r == scene::ElementRole::Uncoupled ||
                                r == scene::ElementRole::Adaptable);
    }
  }
  for (Index e = 0; e < piece_.owned_elements; ++e)
    for (std::size_t k = 0; k < global.gauges.size(); ++k)
      if (global.gauges[k].element == piece_.elements[e]) gauge_element_[k] = e;
  followGauges();  // method = "sph": at set-up
}

std::vector<std::uint8_t> DistributedSolver::contactOnlyNodes() const {
  // Kept current every cycle: the nodes of local elements, of ties, and of the surfaces of
  // rigid bodies (every rank moves them) and of surfaces that change (D-77 orients their new
  // faces from every node of the part).
  std::vector<std::uint8_t> kept(piece_.nodes.size(), 0);
  for (const Index n : local_.mesh.conn) kept[n] = 1;
  for (const scene::TiedDef& def : local_.ties)
    for (const scene::TieRecord& t : def.records) {
      kept[t.slave] = 1;
      for (const Index m : t.master) kept[m] = 1;
    }
  for (const scene::ContactDef& def : local_.contacts) {
    const bool rigid = global_.materials[global_.parts[def.surface].material].isRigid();
    if (!rigid && def.model_hexes.empty()) continue;
    for (const Index n : def.segments) kept[n] = 1;
    for (const Index n : def.model_hexes) kept[n] = 1;
  }
  std::vector<std::uint8_t> only(piece_.nodes.size(), 0);
  for (std::size_t k = static_cast<std::size_t>(piece_.owned_nodes); k < only.size(); ++k)
    only[k] = !kept[k];
  return only;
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
