/// \file
/// SphSystem<Exec>: per-part set-up, neighbour upkeep and the SPH force pass.
#include "core/sph/sph_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "backends/parallel.hpp"
#include "core/diagnostics/numerical_failure.hpp"
#include "core/io/deck.hpp"
#include "core/sph/pair_passes.hpp"
#include "kernels/sph/bonded.hpp"

namespace ejecta::sph {

Periodic scenePeriodic(const scene::Scene& s) {
  Periodic p{};
  for (int a = 0; a < 3; ++a) {
    p.on[a] = s.sph.periodic[a] ? 1 : 0;
    p.lo[a] = s.sph.periodic_lo[a];
    p.len[a] = s.sph.periodic_len[a];
  }
  return p;
}

Mirror sceneMirror(const scene::Scene& s) {
  Mirror m{};
  for (const scene::SymmetryPlane& p : s.symmetry) {
    m.on[p.axis] = 1;
    m.at[p.axis] = p.at;
    m.side[p.axis] = p.side;
  }
  return m;
}

template <class Exec>
void SphSystem<Exec>::setup(const scene::Scene& s, State& st, ParticleLinks* links) {
  scene_ = &s;
  links_ = links;
  n_elements_ = st.hexes.size();
  const ParticleState& P = st.particles;
  for (const scene::Part& part : s.parts)
    models_.push_back(scene::deviceModel(s.materials[part.material]));
  part_params_.resize(kPartStride * static_cast<Index>(s.parts.size()));
  {
    auto pp = hostEdit(part_params_);
    for (Index p = 0; p < static_cast<Index>(s.parts.size()); ++p) {
      const scene::SphSettings& sp = s.parts[p].sph;
      pp[kPartStride * p + 0] = sp.alpha;
      pp[kPartStride * p + 1] = sp.beta;
      pp[kPartStride * p + 2] = sp.artificial_stress;
      pp[kPartStride * p + 3] = sp.kernel;
      pp[kPartStride * p + 4] = sp.gradient_correction ? 1.0 : 0.0;
      pp[kPartStride * p + 5] = sp.summation_density ? 1.0 : 0.0;
      pp[kPartStride * p + 6] = sp.conductivity;
      pp[kPartStride * p + 7] = sp.reconstruct_viscosity ? 1.0 : 0.0;
      pp[kPartStride * p + 8] = sp.hmin;
      pp[kPartStride * p + 9] = sp.hmax;
      conduction_ |= sp.conductivity > 0.0;
      reconstruct_ |= sp.reconstruct_viscosity;
      part_memory_.push_back(sp.memory);
    }
  }
  // One kernel for every particle part (the usual case) spares the pair loops the lookup. The
  // parts that hold particles now or will by conversion count.
  std::vector<Index> parts;
  for (const ParticleGroup& g : P.groups()) parts.push_back(g.part);
  for (Index p = 0; p < static_cast<Index>(s.parts.size()); ++p)
    if (s.parts[p].conversion.on) parts.push_back(p);
  uniform_kernel_ = parts.empty() ? 0 : s.parts[parts.front()].sph.kernel;
  for (Index p : parts)
    if (s.parts[p].sph.kernel != uniform_kernel_) uniform_kernel_ = -1;
  // Likewise one viscosity (alpha, beta) spares the force loop j's part.
  same_viscosity_ = true;
  for (Index p : parts)
    same_viscosity_ &= s.parts[p].sph.alpha == s.parts[parts.front()].sph.alpha &&
                       s.parts[p].sph.beta == s.parts[parts.front()].sph.beta;
  // The skin from the smallest h now or of any particle conversion can make (from the
  // element's undeformed volume): fixed for the run, so a restart rebuilds the same lists.
  Real h_min = std::numeric_limits<Real>::max();
  {
    const auto h = hostRead(P.smoothingLength());
    for (Index i = 0; i < P.size(); ++i) h_min = std::min(h_min, h[i]);
    const auto part_of = hostRead(st.hexes.part());
    const auto v0 = hostRead(st.hexes.initialVolume());
    for (Index e = 0; e < st.hexes.size(); ++e) {
      const scene::Part& part = s.parts[part_of[e]];
      if (!part.conversion.on) continue;
      const Real n = static_cast<Real>(part.conversion.nq);
      h_min = std::min(h_min, part.sph.cslh * std::cbrt(v0[e] / (n * n * n)));
    }
  }
  skin_ = s.sph.skin * h_min;
  periodic_ = scenePeriodic(s);
  mirror_ = sceneMirror(s);
  // (every rank holds every particle until here, the bonded ones too: the kernel, the skin
  // and whether the model has bonding are the same on all)
  has_bonding_ = P.countWithStatus(kParticleBonded) > 0;
  if (links_)
    links_->adopt(st.particles, st.particles.position(), st.particles.smoothingLength(), skin_,
                  mirror_, periodic_);
  bond_bounds_.resize(kBondStride * static_cast<Index>(s.parts.size()));
  {
    auto bb = hostEdit(bond_bounds_);
    for (Index p = 0; p < static_cast<Index>(s.parts.size()); ++p) {
      bb[kBondStride * p] = s.parts[p].sph.hmin;
      bb[kBondStride * p + 1] = s.parts[p].sph.hmax;
    }
  }
  if (links_ && has_bonding_) {
    // The ghost elements whose owners send their bonded particles' reactions and heating.
    const auto gid = hostRead(st.hexes.globalId());
    std::vector<Index> local;
    for (const GlobalId g : links_->wantedElements()) local.push_back(st.hexes.localIndex(gid, g));
    assignFromHost<Index>(wanted_elems_, local);
  }
  indexBonded(st);
  buildNeighbors(st);
}

template <class Exec>
void SphSystem<Exec>::buildNeighbors(State& st) {
  ride(st, true);  // every bonded particle in its place for the grids
  const ParticleState& P = st.particles;
  // A periodic axis must be longer than twice the largest interaction radius, or a particle
  // would meet two images of one neighbour (only the nearest is summed).
  Real h_max = 0.0;
  {
    const auto h = P.smoothingLength().cview();
    parallel_reduce<Exec>(
        "ejecta::sph::largest_h", P.all(), [=](Index i, Real& m) { m = h[i] > m ? h[i] : m; },
        Max<Real>(h_max));
    h_max = std::max(h_max, 0.0);
    if (links_) h_max = links_->max(h_max);  // the model's: every rank decides alike
  }
  for (int a = 0; a < 3; ++a)
    if (periodic_.on[a] && 2.0 * (2.0 * h_max + skin_) > periodic_.len[a]) {
      std::ostringstream os;
      os << "the periodic length along "
         << "xyz"[a] << " (" << periodic_.len[a]
         << " m) is shorter than twice the largest interaction radius 2 h + skin ("
         << 2.0 * h_max + skin_ << " m)";
      if (st.clock.cycle == 0) throw io::DeckError(scene_->deck_path + ":1:1: error: " + os.str());
      throw NumericalFailure(os.str() + " at t = " + std::to_string(st.clock.time) + " s", -1, -1,
                             st.clock.time);
    }
  neighbors_.build<Exec>(P.position(), P.smoothingLength(), P.part(), P.status(), P.globalId(),
                         part_memory_, skin_, periodic_, mirror_, P.ownedCount(), links_,
                         shapes(P));
  bool died = markDead(st);
  if (links_) {
    died = links_->max(died ? 1.0 : 0.0) > 0.0;  // every rank rebuilds, or none
    if (died) links_->refresh(st.particles, ParticleLinks::Fields::Status);
  }
  if (died) {
    // Out of the grids before anyone sums over them (one build on the upkeep's count).
    neighbors_.build<Exec>(P.position(), P.smoothingLength(), P.part(), P.status(), P.globalId(),
                           part_memory_, skin_, periodic_, mirror_, P.ownedCount(), links_,
                           shapes(P));
    neighbors_.uncountBuild();
  }
  markAwake(st, true);
  indexPasses(st);
}

template <class Exec>
bool SphSystem<Exec>::markDead(State& st) {
  const scene::SphConfig& c = scene_->sph;
  if (!c.dead_above && !c.dead_isolated && c.dead_expansion == 0.0) return false;
  ParticleState& P = st.particles;
  const auto count = hostRead(neighbors_.countArray());
  const auto x = hostRead(P.position());
  const auto rho = hostRead(P.density());
  const auto part = hostRead(P.part());
  std::vector<Real> rho_dead(scene_->parts.size(), 0.0);  // per part: dead below this density
  if (c.dead_expansion > 0.0)
    for (std::size_t p = 0; p < rho_dead.size(); ++p)
      rho_dead[p] = scene_->materials[scene_->parts[p].material].density() / c.dead_expansion;
  auto status = hostEdit(P.status());
  auto a = hostEdit(P.acceleration());
  auto heating = hostEdit(P.heating());
  Index fresh = 0;
  // Owned particles only: a rank's ghosts have no lists (their owners decide; the statuses go
  // to the ghosts before the rebuild).
  for (Index i = 0; i < P.ownedCount(); ++i) {
    if (status[i] != kParticleActive) continue;
    const bool above = c.dead_above && x[3 * i + 2] > *c.dead_above;
    const bool expanded = rho[i] < rho_dead[static_cast<std::size_t>(part[i])];
    if (above || expanded || (c.dead_isolated && count[i] == 0)) {
      status[i] = kParticleDead;
      for (int k = 0; k < 3; ++k) a[3 * i + k] = 0.0;
      heating[i] = 0.0;
      ++fresh;
    }
  }
  dead_count_ += fresh;
  return fresh > 0;
}

template <class Exec>
bool SphSystem<Exec>::maintainNeighbors(State& st, Real dt) {
  ParticleState& P = st.particles;
  // Bonded particles alone need no lists (no pair is formed): they are built when a free
  // particle appears (populationChanged).
  // (a rank of a distributed run takes part whatever it holds: the upkeep is collective)
  if ((free_count_ == 0 && !links_) || !(dt > 0.0)) return false;
  Real moved = neighbors_.motion<Exec>(P.position(), P.smoothingLength(), P.status(), shapes(P));
  if (links_) moved = links_->max(moved);  // every rank builds at the same cycle
  if (!(2.0 * moved >= neighbors_.skin()) && !bondedStale(st, moved)) return false;
  bool permuted = false;
  const Index every = scene_->sph.reorder;
  if (links_) {
    // Migration and new ghosts (the owned particles by part and id: the lists' order by id
    // makes the storage order immaterial to the sums), chosen with every bonded particle in
    // its place.
    rideOwned(st, true);
    links_->redistribute(P, skin_, mirror_, periodic_, neighbors_.countArray());
    indexBonded(st);  // the counts of the new population
    permuted = true;  // other ranks' particles arrived, ours left: contact's slaves change
  } else if (every > 0 && (neighbors_.stats().builds % every) == 0) {
    // Particles in cell order within each part (groups keep their ranges).
    P.permute(neighbors_.cellOrder(P.position(), P.smoothingLength(), P.part()));
    permuted = true;
    indexBonded(st);
  }
  buildNeighbors(st);
  return permuted;
}

template <class Exec>
SphViews SphSystem<Exec>::views(State& st) {
  ParticleState& P = st.particles;
  SphViews v;
  v.x = P.position().cview();
  v.v = P.velocity().cview();
  v.mass = P.mass().cview();
  v.density = P.density().view();
  v.volume = P.volume().view();
  v.h = P.smoothingLength().view();
  v.stress = P.stress().view();
  v.energy = P.energy().view();
  v.heating = P.heating().view();
  v.visc_a = P.viscousAcceleration().view();
  v.plastic_strain = P.plasticStrain().view();
  v.grad_v = P.velocityGradient().view();
  v.div_v = P.velocityDivergence().view();
  v.sound_speed = P.soundSpeed().view();
  v.art_stress = P.artificialStress().view();
  v.correction = P.gradientCorrection().view();
  v.corrected_stress = P.correctedStress().view();
  v.summed_density = P.summedDensity().view();
  v.h_shape = P.smoothingShape().view();
  v.a = P.acceleration().view();
  v.history = P.history().view();
  v.h0 = P.initialSmoothingLength().cview();
  v.spacing = P.spacing().cview();
  v.part = P.part().cview();
  v.fixed = P.fixedAxes().cview();
  v.status = P.status().cview();
  v.offset = neighbors_.offsets();
  v.count = neighbors_.counts();
  v.list = neighbors_.list();
  v.part_params = part_params_.cview();
  v.kernel = uniform_kernel_;
  v.conduction = conduction_;
  v.reconstruct = reconstruct_;
  v.same_viscosity = same_viscosity_;
  v.periodic = periodic_;
  v.mirror = mirror_;
  return v;
}

template <class Exec>
driver::StepLimit SphSystem<Exec>::computeForces(State& st, Real dt) {
  ParticleState& P = st.particles;
  if (free_count_ == 0 && !links_) {
    // Bonded particles alone: no pair, no force.
    clearForces(st);
    return {};
  }
  SphViews v = views(st);
  const bool all = bonded_count_ == 0 && dead_count_ == 0;  // else over pass_ids_
  // Pair sums for the owned particles; a rank's ghosts take their rates from their owners and
  // recompute the per-particle passes (material, corrected stress) that their owners do.
  const Index n = P.size(), n_owned = P.ownedCount();
  const View<const Index> ids = pass_ids_.cview();
  // The gradient takes every particle's mid-step volume and smoothing length (SphMidStep), the
  // bonded ones' included, before any reads them.
  SphViews vg = v;
  mid_volume_.resize(n);
  mid_h_.resize(n);
  parallel_for<Exec, kMinParallelHeavy>(
      "ejecta::sph::mid_step", Range{0, n},
      SphMidStep{P.volume().cview(), P.smoothingLength().cview(), v.h0,
                 P.velocityGradient().cview(), P.velocityDivergence().cview(), v.part_params,
                 v.part, v.status, v.fixed, mid_volume_.view(), mid_h_.view(), 0.5 * dt});
  vg.volume = mid_volume_.view();
  vg.h = mid_h_.view();
  const bool fused = !P.layout().velocity_gradient;  // L not kept: one gradient-material pass
  if (pass_cut_.empty() || pass_cut_all_ != all ||
      pass_cut_.back() != (all ? n_owned : ids.size()) ||
      (fused && group_cut_.size() != P.groups().size())) {
    const auto threads = static_cast<Index>(Exec::concurrency());
    pass_cut_ = pairPassCuts(all, Range{0, n_owned}, ids, v.count, threads);
    pass_cut_all_ = all;
    group_cut_.clear();
    if (fused)
      for (const ParticleGroup& grp : P.groups())
        group_cut_.push_back(pairPassCuts(all, grp.range, ids, v.count, threads));
  }
  const std::vector<Index>& cut = pass_cut_;
  // launch(the material update of part `grp`'s particles: SphMaterial<its model>).
  auto overModel = [&](const ParticleGroup& grp, const auto& launch) {
    const scene::Part& part = scene_->parts[grp.part];
    SphStepParams p{dt,
                    st.clock.time,
                    part.sph.hmin,
                    part.sph.hmax,
                    part.sph.artificial_stress,
                    part.sph.summation_density,
                    P.historyStride(),
                    part.conversion.max_aspect};
    std::visit(
        [&](const auto& model) {
          launch(SphMaterial<std::decay_t<decltype(model)>>{v, p, model});
        },
        models_[grp.part]);
  };
  if (fused) {
    for (std::size_t g = 0; g < P.groups().size(); ++g)
      overModel(P.groups()[g], [&](const auto& mat) {
        using M = std::decay_t<decltype(mat.model)>;
        overPairPass<Exec>("ejecta::sph::gradient_material", all, group_cut_[g], ids,
                           SphGradientMaterial<M>{SphGradient{vg, dt}, mat});
      });
  } else {
    overPairPass<Exec>("ejecta::sph::velocity_gradient", all, cut, ids, SphGradient{vg, dt});
    auto material = [&](Range r) {
      for (const ParticleGroup& grp : P.groups()) {
        const Range in{std::max(grp.range.begin, r.begin), std::min(grp.range.end, r.end)};
        if (in.begin >= in.end) continue;
        overModel(grp, [&](const auto& mat) {
          using M = std::decay_t<decltype(mat.model)>;
          if constexpr (!std::is_same_v<M, std::monostate>)
            parallel_for<Exec, kMinParallelHeavy>("ejecta::sph::material", in, mat);
        });
      }
    };
    // On ranks the ghosts' rates travel while the owned particles' material runs; the ghosts'
    // then runs on the rates their owners computed.
    if (links_) links_->beginRefresh(P, ParticleLinks::Fields::Rates);
    material(Range{0, n_owned});
    if (links_) links_->finishRefresh(P);
    material(Range{n_owned, n});
  }
  if (!v.corrected_stress.empty())  // sigma M^-1 of the particles the force pass reads
    // (a rank's ghosts too: the force pass reads their corrected stress)
    overPassParticles<Exec>("ejecta::sph::corrected_stress", all || links_, n, ids,
                            SphCorrectedStress{v});
  SphForceParams fp;
  for (int i = 0; i < 3; ++i) fp.gravity[i] = scene_->run.gravity[i];
  fp.cfl = scene_->sph.cfl;
  fp.art_stress = P.artificialStress().size() > 0 ? 1 : 0;
  ValLoc<Real> best = MinLoc<Real>::identity();
  overPairPass<Exec>("ejecta::sph::force", all, cut, ids, SphForce{v, fp}, MinLoc<Real>(best));
  if (best.loc >= 0 && best.val < 0.0) reportFailure(st, best.loc);
  bondedReactions(st);
  if (born_) {
    const auto status = P.status().view();
    parallel_for<Exec>("ejecta::sph::born_to_active", P.all(), [=](Index i) {
      if (status[i] == kParticleBorn) status[i] = kParticleActive;
    });
    born_ = false;
  }
  if (best.loc < 0) return {};
  return {best.val, driver::LimitKind::Particle, best.loc};
}

template <class Exec>
bool SphSystem<Exec>::populationChanged(State& st) {
  born_ = true;
  // On ranks the newborn go to their regions' owners and the ghosts are chosen anew, with
  // every bonded particle in its place (the lists are built here, as on one rank).
  if (links_) {
    indexBonded(st);  // (births and releases changed the particles)
    rideOwned(st, true);
    links_->redistribute(st.particles, skin_, mirror_, periodic_, neighbors_.countArray());
  }
  indexBonded(st);
  buildNeighbors(st);
  return links_ != nullptr;
}

template <class Exec>
void SphSystem<Exec>::restore(State& st) {
  // A rank of a distributed run read every particle: it keeps its share as it was chosen at
  // the archived build (by the build's positions), with that build's positions and lengths.
  if (links_)
    neighbors_.keepBuild(links_->adopt(st.particles, neighbors_.xBuild(), neighbors_.hBuild(),
                                       skin_, mirror_, periodic_));
  indexBonded(st);
  gatherBuild();  // the bond nodes' build positions and the elements' volume limits
  neighbors_.restore<Exec>(st.particles.part(), st.particles.status(), st.particles.globalId(),
                           part_memory_, skin_, periodic_, mirror_, st.particles.ownedCount(),
                           links_);
  markAwake(st, false);
  indexPasses(st);
  // The reactions of the interrupted run's last force pass, from its archived accelerations,
  // gradients and heating (on ranks collective).
  if (free_count_ > 0 || links_) bondedReactions(st);
}

template <class Exec>
void SphSystem<Exec>::reportFailure(const State& st, Index i) const {
  const ParticleState& P = st.particles;
  std::ostringstream os;
  os.precision(6);
  const Index part = hostRead(P.part())[i];
  os << "particle " << hostRead(P.globalId())[i] << " of part '" << scene_->parts[part].name
     << "' has a non-finite state at t = " << st.clock.time << " s (cycle " << st.clock.cycle
     << ")";
  throw NumericalFailure(os.str(), i, part, st.clock.time);
}

template <class Exec>
Real integrateParticles(State& st, View<const Real> contact_force, const Periodic& periodic,
                        const Mirror& mirror, const Real gravity[3], Real dt_avg, Real dt_new) {
  ParticleState& P = st.particles;
  if (P.size() == 0) return 0.0;
  SphIntegrate f;
  f.x = P.position().view();
  f.v = P.velocity().view();
  f.energy = P.energy().view();
  f.a = P.acceleration().cview();
  f.contact_force = contact_force;
  f.heating = P.heating().cview();
  f.visc_a = P.viscousAcceleration().cview();
  f.mass = P.mass().cview();
  f.fixed = P.fixedAxes().cview();
  f.status = P.status().cview();
  f.dt_avg = dt_avg;
  f.dt = dt_new;
  for (int i = 0; i < 3; ++i) f.gravity[i] = gravity[i];
  f.periodic = periodic;
  f.mirror = mirror;
  Real work = 0.0;
  parallel_reduce<Exec>("ejecta::sph::integrate", P.owned(), f, Sum<Real>(work));
  return work;
}

#define EJECTA_SPH_SYSTEM_INSTANTIATE(Exec)                                                        \
  template class SphSystem<Exec>;                                                                  \
  template Real integrateParticles<Exec>(State&, View<const Real>, const Periodic&, const Mirror&, \
                                         const Real[3], Real, Real);
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_SPH_SYSTEM_INSTANTIATE)

}  // namespace ejecta::sph
