/// \file
/// HexSystem<Exec>: set-up of the groups and the corner CSR, and the element pass.
#include "core/fem/hex_system.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "backends/parallel.hpp"
#include "core/diagnostics/numerical_failure.hpp"
#include "kernels/update/node_update.hpp"

namespace ejecta::fem {

namespace {

/// Elements per batch of the hex update (one AVX-512 register of doubles).
constexpr int kHexBatch = 8;
/// Batches per reduction block of the batch pass: 128 elements, so that a small mesh still
/// splits into one run of blocks per thread (with the default 256 iterations a block held 2048
/// elements, and the land mine bed's 1,096 ran on one thread of two).
constexpr Index kBatchesPerBlock = 16;

/// Reducer for a hex pass: MinLoc on the step, sums of the work terms.
struct HexPassReducer {
  using value_type = HexPassSums;
  value_type& result;
  explicit HexPassReducer(value_type& r) : result(r) {}
  static value_type identity() { return {MinLoc<Real>::identity(), 0.0, 0.0, 0}; }
  static void join(value_type& a, const value_type& b) {
    MinLoc<Real>::join(a.dt, b.dt);
    a.hourglass_work += b.hourglass_work;
    a.viscous_work += b.viscous_work;
    a.eroded += b.eroded;
  }
};

/// Each node's element force into `total`, as the node step sums it.
struct NodeElementForce {
  update::NodeUpdate sum;  ///< only its element-force views are set
  View<Real> total;
  EJ_HD void operator()(Index n) const {
    Real f[3];
    sum.elementForce(n, f);
    for (int i = 0; i < 3; ++i) total[3 * n + i] = f[i];
  }
};

}  // namespace

template <class Exec>
void HexSystem<Exec>::setup(const scene::Scene& s, const State& st, Index parts) {
  scene_ = &s;
  const HexState& H = st.hexes;
  for (const HexGroup& g : H.groups()) {
    const scene::Part& part = s.parts[g.part];
    models_.push_back(scene::deviceModel(s.materials[part.material]));
    HexStepParams p{};
    p.bulk = s.run.bulk;
    p.hourglass_form = part.hourglass_form;
    p.hourglass_coef = part.hourglass_coef;
    p.erode_on_failure = part.erode_on_failure ? 1 : 0;
    p.history_stride = H.historyStride();
    params_.push_back(p);
    group_hourglass_.push_back(0.0);
    group_viscous_.push_back(0.0);
  }
  parts_ = parts > 0 ? parts : static_cast<Index>(std::max(1, Exec::concurrency()));
  if (s.run.bulk.limiter == ViscosityLimiter::Monotonic) buildFaceNeighbors(H);
  if (st.nodes.ghostCount() > 0) splitByGhostNodes(st);
  split_ = !interior_.empty() && face_neighbor_.empty();
  placeCorners(s, st);
}

template <class Exec>
void HexSystem<Exec>::placeCorners(const scene::Scene& s, const State& st) {
  const HexState& H = st.hexes;
  const Index nn = st.nodes.size(), ne = H.size();
  // Node -> corner CSR (count, scan, fill); corners of a node in increasing element order, so
  // the force sum has a fixed order for any thread and rank count.
  std::vector<Index> offset(static_cast<std::size_t>(nn) + 1, 0), corner(8 * ne);
  const auto conn = hostRead(H.connectivity());
  for (Index c = 0; c < 8 * ne; ++c) ++offset[conn[c] + 1];
  for (Index n = 0; n < nn; ++n) offset[n + 1] += offset[n];
  std::vector<Index> fill(offset.begin(), offset.end() - 1);
  for (Index c = 0; c < 8 * ne; ++c) corner[fill[conn[c]]++] = c;
  // A rank's piece holds owned elements before ghosts: the corners of a node are put back in
  // increasing global element id, the order one rank sums them in (the sum is the same bits).
  const auto gid = hostRead(H.globalId());
  if (H.ghostCount() > 0)
    for (Index n = 0; n < nn; ++n)
      std::sort(corner.begin() + offset[n], corner.begin() + offset[n + 1],
                [&](Index a, Index b) { return gid[a / 8] < gid[b / 8]; });

  // The pass's order, as computeForces runs it: per call of groupPass its batches in parts_
  // runs (one thread each), then its tail (one run). Each element's call, run and position.
  std::vector<Index> call(ne, -1), run(ne, 0), seq(ne, 0);
  Index calls = 0, next = 0;
  auto visit = [&](auto elementAt, Index n) {
    const Index batches = n / kHexBatch, nb = reduceBlockCount(batches, kBatchesPerBlock);
    for (Index k = 0; k < parts_; ++k) {
      const Range blocks = partBlocks(nb, parts_, k);
      const Index last = std::min(blocks.end * kBatchesPerBlock, batches);
      for (Index i = blocks.begin * kBatchesPerBlock * kHexBatch; i < last * kHexBatch; ++i) {
        const Index e = elementAt(i);
        call[e] = calls, run[e] = k, seq[e] = next++;
      }
    }
    ++calls;
    for (Index i = batches * kHexBatch; i < n; ++i) {
      const Index e = elementAt(i);
      call[e] = calls, seq[e] = next++;
    }
    ++calls;
  };
  auto visitList = [&](const Array<Index>& list) {
    const auto l = hostRead(list);
    visit([&](Index i) { return l[i]; }, list.size());
  };
  if (split_) {
    for (const Array<Index>& l : interior_) visitList(l);
    for (const Array<Index>& l : boundary_) visitList(l);
  } else {
    for (const HexGroup& g : H.groups())
      visit([&](Index i) { return g.range.begin + i; }, g.range.size());
  }
  // An element whose forces can leave the sums after its pass (a part that converts or erodes
  // by a limit) has its corners stored, as has one that no pass computes.
  const auto part = hostRead(H.part());
  std::vector<char> withdrawn(static_cast<std::size_t>(ne));
  for (Index e = 0; e < ne; ++e) {
    const scene::Part& p = s.parts[part[e]];
    withdrawn[e] = p.conversion.on || p.erosion.on || call[e] < 0;
  }
  // A node is summed into directly when the pass adds its corners in the CSR's order (each
  // corner later in the pass than the one before it) and no two runs of one call reach it
  // (they may run at once); otherwise its corners are stored and gathered.
  std::vector<std::uint8_t> gathered(static_cast<std::size_t>(nn), 0);
  for (Index n = 0; n < nn; ++n)
    for (Index k = offset[n]; k < offset[n + 1]; ++k) {
      const Index c = corner[k], e = c / 8;
      bool g = withdrawn[e];
      if (k > offset[n]) {
        const Index c0 = corner[k - 1], e0 = c0 / 8;
        g |= call[e] == call[e0] && run[e] != run[e0];
        g |= !(seq[e] > seq[e0] || (e == e0 && c > c0));
      }
      if (g) {
        gathered[n] = 1;
        break;
      }
    }
  // Stored elements (any gathered node) get a slot; the CSR keeps the gathered nodes' corners.
  std::vector<Index> slot(static_cast<std::size_t>(ne), -1);
  Index slots = 0;
  for (Index e = 0; e < ne; ++e)
    for (int I = 0; I < 8; ++I)
      if (gathered[conn[8 * e + I]]) {
        slot[e] = slots++;
        break;
      }
  std::vector<Index> kept_offset(static_cast<std::size_t>(nn) + 1, 0), kept;
  gathered_count_ = 0;
  for (Index n = 0; n < nn; ++n) {
    if (gathered[n]) {
      ++gathered_count_;
      for (Index k = offset[n]; k < offset[n + 1]; ++k)
        kept.push_back(8 * slot[corner[k] / 8] + corner[k] % 8);
    }
    kept_offset[n + 1] = static_cast<Index>(kept.size());
  }
  node_force_.resize(3 * nn);
  corner_force_.resize(24 * slots);
  assignFromHost<std::uint8_t>(gathered_, gathered);
  assignFromHost<Index>(slot_, slot);
  assignFromHost<Index>(corner_offset_, kept_offset);
  assignFromHost<Index>(corner_, kept);
}

template <class Exec>
void HexSystem<Exec>::clearElementForces(const std::vector<Index>& elems) {
  auto f = hostEdit(corner_force_);
  const auto slot = hostRead(slot_);
  for (Index e : elems) {
    if (slot[e] < 0)
      throw std::logic_error("HexSystem: element forces withdrawn that were not stored");
    for (int k = 0; k < 24; ++k) f[24 * slot[e] + k] = 0.0;
  }
}

template <class Exec>
void HexSystem<Exec>::nodeSums(Array<Real>& total) const {
  const Index nn = node_force_.size() / 3;
  total.resize(3 * nn);
  NodeElementForce k{};
  k.sum.s.node_force = node_force_.cview();
  k.sum.s.corner_offset = corner_offset_.cview();
  k.sum.s.corner = corner_.cview();
  k.sum.s.corner_force = corner_force_.cview();
  k.total = total.view();
  parallel_for<Exec>("ejecta::fem::node_element_force", Range{0, nn}, k);
}

template <class Exec>
void HexSystem<Exec>::splitByGhostNodes(const State& st) {
  const HexState& H = st.hexes;
  const Index first_ghost = st.nodes.ownedCount();
  const auto conn = hostRead(H.connectivity());
  for (const HexGroup& g : H.groups()) {
    std::vector<Index> in, out;
    for (Index e = g.range.begin; e < g.range.end; ++e) {
      bool reads_ghost = false;
      for (int I = 0; I < 8; ++I) reads_ghost |= conn[8 * e + I] >= first_ghost;
      (reads_ghost ? out : in).push_back(e);
    }
    interior_.emplace_back("ejecta::fem::interior_elements");
    boundary_.emplace_back("ejecta::fem::boundary_elements");
    assignFromHost<Index>(interior_.back(), in);
    assignFromHost<Index>(boundary_.back(), out);
  }
}

template <class Exec>
void HexSystem<Exec>::buildFaceNeighbors(const HexState& H) {
  // Every element face keyed by its sorted corner nodes; a key held twice is a shared face.
  // Sorting (key, slot) pairs pairs them in an order that does not depend on threads.
  const Index ne = H.size();
  const auto conn = hostRead(H.connectivity());
  struct Face {
    std::array<Index, 4> key;
    Index slot;  ///< 6 e + 2 a + side
  };
  std::vector<Face> faces(static_cast<std::size_t>(6 * ne));
  for (Index e = 0; e < ne; ++e)
    for (int a = 0; a < 3; ++a)
      for (int side = 0; side < 2; ++side) {
        Face& f = faces[6 * e + 2 * a + side];
        for (int k = 0; k < 4; ++k) f.key[k] = conn[8 * e + kAxisFaces[a][side][k]];
        std::sort(f.key.begin(), f.key.end());
        f.slot = 6 * e + 2 * a + side;
      }
  std::sort(faces.begin(), faces.end(), [](const Face& p, const Face& q) {
    return p.key != q.key ? p.key < q.key : p.slot < q.slot;
  });
  std::vector<Index> neighbor(static_cast<std::size_t>(6 * ne), -1);
  // The neighbour is named by 3 e' + a': its directional rate along the face's normal.
  auto rateSlot = [](Index slot) { return 3 * (slot / 6) + (slot % 6) / 2; };
  for (std::size_t i = 0; i + 1 < faces.size(); ++i)
    if (faces[i].key == faces[i + 1].key) {
      neighbor[faces[i].slot] = rateSlot(faces[i + 1].slot);
      neighbor[faces[i + 1].slot] = rateSlot(faces[i].slot);
      ++i;
    }
  assignFromHost<Index>(face_neighbor_, neighbor);
  directional_rate_.resize(3 * ne);
}

template <class Exec>
void HexSystem<Exec>::groupPass(std::size_t g, const HexGroup& grp, const HexUpdateViews& v,
                                Real dt, Real time, const Array<Index>* listed, HexPassSums& r) {
  const View<const Index> list = listed ? listed->cview() : View<const Index>{};
  HexStepParams p = params_[g];
  p.dt = dt;
  p.time = time;
  std::visit(
      [&](const auto& model) {
        using M = std::decay_t<decltype(model)>;
        if constexpr (!std::is_same_v<M, std::monostate>) {
          // Whole batches of kHexBatch elements (geometry in vector lanes), then the tail.
          HexUpdate<M> f{v, p, model};
          const Index n = listed ? list.size() : grp.range.size();
          const Index batches = n / kHexBatch;
          HexUpdateBatch<M, kHexBatch> fb{f, grp.range.begin, list};
          HexPassSums rb = HexPassReducer::identity(), rt = HexPassReducer::identity();
          // Runs of batches, one thread each: the nodes only one run loads are summed into
          // directly (placeCorners).
          parallel_reduce_parts<Exec, kBatchesPerBlock>(
              "ejecta::fem::hex_update_batch", Range{0, batches}, parts_, fb, HexPassReducer(rb));
          if (!listed)
            parallel_reduce<Exec>("ejecta::fem::hex_update",
                                  Range{grp.range.begin + batches * kHexBatch, grp.range.end}, f,
                                  HexPassReducer(rt));
          else
            parallel_reduce<Exec>("ejecta::fem::hex_update", Range{batches * kHexBatch, n},
                                  HexUpdateListed<M>{f, list}, HexPassReducer(rt));
          HexPassReducer::join(rb, rt);
          HexPassReducer::join(r, rb);
        }
      },
      models_[g]);
}

template <class Exec>
driver::StepLimit HexSystem<Exec>::computeForces(State& st, Real dt,
                                                 const std::function<void()>& ghosts_arrive) {
  HexState& H = st.hexes;
  HexUpdateViews v;
  v.connectivity = H.connectivity().cview();
  v.x = st.nodes.position().cview();
  v.v = st.nodes.velocity().cview();
  v.mass = H.mass().cview();
  v.status = H.status().view();
  v.stress = H.stress().view();
  v.strain = H.strain().view();
  v.plastic_strain = H.plasticStrain().view();
  v.energy = H.energy().view();
  v.density = H.density().view();
  v.volume = H.volume().view();
  v.hourglass = H.hourglass().view();
  v.bulk_viscosity = H.bulkViscosity().view();
  v.sound_speed = H.soundSpeed().view();
  v.stable_step = H.stableStep().view();
  v.history = H.history().view();
  v.corners = {node_force_.view(), gathered_.cview(), slot_.cview(), corner_force_.view()};
  // On a rank: the ghost-free elements first, while the halo travels (not with the limiter,
  // whose rates pass reads every element's nodes).
  // (in the order placeCorners planned for: split_ or not)
  if (ghosts_arrive && !split_) ghosts_arrive();
  node_force_.fill(0.0);  // the pass adds into it
  if (!face_neighbor_.empty()) {
    // The limiter's directional rates of every element, before any element reads its neighbours'.
    HexDirectionalRates k{v.connectivity,           v.x,     v.v, H.status().cview(),
                          directional_rate_.view(), 0.5 * dt};
    parallel_for<Exec>("ejecta::fem::hex_directional_rates", Range{0, H.size()}, k);
    v.monotonic = {face_neighbor_.cview(), directional_rate_.cview(), H.status().cview()};
  }
  ValLoc<Real> best{std::numeric_limits<Real>::max(), -1};
  eroded_in_pass_ = 0;
  const std::size_t groups = H.groups().size();
  std::vector<HexPassSums> sums(groups, HexPassReducer::identity());
  if (split_) {
    // Each element's forces are its own: the order of the two halves moves no bit of them.
    for (std::size_t g = 0; g < groups; ++g)
      groupPass(g, H.groups()[g], v, dt, st.clock.time, &interior_[g], sums[g]);
    if (ghosts_arrive) ghosts_arrive();
    for (std::size_t g = 0; g < groups; ++g)
      groupPass(g, H.groups()[g], v, dt, st.clock.time, &boundary_[g], sums[g]);
  } else {
    for (std::size_t g = 0; g < groups; ++g)
      groupPass(g, H.groups()[g], v, dt, st.clock.time, nullptr, sums[g]);
  }
  for (std::size_t g = 0; g < groups; ++g) {
    MinLoc<Real>::join(best, sums[g].dt);
    group_hourglass_[g] += sums[g].hourglass_work;
    group_viscous_[g] += sums[g].viscous_work;
    eroded_in_pass_ += sums[g].eroded;
  }
  if (best.loc >= 0 && best.val == kFailedElementDt) reportFailure(st, best.loc);
  if (best.loc < 0) return {};
  return {best.val, driver::LimitKind::Element, best.loc};
}

template <class Exec>
void HexSystem<Exec>::reportFailure(const State& st, Index e) const {
  const HexState& H = st.hexes;
  const Index part = hostRead(H.part())[e];
  const Real volume = hostRead(H.volume())[e];
  std::ostringstream os;
  os.precision(6);
  os << "element " << hostRead(H.globalId())[e] << " of part '" << scene_->parts[part].name << "' ";
  if (!(volume > 0.0))
    os << "inverted (volume " << volume << " m^3)";
  else
    os << "has a non-finite stress or energy";
  os << " at t = " << st.clock.time << " s (cycle " << st.clock.cycle << ")";
  throw NumericalFailure(os.str(), e, part, st.clock.time);
}

#define EJECTA_HEX_SYSTEM_INSTANTIATE(Exec) template class HexSystem<Exec>;
EJECTA_FOR_EACH_EXECUTION_SPACE(EJECTA_HEX_SYSTEM_INSTANTIATE)

}  // namespace ejecta::fem
