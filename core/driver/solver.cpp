/// \file
/// SolverImpl<Exec>: the State, the systems the phase plan uses, and the cycle protocol
/// (docs/architecture.md): integrate -> advance t -> phase -> forces of the running systems ->
/// step control.
#include "core/driver/solver.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "backends/parallel.hpp"
#include "core/fem/conversion.hpp"
#include "core/fem/hex_system.hpp"
#include "core/fem/node_integrator.hpp"
#include "core/fields/initial_state.hpp"
#include "core/io/checkpoint.hpp"
#include "core/io/deck.hpp"
#include "core/io/histories.hpp"
#include "core/parallel/rank_archive.hpp"
#include "core/sph/sph_system.hpp"

namespace ejecta::driver {

const char* backendName(Backend b) {
  return b == Backend::Serial ? "serial" : "openmp";
}

std::string Solver::limitingDescription() const {
  if (limit_.kind == LimitKind::Contact) return contact_.limitingSlave().describe();
  const LimitingEntity l = limitingEntity();
  if (l.kind == "none") return "nothing";
  if (l.kind == "remote") return "an entity on another rank";
  return l.kind + " " + std::to_string(l.id) + " of part '" + l.name + "'";
}

Solver::LimitingEntity Solver::limitingEntity() const {
  const Index i = limit_.index;
  switch (limit_.kind) {
    case LimitKind::Contact: {
      const contact::LimitingSlave& l = contact_.limitingSlave();
      if (l.id < 0) break;
      return {l.contact.empty() ? "tied" : "contact", l.contact, l.id};
    }
    case LimitKind::Particle:
      return {"particle", scene_.parts[hostRead(particles().part())[i]].name,
              hostRead(particles().globalId())[i]};
    case LimitKind::Element:
      return {"element", scene_.parts[hostRead(hexes().part())[i]].name,
              hostRead(hexes().globalId())[i]};
    case LimitKind::Remote:
      return {"remote", "", -1};
    case LimitKind::None:
      break;
  }
  return {};
}

namespace {

/// "line N: 'old' -> 'new'" for the first line where two deck texts differ (overrides follow
/// the file's text, one per line).
std::string firstDifference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(sa, la));
    const bool hb = static_cast<bool>(std::getline(sb, lb));
    if (!ha && !hb) return "the texts differ";
    // Past the end of one text, name the other's next non-blank line.
    if (!ha) {
      la = "(end)";
      while (lb.empty() && std::getline(sb, lb)) {
      }
    }
    if (!hb) {
      lb = "(end)";
      while (la.empty() && std::getline(sa, la)) {
      }
    }
    if (!ha || !hb || la != lb)
      return "line " + std::to_string(line) + " was '" + la + "', is '" + lb + "'";
  }
}

constexpr const char* kRestartFormat =
    "ejecta-restart-7";  // 5: corrected-gradient fields; 6: conversion handed energies; 7: the
                         // bonded particles' build data per node and element

}  // namespace

void writeRestart(const std::string& path, const scene::Scene& model, Index nodes, Index elements,
                  Index particles, bool writes, const std::function<void(io::H5File*)>& body) {
  if (!writes) {
    body(nullptr);
    return;
  }
  const std::string tmp = path + ".tmp";
  {
    io::H5File h = io::H5File::create(tmp);
    h.attribute("format", std::string(kRestartFormat));
    h.attribute("deck_hash", model.deck_hash);
    h.attribute("nodes", static_cast<std::int64_t>(nodes));
    h.attribute("elements", static_cast<std::int64_t>(elements));
    h.attribute("particles", static_cast<std::int64_t>(particles));
    const std::string& text = model.deck_text;
    h.write("/deck_text", reinterpret_cast<const std::uint8_t*>(text.data()),
            {static_cast<std::uint64_t>(text.size())});
    body(&h);
    h.attribute("complete", std::int64_t{1});  // last: a file cut short lacks it
    h.close();
  }
  std::filesystem::rename(tmp, path);
}

io::H5File openRestart(const std::string& path, const scene::Scene& model, Index nodes,
                       Index elements, bool allow_changed_deck, std::int64_t* particles) {
  auto bad = [&](const std::string& why) {
    throw io::DeckError(path + ":1:1: error: cannot restart from this file: " + why);
  };
  try {
    io::H5File h = io::H5File::open(path);
    if (h.attributeString("format") != kRestartFormat) bad("not an Ejecta restart file");
    if (h.attributeInt64("complete") != 1) bad("incomplete (written by a run that was killed)");
    if (h.attributeInt64("nodes") != nodes || h.attributeInt64("elements") != elements)
      bad("its node and element counts differ from the deck's (" +
          std::to_string(h.attributeInt64("nodes")) + ", " +
          std::to_string(h.attributeInt64("elements")) + " against " + std::to_string(nodes) +
          ", " + std::to_string(elements) + ")");
    if (!allow_changed_deck && h.attributeString("deck_hash") != model.deck_hash) {
      const std::vector<std::uint8_t> old = h.readUInt8("/deck_text");
      bad("it was written by a different deck (hash " + h.attributeString("deck_hash") +
          ", this deck " + model.deck_hash +
          "): " + firstDifference(std::string(old.begin(), old.end()), model.deck_text) +
          "; continue anyway with --restart-changed-deck");
    }
    *particles = h.attributeInt64("particles");
    return h;
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const io::DeckError*>(&e)) throw;
    bad(e.what());
  }
  throw std::logic_error("unreachable");
}

namespace {

template <class Exec>
class SolverImpl final : public Solver {
 public:
  SolverImpl(const scene::Scene& s, std::shared_ptr<RankLinks> links)
      : Solver(s, std::move(links)) {
    const std::vector<Real> target_mass =
        initializeState(s, state_, links_ ? links_->modelSums() : nullptr, links_ != nullptr);
    nodes_.setup(s, state_);
    if (links_) {
      // Ghost nodes as their owners have them: full lumped masses (a rank's ghost elements give
      // only part of theirs) and the initial motion (nodes that only contact's master surface
      // brings to the rank have no element here to take a part's initial velocity from).
      links_->updateGhostMasses(state_.nodes);
      links_->updateGhostNodes(state_.nodes);
    }
    control_.tssf = s.run.tssf;
    control_.dt_max = s.run.dt_max;
    periodic_ = sph::scenePeriodic(s);
    mirror_ = sph::sceneMirror(s);
    if (plan_.uses(scene::kSystemHex)) hex_.setup(s, state_);
    conversion_.setup(s, state_);
    if (plan_.uses(scene::kSystemSph)) {
      const Index deck = state_.particles.size();
      conversion_.addBonded(state_);
      // On ranks each made its owned elements' bonded particles: every rank gets them all.
      if (links_) links_->particleLinks()->shareBonded(state_.particles, deck);
      sph_.setup(s, state_, links_ ? links_->particleLinks() : nullptr);
    }
    if (plan_.uses(scene::kSystemContact))
      contact_.setup(s, state_.nodes, state_.particles, target_mass,
                     links_ ? links_->contactLinks() : nullptr,
                     links_ ? links_->particleLinks() : nullptr);
    if (s.run.method == scene::Method::Sph && conversion_.active()) {
      // All-SPH from the same mesh: every element that can convert does so now.
      convert(conversion_.convertible(state_));
    }
    computeForces(0.0);  // forces and stable step of the initial state
    state_.clock.dt_initial = state_.clock.dt_next;
    state_.budget.initial_total = energies().total;
  }

  void step() override {
    RunClock& c = state_.clock;
    Real dt = c.dt_next;
    const Real remaining = scene_.run.end_time - c.time;
    if (dt > remaining && remaining > 0.0) dt = remaining;
    const Real dt_avg = c.cycle == 0 ? 0.5 * dt : 0.5 * (c.dt_prev + dt);
    // Contact's step half runs whenever the system exists: rigid targets move on, and a phase
    // without contact has no contact force to book.
    const bool contact = plan_.uses(scene::kSystemContact) && !contact_.empty();
    Real& work = state_.budget.external_work;
    if (contact)
      work += contact_.beginStep<Exec>(state_.nodes, state_.particles, dt_avg, dt, gravity());
    work += nodes_.integrate(state_, hex_.cornerForces(), contact_.nodeForces(),
                             sph_.couplingForce(), dt_avg, dt);
    // On ranks the ghost nodes' motion travels while the particles move and the elements that
    // read no ghost node are computed (HexSystem::computeForces completes it).
    if (links_) links_->beginGhostNodes(state_.nodes);
    sph_.heatParents(state_, dt_avg);
    work += sph::integrateParticles<Exec>(state_, state_.particles.contactForce().cview(),
                                          periodic_, mirror_, gravity(), dt_avg, dt);
    if (links_) {
      // The ghosts' motion travels while the elements are computed (computeForces completes
      // it before the first read of a ghost particle).
      if (sph::ParticleLinks* p = links_->particleLinks())
        p->beginRefresh(state_.particles, sph::ParticleLinks::Fields::Motion);
      if (contact) links_->finishGhostNodes(state_.nodes);
    }
    // (after the ghosts moved: a slave's work is against its master nodes' new velocities)
    if (contact) contact_.endStep<Exec>(state_.nodes, state_.particles, dt_avg);
    c.time += dt;
    enterPhase(plan_.at(c.time));
    computeForces(dt);
    c.dt_prev = dt;
    ++c.cycle;
  }

  void birthParticles(Index count,
                      const std::function<void(ParticleState&, Range)>& fill) override {
    if (!plan_.uses(scene::kSystemSph))
      throw std::logic_error("particle births need the SPH system (a scene with particles)");
    ParticleState& P = state_.particles;
    if (links_) P.resize(P.ownedCount(), 0, P.layout());  // births after the owned (ghosts anew)
    fill(P, P.append(count));
    P.sortByPart();
    const bool contact = plan_.uses(scene::kSystemContact);
    if (contact) contact_.particlesChanged(P);  // newborn slaves join; the sides by the new order
    if (sph_.populationChanged(state_) && contact) contact_.particlesChanged(P);  // migrated
  }

  Energies energies() const override {
    return diagnostics::computeEnergies<Exec>(state_, sources());
  }
  std::vector<PartSums> partSums() const override {
    return diagnostics::computePartSums<Exec>(state_, sources(),
                                              static_cast<Index>(scene_.parts.size()));
  }

  void writeCheckpoint(const std::string& path) override {
    writeRestart(path, scene_, state_.nodes.size(), state_.hexes.size(), state_.particles.size(),
                 true, [&](io::H5File* h) {
                   io::CheckpointWriter w(*h);
                   archive(w);
                 });
  }

  void readCheckpoint(const std::string& path, bool allow_changed_deck) override {
    std::int64_t np = 0;
    const io::H5File h = openRestart(path, scene_, state_.nodes.size(), state_.hexes.size(),
                                     allow_changed_deck, &np);
    try {
      if (np > 0 && !plan_.uses(scene::kSystemSph))
        throw io::DeckError(path + ":1:1: error: cannot restart from this file: it holds " +
                            std::to_string(np) + " particles and the deck runs no SPH");
      // Sized from the file: births change the particle count after set-up.
      state_.particles.resize(static_cast<Index>(np), 0, state_.particles.layout());
      io::CheckpointReader r(h);
      archive(r);
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const io::DeckError*>(&e)) throw;
      throw io::DeckError(path + ":1:1: error: cannot restart from this file: " + e.what());
    }
    state_.particles.rebuildGroups();
    phase_ = plan_.at(state_.clock.time);
    if (plan_.uses(scene::kSystemSph) && state_.particles.size() > 0) sph_.restore(state_);
    if (conversion_.active()) conversion_.restore(state_);
    if (plan_.uses(scene::kSystemContact)) contact_.surfacesRestored(state_.hexes);
  }

  void archiveTo(parallel::RankArchiveWriter& w) override { archive(w); }
  void archiveFrom(parallel::RankArchiveReader& r) override {
    // Every rank reads every particle (the file's rows); the SPH restore keeps its share.
    if (r.modelParticles() > 0)
      state_.particles.resize(r.modelParticles(), 0, state_.particles.layout());
    archive(r);
    state_.particles.rebuildGroups();
    phase_ = plan_.at(state_.clock.time);
    if (plan_.uses(scene::kSystemSph) && r.modelParticles() > 0) sph_.restore(state_);
    if (conversion_.active()) conversion_.restore(state_);
    // Particle slaves' records waited by global id for the share the restore kept; then the
    // faces near this rank's slaves and their held springs' (D-79).
    if (plan_.uses(scene::kSystemContact)) {
      contact_.particlesChanged(state_.particles);
      contact_.restoredOnRanks(state_.nodes, state_.particles);
    }
  }

  int threads() const override { return Exec::concurrency(); }
  const sph::NeighborSearch& neighbors() const override { return sph_.neighbors(); }

 private:
  const Real* gravity() const { return scene_.run.gravity.data(); }
  /// Particles here, or (a rank of a distributed run, whatever its share) in the model.
  bool modelHasParticles() const {
    return state_.particles.size() > 0 || (links_ && links_->particleLinks());
  }
  bool running(unsigned bit) const { return (plan_.phases[phase_].systems & bit) != 0; }

  diagnostics::EnergySources sources() const {
    diagnostics::EnergySources src;
    src.group_hourglass = &hex_.groupHourglassWork();
    src.group_viscous = &hex_.groupViscousWork();
    src.part_conversion = &conversion_.energyByPart();
    src.part_converted_kinetic = &conversion_.handedKineticByPart();
    src.part_converted_internal = &conversion_.handedInternalByPart();
    src.contact = contact_.energy();
    src.target_kinetic = contact_.targetKinetic();
    return src;
  }

  /// Phase k from here on: systems that stop leave no force behind.
  void enterPhase(std::size_t k) {
    if (k == phase_) return;
    const unsigned was = plan_.phases[phase_].systems, now = plan_.phases[k].systems;
    const unsigned stopped = was & ~now;
    if (stopped & scene::kSystemHex) hex_.clearForces();
    if (stopped & scene::kSystemSph) sph_.clearForces(state_);
    if (stopped & scene::kSystemContact) contact_.clearForces(state_.particles);
    phase_ = k;
  }

  /// The cycle protocol's force half, at the new state for the step dt just taken: elements,
  /// particles (neighbour upkeep first; a re-sort invalidates contact's particle lists), the
  /// step from their limits, then contact on that step.
  void computeForces(Real dt) {
    StepLimit hex, sph;
    if (running(scene::kSystemHex)) {
      hex = links_
                ? hex_.computeForces(state_, dt, [this] { links_->finishGhostNodes(state_.nodes); })
                : hex_.computeForces(state_, dt);
      finishParticleMotion();
      sph_.ride(state_);  // bonded particles of awake parents onto this state
      // After the element pass (the triggers see this state's strain), before the particles'.
      if (conversion_.active() && dt > 0.0) convertElements();
      if (conversion_.erodes() && dt > 0.0) erodeElements();
      // (on ranks collective, every cycle: another rank's elements may have left a surface)
      if (plan_.uses(scene::kSystemContact) &&
          (links_ ? contact_.surfacesChange() : hex_.erodedInPass() > 0))
        contact_.elementsEroded(state_.hexes, state_.nodes);
    }
    if (links_) links_->finishGhostNodes(state_.nodes);  // (a phase without elements)
    finishParticleMotion();
    // (after conversion: particles born in this pass take part in it)
    // (a rank of a distributed run that holds no particle now still takes part: the upkeep and
    // the refreshes are collective)
    const bool sph_runs = running(scene::kSystemSph) && modelHasParticles();
    if (sph_runs) {
      // A re-sort: contact's slaves keep their held records (they follow the particles).
      if (sph_.maintainNeighbors(state_, dt)) contact_.particlesChanged(state_.particles);
      sph = sph_.computeForces(state_, dt);
    }
    limit_ = control_.combine(hex, sph);
    if (links_) links_->reduceStep(limit_, state_);
    RunClock& c = state_.clock;
    if (limit_.kind == LimitKind::None && control_.dt_max > 0.0) {
      // Nothing limits the step but max_time_step does (a cold gas in uniform motion).
      limit_.dt = control_.dt_max;
    } else if (limit_.kind == LimitKind::None && (!sph_runs || c.cycle > 0)) {
      // Nothing limits (every element eroded, only ballistic motion, every particle dead): the
      // last step.
      if (c.cycle == 0 && dt == 0.0)
        throw io::DeckError(scene_.deck_path +
                            ":1:1: error: the scene has no deformable element to integrate");
      limit_.dt = c.dt_prev > 0.0 ? c.dt_prev : dt;
      const bool contact_acts = running(scene::kSystemContact) && contact_.hasContacts();
      if (running(scene::kSystemHex) && state_.particles.size() == 0 && !contact_acts)
        end_reason_ = "nothing left to integrate: no deformable element is left (" +
                      std::to_string(erodedCount()) + " eroded) and there are no particles";
    }
    c.dt_next = limit_.dt;
    if (running(scene::kSystemContact)) contactStep(dt);
    checkStepFloor();
  }

  /// On ranks: the ghost particles' motion, posted after the integration, written (a no-op
  /// when none is in flight: set-up, one rank).
  void finishParticleMotion() {
    if (links_)
      if (sph::ParticleLinks* p = links_->particleLinks()) p->finishRefresh(state_.particles);
  }

  /// FEM -> SPH conversion at the new state, after the element pass: the due elements become
  /// particles (births) with this state's stress and energy, retire, leave the contact
  /// surfaces and stop loading their nodes.
  void convertElements() { convert(conversion_.due(state_)); }
  void convert(const std::vector<Index>& elems) {
    if (links_) return convertOnRanks(elems);
    if (elems.empty()) return;
    // Bonded particles of adaptable elements are freed in place; uncoupled elements make new
    // particles (births, which also tell the systems of the freed ones).
    const Index released = conversion_.release(state_, elems);
    const Index born = conversion_.particleCount(state_, elems);
    if (born > 0) {
      birthParticles(born,
                     [&](ParticleState& P, Range r) { conversion_.fill(state_, elems, P, r); });
    } else if (released > 0) {
      ParticleState& P = state_.particles;
      sph_.populationChanged(state_);
      if (plan_.uses(scene::kSystemContact)) {
        contact_.particlesChanged(P);  // released ones become slaves
      }
    }
    followGauges(elems);
    conversion_.retire(state_, elems);
    hex_.clearElementForces(elems);
    if (plan_.uses(scene::kSystemContact)) contact_.elementsEroded(state_.hexes, state_.nodes);
  }

  /// convert() on a rank of a distributed run (collective: every rank takes part when any
  /// converts). Every rank retires its elements that fire, ghosts too (for their nodes'
  /// masses), in global id order (the one-rank order of the nodes' mass updates); the owners
  /// free their bonded particles and make the new particles, with the global ids the one-rank
  /// run gives them (the births redistribute both).
  void convertOnRanks(std::vector<Index> elems) {
    const auto gid = hostRead(state_.hexes.globalId());
    std::sort(elems.begin(), elems.end(), [&](Index a, Index b) { return gid[a] < gid[b]; });
    sph::ParticleLinks* links = links_->particleLinks();
    if (!(links->max(elems.empty() ? 0.0 : 1.0) > 0.0)) return;
    std::vector<Index> mine;  // owned: their particles are born here
    for (const Index e : elems)
      if (e < state_.hexes.ownedCount()) mine.push_back(e);
    std::vector<GlobalId> parents;
    std::vector<Index> counts, parts;
    {
      const auto part = hostRead(state_.hexes.part());
      const std::vector<Index> n = conversion_.particlesPerElement(state_, mine);
      for (std::size_t k = 0; k < mine.size(); ++k)
        if (n[k] > 0)
          parents.push_back(gid[mine[k]]), counts.push_back(n[k]), parts.push_back(part[mine[k]]);
    }
    const std::vector<GlobalId> first = links->birthIds(parents, counts, parts);
    const Index born = std::accumulate(counts.begin(), counts.end(), Index(0));
    conversion_.release(state_, mine);  // (owned bonded particles; they migrate with the births)
    birthParticles(born, [&](ParticleState& P, Range r) {
      conversion_.fill(state_, mine, P, r);  // parent by parent, as the ids
      auto id = hostEdit(P.globalId());
      Index i = r.begin;
      for (std::size_t k = 0; k < first.size(); ++k)
        for (Index c = 0; c < counts[k]; ++c) id[i++] = first[k] + c;
    });
    conversion_.retire(state_, elems);
    hex_.clearElementForces(elems);
    // A ghost node whose local elements all converted has no mass here; its owner's is right.
    links_->updateGhostMasses(state_.nodes);
  }

  /// A gauge whose element converts in this pass follows the particle its material became at
  /// the tracer: of the element's particles (born or released in this pass: their parent is
  /// the element), the one nearest the tracer's point of the element.
  void followGauges(const std::vector<Index>& elems) {
    if (scene_.gauges.empty()) return;
    const std::set<Index> converting(elems.begin(), elems.end());
    const ParticleState& P = state_.particles;
    const auto status = hostRead(P.status());
    const auto xp = hostRead(P.position());
    const auto id = hostRead(P.globalId());
    const auto parent = hostRead(P.parent());
    const std::vector<io::GaugeSample> tracers = io::gaugeSamples(scene_, state_, {});
    for (std::size_t k = 0; k < scene_.gauges.size(); ++k) {
      const scene::Gauge& g = scene_.gauges[k];
      if (gauge_particle_[k] >= 0 || !converting.count(g.element)) continue;
      const Real* at = tracers[k].x;
      Real best = std::numeric_limits<Real>::infinity();
      for (Index i = 0; i < P.size(); ++i) {
        if (status[i] != kParticleBorn || parent[i] != g.element) continue;
        Real d2 = 0.0;
        for (int a = 0; a < 3; ++a) d2 += (xp[3 * i + a] - at[a]) * (xp[3 * i + a] - at[a]);
        // (ties: the lowest id, as a distributed run's min-loc decides)
        if (d2 < best || (d2 == best && id[i] < gauge_particle_[k]))
          best = d2, gauge_particle_[k] = id[i];
      }
    }
  }

  /// Erosion by a limit ([[part]] erosion): the elements stop loading their nodes (which keep
  /// their mass) and leave the contact surfaces, as an inverted element of an
  /// erode_on_failure part does.
  void erodeElements() {
    const std::vector<Index> elems = conversion_.dueForErosion(state_);
    if (elems.empty()) return;
    {
      auto status = hostEdit(state_.hexes.status());
      for (Index e : elems) status[e] = fem::kEroded;
    }
    hex_.clearElementForces(elems);
    if (plan_.uses(scene::kSystemContact) && !links_)  // (on ranks: in computeForces)
      contact_.elementsEroded(state_.hexes, state_.nodes);
  }

  /// A step below min_time_step_ratio x the initial step is a numerical failure (the mesh or
  /// a particle has collapsed; running on would take forever).
  void checkStepFloor() const {
    const RunClock& c = state_.clock;
    const Real floor = scene_.run.min_step_ratio * c.dt_initial;
    if (!(c.dt_initial > 0.0) || !(c.dt_next < floor)) return;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the time step fell to %.4e s, below %.3g of the initial step %.4e s "
                  "(min_time_step_ratio), limited by ",
                  c.dt_next, scene_.run.min_step_ratio, c.dt_initial);
    std::ostringstream os;
    os << buf << limitingDescription() << " at t = " << c.time << " s (cycle " << c.cycle << ")";
    const bool entity = limit_.kind == LimitKind::Element || limit_.kind == LimitKind::Particle;
    const Index part = !entity ? -1
                       : limit_.kind == LimitKind::Element
                           ? hostRead(state_.hexes.part())[limit_.index]
                           : hostRead(state_.particles.part())[limit_.index];
    throw NumericalFailure(os.str(), entity ? limit_.index : -1, part, c.time);
  }

  /// Contact forces on the coming step. The stiffness is built on the step the forces will act
  /// over; that step may not exceed last pass's contact limit either (the limit of this pass
  /// applies from here on), so it never grows past what the stiffness assumed.
  void contactStep(Real dt_last) {
    RunClock& c = state_.clock;
    if (contact_.hasContacts()) {
      bool limits = false;
      Real dt_est = c.dt_next;
      if (c.cycle > 0 && contact_limit_ < dt_est) {
        dt_est = contact_limit_;
        limits = true;
      }
      contact_limit_ = contact_.update<Exec>(state_.nodes, state_.particles, dt_est, dt_last);
      c.dt_next = dt_est;
      if (contact_limit_ < c.dt_next) {
        c.dt_next = contact_limit_;
        limits = true;
      }
      if (limits) limit_ = {c.dt_next, LimitKind::Contact, -1};
      limit_.dt = c.dt_next;
    }
    contact_.sampleProbes(state_.particles);
  }

  /// Everything the next cycle reads: one description for both directions.
  template <class Ar>
  void archive(Ar& ar) {
    const bool particles = modelHasParticles();
    state_.archive(ar, particles);
    Index kind = static_cast<Index>(limit_.kind);
    ar.scalar("limit_kind", kind), ar.scalar("limit_index", limit_.index);
    ar.scalar("contact_limit", contact_limit_);
    limit_.kind = static_cast<LimitKind>(kind);
    limit_.dt = state_.clock.dt_next;  // the step control's result is the next step
    hex_.archive(ar);
    if (conversion_.active()) conversion_.archive(ar);
    if (particles && plan_.uses(scene::kSystemSph)) sph_.archive(ar);
    contact_.archive(ar);
    for (std::size_t k = 0; k < gauge_particle_.size(); ++k)
      ar.scalar("gauge/" + std::to_string(k) + "/particle", gauge_particle_[k]);
  }

  fem::NodeIntegrator<Exec> nodes_;
  fem::HexSystem<Exec> hex_;
  fem::Conversion conversion_;
  sph::SphSystem<Exec> sph_;
  sph::Periodic periodic_{};
  sph::Mirror mirror_{};
  StepControl control_;
  Real contact_limit_ = 0;  ///< the contact step limit of the last pass
};

}  // namespace

std::unique_ptr<Solver> makeSolver(const scene::Scene& s, Backend backend, int threads,
                                   std::shared_ptr<RankLinks> links) {
  return withSpace(backendName(backend), threads, [&](auto space) -> std::unique_ptr<Solver> {
    return std::make_unique<SolverImpl<decltype(space)>>(s, links);
  });
}

}  // namespace ejecta::driver
