/// \file
/// SolverImpl<Exec>: set-up (masses, constraints, initial velocities, node->corner CSR) and the
/// central-difference cycle over material groups.
#include "core/driver/solver.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <variant>

#include "backends/parallel.hpp"
#include "core/io/deck.hpp"
#include "core/scene/scene_builder.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/fem/hex8_geometry.hpp"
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
  return nodes_.bytes() + hexes_.bytes();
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
    updateElements(0.0);  // forces and stable step of the initial state
    initial_total_ = energies().total;
  }

  void step() override {
    Real dt = dt_next_;
    const Real remaining = scene_.run.end_time - time_;
    if (dt > remaining && remaining > 0.0) dt = remaining;
    const Real dt_avg = cycle_ == 0 ? 0.5 * dt : 0.5 * (dt_prev_ + dt);
    external_work_ += integrateNodes(dt_avg, dt);
    time_ += dt;
    updateElements(dt);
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
    if (best.loc < 0) {
      // Every element eroded: the nodes fly on ballistically with the last step.
      if (cycle_ > 0 || dt > 0.0) return;
      throw io::DeckError(scene_.deck_path +
                          ":1:1: error: the scene has no deformable element to integrate");
    }
    dt_element_ = best.loc;
    dt_next_ = scene_.run.tssf * best.val;
    if (scene_.run.dt_max > 0.0 && dt_next_ > scene_.run.dt_max) dt_next_ = scene_.run.dt_max;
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
    en.external_work = external_work_;
    en.total = en.kinetic + en.internal + en.hourglass + en.viscous;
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
    return out;
  }

  int threads() const override { return Exec::concurrency(); }

  std::string stateHash() const override {
    const auto& x = nodes_.position();
    const auto& v = nodes_.velocity();
    const auto& s = hexes_.stress();
    std::uint64_t h = scene::fnv1a(x.data(), x.size() * sizeof(Real));
    h = scene::fnv1a(v.data(), v.size() * sizeof(Real), h);
    return scene::hex64(scene::fnv1a(s.data(), s.size() * sizeof(Real), h));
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
      Real t_light = std::numeric_limits<Real>::infinity();
      for (const auto& det : scene_.detonations) {
        if (det.part && *det.part != g.part) continue;
        Real r[3], dist = 0.0;
        for (int i = 0; i < 3; ++i) r[i] = c[i] - det.point[i];
        if (det.plane) {
          dist = std::max(0.0, r[0] * det.normal[0] + r[1] * det.normal[1] + r[2] * det.normal[2]);
        } else {
          dist = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        }
        t_light = std::min(t_light, det.time + dist / D);
      }
      hexes_.history()[history * e] = t_light;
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

  std::vector<DeviceModel> group_models_;
  std::vector<fem::HexStepParams> group_params_;
  std::vector<Real> group_hourglass_, group_viscous_;  ///< accumulated work per group (J)
  Array<Real> corner_force_{"ejecta::fem::corner_force"};
  Array<Index> corner_offset_, corner_;
  Array<Real> prescribed_velocity_{"ejecta::nodes::prescribed_velocity"};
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
