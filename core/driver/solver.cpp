/// \file
/// SolverImpl<Exec>: set-up (masses, constraints, initial velocities, node->corner CSR) and the
/// central-difference cycle over material groups.
#include "core/driver/solver.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <variant>

#include "backends/parallel.hpp"
#include "core/io/checkpoint.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/fem/hex8_geometry.hpp"
#include "kernels/sph/sph_update.hpp"
#include "kernels/update/node_update.hpp"

namespace ejecta::driver {

const char* backendName(Backend b) {
  return b == Backend::Serial ? "serial" : "openmp";
}

Index Solver::erodedCount() const {
  Index n = 0;
  for (Index e = 0; e < hexes_.size(); ++e) n += hexes_.status()[e] == fem::kEroded ? 1 : 0;
  return n;
}

std::size_t Solver::stateBytes() const {
  return nodes_.bytes() + hexes_.bytes() + particles_.bytes();
}

std::string Solver::limitingDescription() const {
  if (dt_contact_) return contact_.limitingSlave();
  if (dt_particle_ >= 0)
    return "particle " + std::to_string(particles_.globalId()[dt_particle_]) + " of part '" +
           scene_.parts[particles_.part()[dt_particle_]].name + "'";
  if (dt_element_ >= 0)
    return "element " + std::to_string(hexes_.globalId()[dt_element_]) + " of part '" +
           scene_.parts[hexes_.part()[dt_element_]].name + "'";
  return "nothing";
}

namespace {

/// Device model per group; monostate marks a rigid group (never updated).
using DeviceModel =
    std::variant<std::monostate, materials::ElasticModel, materials::J2PlasticModel,
                 materials::JohnsonCookModel, materials::NullModel<materials::LinearPolynomialEos>,
                 materials::NullModel<materials::GruneisenEos>, materials::HighExplosiveModel,
                 materials::SoilModel>;

DeviceModel deviceModel(const scene::Material& m) {
  return std::visit(
      [](const auto& p) -> DeviceModel {
        if constexpr (requires { p.device(); })
          return p.device();
        else
          return std::monostate{};
      },
      m.model);
}

/// Elements per batch of the hex update (one AVX-512 register of doubles).
constexpr int kHexBatch = 8;

/// Reducer for a hex pass: MinLoc on the step, sums of the work terms.
struct HexPassReducer {
  using value_type = fem::HexPassSums;
  value_type& result;
  explicit HexPassReducer(value_type& r) : result(r) {}
  static value_type identity() { return {MinLoc<Real>::identity(), 0.0, 0.0}; }
  static void join(value_type& a, const value_type& b) {
    MinLoc<Real>::join(a.dt, b.dt);
    a.hourglass_work += b.hourglass_work;
    a.viscous_work += b.viscous_work;
  }
};

}  // namespace

template <class Exec>
class SolverImpl final : public Solver {
 public:
  explicit SolverImpl(const scene::Scene& s) : Solver(s) {
    allocate();
    computeMasses();
    applyConstraintsAndInitialVelocities();
    buildCornerCsr();
    allocateParticles();
    setupContact();
    updateElements(0.0);  // forces and stable step of the initial state
    updateParticles(0.0);
    updateContact();
    initial_total_ = energies().total;
  }

  void step() override {
    Real dt = dt_next_;
    const Real remaining = scene_.run.end_time - time_;
    if (dt > remaining && remaining > 0.0) dt = remaining;
    const Real dt_avg = cycle_ == 0 ? 0.5 * dt : 0.5 * (dt_prev_ + dt);
    if (!contact_.empty())
      external_work_ +=
          contact_.beginStep<Exec>(nodes_, particles_, dt_avg, dt, scene_.run.gravity.data());
    external_work_ += integrateNodes(dt_avg, dt);
    external_work_ += integrateParticles(dt_avg, dt);
    if (!contact_.empty()) contact_.endStep<Exec>(nodes_, particles_, dt_avg);
    time_ += dt;
    updateElements(dt);
    updateParticles(dt);
    updateContact();
    dt_prev_ = dt;
    ++cycle_;
  }

  Real integrateNodes(Real dt_avg, Real dt_new) override {
    update::NodeUpdate f;
    f.s.corner_offset = corner_offset_.cview();
    f.s.corner = corner_.cview();
    f.s.corner_force = corner_force_.cview();
    f.s.mass = nodes_.mass().cview();
    f.s.boundary = nodes_.boundary().cview();
    f.s.prescribed_velocity = prescribed_velocity_.cview();
    f.s.contact_force = contact_.nodeForces();
    f.s.load = load_.cview();
    f.s.x = nodes_.position().view();
    f.s.v = nodes_.velocity().view();
    f.s.a = nodes_.acceleration().view();
    f.p.dt_avg = dt_avg;
    f.p.dt_new = dt_new;
    for (int i = 0; i < 3; ++i) f.p.gravity[i] = scene_.run.gravity[i];
    Real work = 0.0;
    parallel_reduce<Exec>("ejecta::update::node_update", nodes_.all(), f, Sum<Real>(work));
    return work;
  }

  void updateElements(Real dt) override {
    fem::HexUpdateViews v = elementViews();
    ValLoc<Real> best{std::numeric_limits<Real>::max(), -1};
    for (std::size_t g = 0; g < hexes_.groups().size(); ++g) {
      const HexGroup& grp = hexes_.groups()[g];
      fem::HexStepParams p = group_params_[g];
      p.dt = dt;
      p.time = time_;
      fem::HexPassSums r = HexPassReducer::identity();
      std::visit(
          [&](const auto& model) {
            using M = std::decay_t<decltype(model)>;
            if constexpr (!std::is_same_v<M, std::monostate>) {
              // Whole batches of kHexBatch elements (geometry in vector lanes), then the tail.
              fem::HexUpdate<M> f{v, p, model};
              const Index batches = grp.range.size() / kHexBatch;
              const Index tail = grp.range.begin + batches * kHexBatch;
              fem::HexUpdateBatch<M, kHexBatch> fb{f, grp.range.begin};
              parallel_reduce<Exec>("ejecta::fem::hex_update_batch", Range{0, batches}, fb,
                                    HexPassReducer(r));
              fem::HexPassSums rt = HexPassReducer::identity();
              parallel_reduce<Exec>("ejecta::fem::hex_update", Range{tail, grp.range.end}, f,
                                    HexPassReducer(rt));
              HexPassReducer::join(r, rt);
            }
          },
          group_models_[g]);
      MinLoc<Real>::join(best, r.dt);
      group_hourglass_[g] += r.hourglass_work;
      group_viscous_[g] += r.viscous_work;
    }
    if (best.loc >= 0 && best.val == fem::kFailedElementDt) reportFailure(best.loc);
    dt_particle_ = -1;
    if (best.loc < 0) {
      dt_element_ = -1;
      dt_next_ = std::numeric_limits<Real>::infinity();
      // Particles set the step; or every element eroded and the nodes fly on ballistically
      // with the last step.
      if (particles_.size() > 0) return;
      if (cycle_ > 0 || dt > 0.0) {
        dt_next_ = dt_prev_ > 0.0 ? dt_prev_ : dt;
        return;
      }
      throw io::DeckError(scene_.deck_path +
                          ":1:1: error: the scene has no deformable element to integrate");
    }
    dt_element_ = best.loc;
    dt_next_ = scene_.run.tssf * best.val;
    if (scene_.run.dt_max > 0.0 && dt_next_ > scene_.run.dt_max) dt_next_ = scene_.run.dt_max;
  }

  Real integrateParticles(Real dt_avg, Real dt_new) override {
    if (particles_.size() == 0) return 0.0;
    sph::SphIntegrate f;
    f.x = particles_.position().view();
    f.v = particles_.velocity().view();
    f.energy = particles_.energy().view();
    f.a = particles_.acceleration().cview();
    f.heating = particles_.heating().cview();
    f.mass = particles_.mass().cview();
    f.fixed = particles_.fixedAxes().cview();
    f.dt_avg = dt_avg;
    f.dt = dt_new;
    for (int i = 0; i < 3; ++i) f.gravity[i] = scene_.run.gravity[i];
    f.periodic = periodic_;
    Real work = 0.0;
    parallel_reduce<Exec>("ejecta::sph::integrate", particles_.all(), f, Sum<Real>(work));
    return work;
  }

  /// Neighbour upkeep, velocity gradient, material per part, forces and the particle step.
  void updateParticles(Real dt) override {
    if (particles_.size() == 0) return;
    if (dt > 0.0 && neighbors_.stale<Exec>(particles_.position(), particles_.smoothingLength())) {
      const Index every = scene_.sph.reorder;
      if (every > 0 && (neighbors_.stats().builds % every) == 0) reorderParticles();
      buildNeighbors();
    }
    sph::SphViews v = particleViews();
    parallel_for<Exec>("ejecta::sph::velocity_gradient", particles_.all(), sph::SphGradient{v, dt});
    for (std::size_t g = 0; g < particles_.groups().size(); ++g) {
      const ParticleGroup& grp = particles_.groups()[g];
      const scene::Part& part = scene_.parts[grp.part];
      sph::SphStepParams p{dt,
                           time_,
                           part.sph.hmin,
                           part.sph.hmax,
                           part.sph.artificial_stress,
                           particles_.historyStride()};
      std::visit(
          [&](const auto& model) {
            using M = std::decay_t<decltype(model)>;
            if constexpr (!std::is_same_v<M, std::monostate>)
              parallel_for<Exec>("ejecta::sph::material", grp.range,
                                 sph::SphMaterial<M>{v, p, model});
          },
          particle_models_[g]);
    }
    sph::SphForceParams fp;
    for (int i = 0; i < 3; ++i) fp.gravity[i] = scene_.run.gravity[i];
    fp.cfl = scene_.sph.cfl;
    fp.art_stress = particles_.artificialStress().size() > 0 ? 1 : 0;
    ValLoc<Real> best{std::numeric_limits<Real>::max(), -1};
    parallel_reduce<Exec>("ejecta::sph::force", particles_.all(), sph::SphForce{v, fp},
                          MinLoc<Real>(best));
    if (best.loc >= 0 && best.val < 0.0) reportParticleFailure(best.loc);
    Real dt_p = best.val;
    if (scene_.run.dt_max > 0.0 && dt_p > scene_.run.dt_max) dt_p = scene_.run.dt_max;
    if (dt_p < dt_next_) {
      dt_next_ = dt_p;
      dt_particle_ = best.loc;
    }
  }

  Energies energies() override {
    Energies en;
    const auto m = nodes_.mass().cview();
    const auto vel = nodes_.velocity().cview();
    parallel_reduce<Exec>(
        "ejecta::diagnostics::kinetic_energy", nodes_.all(),
        [=](Index n, Real& ke) {
          ke += 0.5 * m[n] *
                (vel[3 * n] * vel[3 * n] + vel[3 * n + 1] * vel[3 * n + 1] +
                 vel[3 * n + 2] * vel[3 * n + 2]);
        },
        Sum<Real>(en.kinetic));
    const auto me = hexes_.mass().cview();
    const auto e = hexes_.energy().cview();
    parallel_reduce<Exec>(
        "ejecta::diagnostics::internal_energy", hexes_.owned(),
        [=](Index i, Real& s) { s += me[i] * e[i]; }, Sum<Real>(en.internal));
    for (std::size_t g = 0; g < group_hourglass_.size(); ++g) {
      en.hourglass += group_hourglass_[g];
      en.viscous += group_viscous_[g];
    }
    if (particles_.size() > 0) {
      const auto pm = particles_.mass().cview();
      const auto pv = particles_.velocity().cview();
      const auto pe = particles_.energy().cview();
      Real ke = 0.0, ie = 0.0;
      parallel_reduce<Exec>(
          "ejecta::diagnostics::particle_kinetic_energy", particles_.all(),
          [=](Index i, Real& s) {
            s += 0.5 * pm[i] *
                 (pv[3 * i] * pv[3 * i] + pv[3 * i + 1] * pv[3 * i + 1] +
                  pv[3 * i + 2] * pv[3 * i + 2]);
          },
          Sum<Real>(ke));
      parallel_reduce<Exec>(
          "ejecta::diagnostics::particle_internal_energy", particles_.all(),
          [=](Index i, Real& s) { s += pm[i] * pe[i]; }, Sum<Real>(ie));
      en.kinetic += ke;
      en.internal += ie;
    }
    en.kinetic += contact_.targetKinetic();
    en.contact = contact_.energy();
    en.external_work = external_work_;
    en.total = en.kinetic + en.internal + en.hourglass + en.viscous + en.contact;
    const Real reference = initial_total_ + external_work_;
    en.ratio = reference != 0.0 ? en.total / reference : 1.0;
    return en;
  }

  std::vector<PartSums> partSums() override {
    std::vector<PartSums> out(scene_.parts.size());
    const auto conn = hexes_.connectivity().cview();
    const auto vel = nodes_.velocity().cview();
    const auto me = hexes_.mass().cview();
    const auto e = hexes_.energy().cview();
    for (std::size_t g = 0; g < hexes_.groups().size(); ++g) {
      const HexGroup& grp = hexes_.groups()[g];
      PartSums ps;
      ps.hourglass = group_hourglass_[g];
      ps.viscous = group_viscous_[g];
      parallel_reduce<Exec>(
          "ejecta::diagnostics::part_sums", grp.range,
          [=](Index i, PartSums& s) {
            const Real share = me[i] / 8.0;
            for (int k = 0; k < 8; ++k) {
              const Index n = conn[8 * i + k];
              const Real vx = vel[3 * n], vy = vel[3 * n + 1], vz = vel[3 * n + 2];
              s.kinetic += 0.5 * share * (vx * vx + vy * vy + vz * vz);
              s.momentum[0] += share * vx;
              s.momentum[1] += share * vy;
              s.momentum[2] += share * vz;
            }
            s.internal += me[i] * e[i];
            s.mass += me[i];
          },
          Sum<PartSums>(ps));
      out[grp.part] += ps;
    }
    const auto pm = particles_.mass().cview();
    const auto pv = particles_.velocity().cview();
    const auto pe = particles_.energy().cview();
    for (const ParticleGroup& grp : particles_.groups()) {
      PartSums ps;
      parallel_reduce<Exec>(
          "ejecta::diagnostics::particle_part_sums", grp.range,
          [=](Index i, PartSums& s) {
            const Real vx = pv[3 * i], vy = pv[3 * i + 1], vz = pv[3 * i + 2];
            s.kinetic += 0.5 * pm[i] * (vx * vx + vy * vy + vz * vz);
            s.momentum[0] += pm[i] * vx;
            s.momentum[1] += pm[i] * vy;
            s.momentum[2] += pm[i] * vz;
            s.internal += pm[i] * pe[i];
            s.mass += pm[i];
          },
          Sum<PartSums>(ps));
      out[grp.part] += ps;
    }
    return out;
  }

  /// Everything the next cycle reads: one description for both directions.
  template <class Ar>
  void archive(Ar& ar) {
    ar.scalar("time", time_), ar.scalar("dt_prev", dt_prev_), ar.scalar("dt_next", dt_next_);
    ar.scalar("external_work", external_work_), ar.scalar("initial_total", initial_total_);
    ar.scalar("cycle", cycle_), ar.scalar("dt_element", dt_element_);
    ar.scalar("dt_particle", dt_particle_), ar.scalar("dt_contact", dt_contact_);
    ar.scalar("contact_limit", contact_limit_);
    nodes_.archive(ar);
    hexes_.archive(ar);
    ar("hexes/corner_force", corner_force_);
    ar.vector("hexes/group_hourglass_work", group_hourglass_);
    ar.vector("hexes/group_viscous_work", group_viscous_);
    if (particles_.size() > 0) {
      particles_.archive(ar);
      neighbors_.archive(ar);
    }
    contact_.archive(ar);
  }

  void writeCheckpoint(const std::string& path, const std::string& deck_hash) override {
    const std::string tmp = path + ".tmp";
    {
      io::H5File h = io::H5File::create(tmp);
      h.attribute("format", std::string("ejecta-restart-1"));
      h.attribute("deck_hash", deck_hash);
      h.attribute("nodes", static_cast<std::int64_t>(nodes_.size()));
      h.attribute("elements", static_cast<std::int64_t>(hexes_.size()));
      h.attribute("particles", static_cast<std::int64_t>(particles_.size()));
      io::CheckpointWriter w(h);
      archive(w);
      h.attribute("complete", std::int64_t{1});  // last: a file cut short lacks it
      h.close();
    }
    std::filesystem::rename(tmp, path);
  }

  void readCheckpoint(const std::string& path) override {
    auto bad = [&](const std::string& why) {
      throw io::DeckError(path + ":1:1: error: cannot restart from this file: " + why);
    };
    try {
      const io::H5File h = io::H5File::open(path);
      if (h.attributeString("format") != "ejecta-restart-1") bad("not an Ejecta restart file");
      if (h.attributeInt64("complete") != 1) bad("incomplete (written by a run that was killed)");
      if (h.attributeInt64("nodes") != nodes_.size() ||
          h.attributeInt64("elements") != hexes_.size() ||
          h.attributeInt64("particles") != particles_.size())
        bad("its node, element and particle counts differ from the deck's (" +
            std::to_string(h.attributeInt64("nodes")) + ", " +
            std::to_string(h.attributeInt64("elements")) + ", " +
            std::to_string(h.attributeInt64("particles")) + " against " +
            std::to_string(nodes_.size()) + ", " + std::to_string(hexes_.size()) + ", " +
            std::to_string(particles_.size()) + ")");
      io::CheckpointReader r(h);
      archive(r);
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const io::DeckError*>(&e)) throw;
      bad(e.what());
    }
    if (particles_.size() > 0)
      neighbors_.restore<Exec>(particles_.part(), part_memory_, skin_, periodic_);
  }

  int threads() const override { return Exec::concurrency(); }

  std::string stateHash() const override {
    const auto& x = nodes_.position();
    const auto& v = nodes_.velocity();
    const auto& s = hexes_.stress();
    std::uint64_t h = scene::fnv1a(x.data(), x.size() * sizeof(Real));
    h = scene::fnv1a(v.data(), v.size() * sizeof(Real), h);
    h = scene::fnv1a(s.data(), s.size() * sizeof(Real), h);
    if (particles_.size() > 0) {
      for (const Array<Real>* a :
           {&particles_.position(), &particles_.velocity(), &particles_.stress()})
        h = scene::fnv1a(a->data(), a->size() * sizeof(Real), h);
    }
    return scene::hex64(h);
  }

 private:
  void allocate() {
    const scene::Mesh& mesh = scene_.mesh;
    nodes_.resize(mesh.nodeCount());
    std::copy(mesh.x.begin(), mesh.x.end(), nodes_.position().begin());
    bool hourglass_state = false;
    int history = 0;
    for (const auto& p : scene_.parts) {
      hourglass_state |= p.hourglass_form != fem::HourglassForm::None;
      history = std::max(history, scene_.materials[p.material].historyStride());
    }
    hexes_.resize(mesh.elementCount(), 0, history, hourglass_state, scene_.output.element_strain);
    std::copy(mesh.conn.begin(), mesh.conn.end(), hexes_.connectivity().begin());
    std::copy(mesh.part.begin(), mesh.part.end(), hexes_.part().begin());
    corner_force_ = Array<Real>("ejecta::fem::corner_force", 24 * mesh.elementCount());
    // Groups: runs of one part (elements were sorted by part when the scene was built).
    for (Index e = 0; e < mesh.elementCount(); ++e) {
      if (e == 0 || mesh.part[e] != mesh.part[e - 1])
        hexes_.groups().push_back(HexGroup{Range{e, e + 1}, mesh.part[e]});
      else
        hexes_.groups().back().range.end = e + 1;
    }
    for (const HexGroup& g : hexes_.groups()) {
      const scene::Part& part = scene_.parts[g.part];
      const scene::Material& mat = scene_.materials[part.material];
      group_models_.push_back(deviceModel(mat));
      fem::HexStepParams p{};
      p.bulk = scene_.run.bulk;
      p.hourglass_form = part.hourglass_form;
      p.hourglass_coef = part.hourglass_coef;
      p.erode_on_failure = part.erode_on_failure ? 1 : 0;
      p.history_stride = history;
      group_params_.push_back(p);
      group_hourglass_.push_back(0.0);
      group_viscous_.push_back(0.0);
      // Johnson-Cook temperature starts at the room temperature.
      if (const auto* jc = std::get_if<scene::JohnsonCookParams>(&mat.model))
        for (Index e = g.range.begin; e < g.range.end; ++e)
          hexes_.history()[history * e] = jc->T_room;
      const Real e0 = mat.initialSpecificEnergy();
      for (Index e = g.range.begin; e < g.range.end; ++e) hexes_.energy()[e] = e0;
      if (const auto* he = std::get_if<scene::HighExplosiveParams>(&mat.model))
        setLightingTimes(g, he->D, history);
    }
  }

  /// Lighting time of each element of an explosive group: the earliest arrival, at detonation
  /// velocity D, of any detonation that applies to the part, at the initial centroid (infinity
  /// when none does).
  void setLightingTimes(const HexGroup& g, Real D, int history) {
    const scene::Mesh& mesh = scene_.mesh;
    for (Index e = g.range.begin; e < g.range.end; ++e) {
      Real c[3] = {0, 0, 0};
      for (int I = 0; I < 8; ++I)
        for (int i = 0; i < 3; ++i) c[i] += 0.125 * mesh.x[3 * mesh.conn[8 * e + I] + i];
      hexes_.history()[history * e] = lightingTime(c, g.part, D);
    }
  }

  void computeMasses() {
    const scene::Mesh& mesh = scene_.mesh;
    for (Index e = 0; e < mesh.elementCount(); ++e) {
      fem::Hex8Coords X;
      for (int I = 0; I < 8; ++I)
        for (int i = 0; i < 3; ++i) X.x[i][I] = mesh.x[3 * mesh.conn[8 * e + I] + i];
      fem::Hex8Geometry g;
      fem::computeHex8Geometry(X, g);
      if (!(g.volume > 0.0)) {
        std::ostringstream os;
        os << scene_.deck_path << ":1:1: error: element " << e << " of part '"
           << scene_.parts[mesh.part[e]].name << "' has non-positive initial volume " << g.volume
           << " m^3 (inverted or degenerate mesh)";
        throw io::DeckError(os.str());
      }
      const Real rho = scene_.materials[scene_.parts[mesh.part[e]].material].density();
      hexes_.volume()[e] = g.volume;
      hexes_.initialVolume()[e] = g.volume;
      hexes_.density()[e] = rho;
      hexes_.mass()[e] = rho * g.volume;
      for (int I = 0; I < 8; ++I) nodes_.mass()[mesh.conn[8 * e + I]] += rho * g.volume / 8.0;
    }
  }

  void applyConstraintsAndInitialVelocities() {
    const scene::Mesh& mesh = scene_.mesh;
    auto& v = nodes_.velocity();
    auto& x = nodes_.position();
    for (const auto& iv : scene_.initial_velocities) {
      auto apply = [&](Index n) {
        const Real r[3] = {x[3 * n] - iv.center[0], x[3 * n + 1] - iv.center[1],
                           x[3 * n + 2] - iv.center[2]};
        const auto& w = iv.angular_velocity;
        const Real wxr[3] = {w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                             w[0] * r[1] - w[1] * r[0]};
        for (int i = 0; i < 3; ++i) v[3 * n + i] = iv.velocity[i] + wxr[i];
      };
      if (iv.node_set) {
        for (Index n : scene_.node_sets[*iv.node_set].nodes) apply(n);
      } else {
        for (Index e = 0; e < mesh.elementCount(); ++e)
          if (mesh.part[e] == *iv.part)
            for (int I = 0; I < 8; ++I) apply(mesh.conn[8 * e + I]);
      }
    }
    auto& code = nodes_.boundary();
    bool prescribed = false;
    for (const auto& b : scene_.boundaries)
      for (int a = 0; a < 3; ++a) prescribed |= b.velocity[a].has_value();
    if (prescribed)
      prescribed_velocity_ = Array<Real>("ejecta::nodes::prescribed_velocity", 3 * nodes_.size());
    for (const auto& b : scene_.boundaries)
      for (Index n : scene_.node_sets[b.node_set].nodes)
        for (int a = 0; a < 3; ++a) {
          if (b.fix[a]) code[n] |= std::uint8_t(update::kFixX << a);
          if (b.velocity[a]) {
            code[n] |= std::uint8_t(update::kPrescribeX << a);
            prescribed_velocity_[3 * n + a] = *b.velocity[a];
          }
        }
    // Rigid-fixed parts hold their nodes in place.
    for (Index e = 0; e < mesh.elementCount(); ++e)
      if (scene_.materials[scene_.parts[mesh.part[e]].material].isRigid())
        for (int I = 0; I < 8; ++I)
          code[mesh.conn[8 * e + I]] |= update::kFixX | update::kFixY | update::kFixZ;
    // Constraints act on the initial velocity too, so the initial energy is what is integrated.
    for (Index n = 0; n < nodes_.size(); ++n)
      for (int a = 0; a < 3; ++a) {
        if (code[n] & (update::kFixX << a)) v[3 * n + a] = 0.0;
        if (code[n] & (update::kPrescribeX << a)) v[3 * n + a] = prescribed_velocity_[3 * n + a];
      }
  }

  /// Node -> corner CSR (count, scan, fill); corners of a node in increasing element order, so
  /// the force gather sums in a fixed order for any thread count.
  void buildCornerCsr() {
    const Index nn = nodes_.size(), ne = hexes_.size();
    corner_offset_ = Array<Index>("ejecta::fem::node_corner_offset", nn + 1, 0);
    const auto& conn = hexes_.connectivity();
    for (Index c = 0; c < 8 * ne; ++c) ++corner_offset_[conn[c] + 1];
    for (Index n = 0; n < nn; ++n) corner_offset_[n + 1] += corner_offset_[n];
    corner_ = Array<Index>("ejecta::fem::node_corner", 8 * ne);
    std::vector<Index> fill(corner_offset_.begin(), corner_offset_.end() - 1);
    for (Index c = 0; c < 8 * ne; ++c) corner_[fill[conn[c]]++] = c;
  }

  fem::HexUpdateViews elementViews() {
    fem::HexUpdateViews v;
    v.connectivity = hexes_.connectivity().cview();
    v.x = nodes_.position().cview();
    v.v = nodes_.velocity().cview();
    v.mass = hexes_.mass().cview();
    v.status = hexes_.status().view();
    v.stress = hexes_.stress().view();
    v.strain = hexes_.strain().view();
    v.plastic_strain = hexes_.plasticStrain().view();
    v.energy = hexes_.energy().view();
    v.density = hexes_.density().view();
    v.volume = hexes_.volume().view();
    v.hourglass = hexes_.hourglass().view();
    v.bulk_viscosity = hexes_.bulkViscosity().view();
    v.history = hexes_.history().view();
    v.corner_force = corner_force_.view();
    return v;
  }

  /// Particle arrays, groups, per-part constants, and the first neighbour lists.
  void allocateParticles() {
    const scene::Particles& P = scene_.particles;
    const Index n = P.size();
    if (n == 0) return;
    int history = 0;
    bool art = false;
    for (Index i = 0; i < n; ++i) {
      const scene::Part& part = scene_.parts[P.part[i]];
      history = std::max(history, scene_.materials[part.material].historyStride());
      art |= part.sph.artificial_stress > 0.0;
    }
    particles_.resize(n, history, art);
    // h0 per part: CSLH x the largest initial spacing in the part (LS-DYNA takes the largest
    // nearest-neighbour distance).
    std::vector<Real> spacing_max(scene_.parts.size(), 0.0);
    for (Index i = 0; i < n; ++i)
      spacing_max[P.part[i]] = std::max(spacing_max[P.part[i]], P.spacing[i]);
    for (Index i = 0; i < n; ++i) {
      const scene::Part& part = scene_.parts[P.part[i]];
      const scene::Material& mat = scene_.materials[part.material];
      for (int a = 0; a < 3; ++a) {
        particles_.position()[3 * i + a] = P.x[3 * i + a];
        particles_.velocity()[3 * i + a] = P.velocity[3 * i + a];
      }
      particles_.mass()[i] = mat.density() * P.volume[i];
      particles_.density()[i] = mat.density();
      particles_.volume()[i] = particles_.mass()[i] / mat.density();
      particles_.spacing()[i] = P.spacing[i];
      particles_.initialSmoothingLength()[i] = part.sph.cslh * spacing_max[P.part[i]];
      particles_.smoothingLength()[i] = particles_.initialSmoothingLength()[i];
      particles_.energy()[i] = mat.initialSpecificEnergy();
      particles_.part()[i] = P.part[i];
      particles_.fixedAxes()[i] = P.fixed[i];
      if (i == 0 || P.part[i] != P.part[i - 1])
        particles_.groups().push_back(ParticleGroup{Range{i, i + 1}, P.part[i]});
      else
        particles_.groups().back().range.end = i + 1;
    }
    for (const ParticleGroup& g : particles_.groups()) {
      const scene::Material& mat = scene_.materials[scene_.parts[g.part].material];
      particle_models_.push_back(deviceModel(mat));
      for (Index i = g.range.begin; i < g.range.end; ++i) {
        Real* h = history > 0 ? &particles_.history()[history * i] : nullptr;
        if (const auto* jc = std::get_if<scene::JohnsonCookParams>(&mat.model)) h[0] = jc->T_room;
        if (const auto* he = std::get_if<scene::HighExplosiveParams>(&mat.model))
          h[0] = lightingTime(&particles_.position()[3 * i], g.part, he->D);
      }
    }
    part_params_ = Array<Real>("ejecta::sph::part_params",
                               sph::kPartStride * static_cast<Index>(scene_.parts.size()));
    for (Index p = 0; p < static_cast<Index>(scene_.parts.size()); ++p) {
      const scene::SphSettings& sp = scene_.parts[p].sph;
      part_params_[sph::kPartStride * p + 0] = sp.alpha;
      part_params_[sph::kPartStride * p + 1] = sp.beta;
      part_params_[sph::kPartStride * p + 2] = sp.artificial_stress;
      part_params_[sph::kPartStride * p + 3] = sp.kernel;
      part_memory_.push_back(sp.memory);
    }
    // One kernel for every particle part (the usual case) spares the pair loops the lookup.
    uniform_kernel_ = scene_.parts[particles_.groups().front().part].sph.kernel;
    for (const ParticleGroup& g : particles_.groups())
      if (scene_.parts[g.part].sph.kernel != uniform_kernel_) uniform_kernel_ = -1;
    Real h_min = std::numeric_limits<Real>::max();
    for (Index i = 0; i < n; ++i) h_min = std::min(h_min, particles_.smoothingLength()[i]);
    skin_ = scene_.sph.skin * h_min;
    for (int a = 0; a < 3; ++a) {
      periodic_.on[a] = scene_.sph.periodic[a] ? 1 : 0;
      periodic_.lo[a] = scene_.sph.periodic_lo[a];
      periodic_.len[a] = scene_.sph.periodic_len[a];
    }
    buildNeighbors();
  }

  void buildNeighbors() {
    // A periodic axis must be longer than twice the largest interaction radius, or a particle
    // would meet two images of one neighbour (only the nearest is summed).
    Real h_max = 0.0;
    for (Index i = 0; i < particles_.size(); ++i)
      h_max = std::max(h_max, particles_.smoothingLength()[i]);
    for (int a = 0; a < 3; ++a)
      if (periodic_.on[a] && 2.0 * (2.0 * h_max + skin_) > periodic_.len[a]) {
        std::ostringstream os;
        os << "the periodic length along "
           << "xyz"[a] << " (" << periodic_.len[a]
           << " m) is shorter than twice the largest interaction radius 2 h + skin ("
           << 2.0 * h_max + skin_ << " m)";
        if (cycle_ == 0) throw io::DeckError(scene_.deck_path + ":1:1: error: " + os.str());
        throw NumericalFailure(os.str() + " at t = " + std::to_string(time_) + " s", -1, -1, time_);
      }
    neighbors_.build<Exec>(particles_.position(), particles_.smoothingLength(), particles_.part(),
                           part_memory_, skin_, periodic_);
  }

  /// Particles in cell order within each part (groups keep their ranges).
  void reorderParticles() {
    particles_.permute(neighbors_.cellOrder(particles_.position(), particles_.smoothingLength(),
                                            particles_.part()));
    contact_.invalidate();
  }

  sph::SphViews particleViews() {
    ParticleState& P = particles_;
    sph::SphViews v;
    v.x = P.position().cview();
    v.v = P.velocity().cview();
    v.mass = P.mass().cview();
    v.density = P.density().view();
    v.volume = P.volume().view();
    v.h = P.smoothingLength().view();
    v.stress = P.stress().view();
    v.energy = P.energy().view();
    v.heating = P.heating().view();
    v.plastic_strain = P.plasticStrain().view();
    v.grad_v = P.velocityGradient().view();
    v.sound_speed = P.soundSpeed().view();
    v.art_stress = P.artificialStress().view();
    v.a = P.acceleration().view();
    v.history = P.history().view();
    v.h0 = P.initialSmoothingLength().cview();
    v.spacing = P.spacing().cview();
    v.part = P.part().cview();
    v.fixed = P.fixedAxes().cview();
    v.offset = neighbors_.offsets();
    v.count = neighbors_.counts();
    v.list = neighbors_.list();
    v.part_params = part_params_.cview();
    v.kernel = uniform_kernel_;
    v.periodic = periodic_;
    return v;
  }

  /// Contact set-up; a free rigid target's elements carry its mass (matsum), its nodes none.
  void setupContact() {
    if (!scene_.loads.empty()) {
      load_ = Array<Real>("ejecta::nodes::point_load", 3 * nodes_.size());
      for (const scene::NodalLoad& l : scene_.loads)
        for (Index n : scene_.node_sets[l.node_set].nodes)
          for (int a = 0; a < 3; ++a) load_[3 * n + a] += l.force[a];
    }
    if (scene_.contacts.empty() && scene_.ties.empty() && scene_.targets.empty() &&
        scene_.cor_probes.empty())
      return;
    contact_.setup(scene_, nodes_, particles_);
    for (const contact::RigidTarget& t : contact_.targets()) {
      if (!t.free) continue;
      Real part_mass = 0.0;
      for (Index e = 0; e < hexes_.size(); ++e)
        if (hexes_.part()[e] == t.part) part_mass += hexes_.mass()[e];
      for (Index e = 0; e < hexes_.size(); ++e)
        if (hexes_.part()[e] == t.part) hexes_.mass()[e] *= t.mass / part_mass;
    }
  }

  /// Contact forces at the new state. The stiffness is built on the step the forces will act
  /// over; that step may not exceed last pass's contact limit either (the limit of this pass
  /// applies from here on), so it never grows past what the stiffness assumed.
  void updateContact() {
    dt_contact_ = false;
    if (!contact_.hasContacts()) {
      contact_.sampleProbes(particles_);
      return;
    }
    Real dt_est = dt_next_;
    if (cycle_ > 0 && contact_limit_ < dt_est) {
      dt_est = contact_limit_;
      dt_contact_ = true;
    }
    contact_limit_ = contact_.update<Exec>(nodes_, particles_, dt_est);
    dt_next_ = dt_est;
    if (contact_limit_ < dt_next_) {
      dt_next_ = contact_limit_;
      dt_contact_ = true;
    }
    if (dt_contact_) {
      dt_element_ = -1;
      dt_particle_ = -1;
    }
    contact_.sampleProbes(particles_);
  }

  /// Earliest arrival at detonation velocity D of the detonations that apply to part.
  Real lightingTime(const Real* c, Index part, Real D) const {
    Real t_light = std::numeric_limits<Real>::infinity();
    for (const auto& det : scene_.detonations) {
      if (det.part && *det.part != part) continue;
      Real r[3], dist = 0.0;
      for (int i = 0; i < 3; ++i) r[i] = c[i] - det.point[i];
      if (det.plane)
        dist = std::max(0.0, r[0] * det.normal[0] + r[1] * det.normal[1] + r[2] * det.normal[2]);
      else
        dist = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
      t_light = std::min(t_light, det.time + dist / D);
    }
    return t_light;
  }

  [[noreturn]] void reportParticleFailure(Index i) {
    std::ostringstream os;
    os.precision(6);
    os << "particle " << particles_.globalId()[i] << " of part '"
       << scene_.parts[particles_.part()[i]].name << "' has a non-finite state at t = " << time_
       << " s (cycle " << cycle_ << ")";
    throw NumericalFailure(os.str(), i, particles_.part()[i], time_);
  }

  [[noreturn]] void reportFailure(Index e) {
    const Index part = hexes_.part()[e];
    std::ostringstream os;
    os.precision(6);
    os << "element " << hexes_.globalId()[e] << " of part '" << scene_.parts[part].name << "' ";
    if (!(hexes_.volume()[e] > 0.0))
      os << "inverted (volume " << hexes_.volume()[e] << " m^3)";
    else
      os << "has a non-finite stress or energy";
    os << " at t = " << time_ << " s (cycle " << cycle_ << ")";
    throw NumericalFailure(os.str(), e, part, time_);
  }

  std::vector<DeviceModel> group_models_, particle_models_;
  Array<Real> part_params_{"ejecta::sph::part_params"};
  int uniform_kernel_ = -1;  ///< the particle parts' common kernel, -1 when they differ
  std::vector<Index> part_memory_;
  Real skin_ = 0;
  sph::Periodic periodic_{};
  std::vector<fem::HexStepParams> group_params_;
  std::vector<Real> group_hourglass_, group_viscous_;  ///< accumulated work per group (J)
  Array<Real> corner_force_{"ejecta::fem::corner_force"};
  Array<Index> corner_offset_, corner_;
  Array<Real> prescribed_velocity_{"ejecta::nodes::prescribed_velocity"};
  Array<Real> load_{"ejecta::nodes::point_load"};
};

std::unique_ptr<Solver> makeSolver(const scene::Scene& s, Backend backend, int threads) {
#if defined(EJECTA_HAVE_OPENMP)
  if (backend == Backend::OpenMP) {
    if (threads > 0) OpenMP::setThreads(threads);
    return std::make_unique<SolverImpl<OpenMP>>(s);
  }
#else
  (void)threads;
  if (backend == Backend::OpenMP)
    throw std::runtime_error("this build has no OpenMP backend (EJECTA_ENABLE_OPENMP=OFF)");
#endif
  return std::make_unique<SolverImpl<Serial>>(s);
}

}  // namespace ejecta::driver
