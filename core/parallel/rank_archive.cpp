/// \file
/// RankArchiveWriter / RankArchiveReader (see rank_archive.hpp).
#include "core/parallel/rank_archive.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "core/driver/step_control.hpp"

namespace ejecta::parallel {

namespace {

enum class Entity { Node, Element, Particle, Model };

Entity entityOf(const std::string& name) {
  if (name.rfind("nodes/", 0) == 0 || name == "contact/node_force" ||
      name == "bonding/node_x_build")
    return Entity::Node;
  if (name == "bonding/volume_limit") return Entity::Element;
  if (name.rfind("contact/", 0) == 0) return Entity::Model;  // laid out by the contact system
  if (name.rfind("hexes/", 0) == 0) return Entity::Element;
  if (name.rfind("particles/", 0) == 0 || name == "neighbors/x_build" ||
      name == "neighbors/shape_build" || name == "neighbors/h_build")
    return Entity::Particle;
  throw std::logic_error("distributed restart: '" + name +
                         "' is not a node, element or particle array");
}

/// Budget terms each rank accumulates for what it owns: the model's is their sum.
bool additive(const std::string& name) {
  return name == "external_work" || name == "initial_total" || name == "conversion_energy";
}

bool isGroupWork(const std::string& name) {
  return name == "hexes/group_hourglass_work" || name == "hexes/group_viscous_work";
}

/// Per-part sums each rank books for what it owns (conversion energy, what the converted
/// elements handed on): the model's is their sum.
bool isPartSum(const std::string& name) {
  return name == "conversion/energy" || name == "conversion/handed_kinetic" ||
         name == "conversion/handed_internal";
}

}  // namespace

std::vector<Real> RankArchiveWriter::gather(const std::string& name,
                                            const std::vector<Real>& local) const {
  const Comm& comm = *l_.comm;
  // An array no rank holds (a system the scene lacks, a field it does not track) stays empty.
  if (comm.max(static_cast<std::int64_t>(local.size())) == 0) return {};
  const Piece& p = *l_.piece;
  const Entity kind = entityOf(name);
  if (kind == Entity::Model) return comm.root() ? local : std::vector<Real>{};
  std::vector<GlobalId> particle_ids;
  if (kind == Entity::Particle) {
    const auto g = hostRead(l_.particles->globalId());
    particle_ids.assign(g.begin(), g.end());
  }
  const std::vector<GlobalId>& ids = kind == Entity::Node      ? p.nodes
                                     : kind == Entity::Element ? p.elements
                                                               : particle_ids;
  const Index owned = kind == Entity::Node      ? p.owned_nodes
                      : kind == Entity::Element ? p.owned_elements
                                                : l_.particles->ownedCount();
  const Index model = kind == Entity::Node      ? l_.model_nodes
                      : kind == Entity::Element ? l_.model_elements
                                                : l_.model_particles;
  const Index count = static_cast<Index>(ids.size());
  const std::int64_t stride =
      comm.max(count > 0 ? static_cast<std::int64_t>(local.size()) / count : 0);
  if (stride == 0) return {};
  std::vector<Real> rows(local.begin(), local.begin() + owned * stride);
  if (name == "hexes/connectivity")  // local node indices -> global ids
    for (Real& n : rows) n = static_cast<Real>(p.nodes[static_cast<std::size_t>(n)]);
  const std::vector<std::int64_t> all_ids =
      comm.gatherToRoot(std::vector<std::int64_t>(ids.begin(), ids.begin() + owned));
  const std::vector<Real> all = comm.gatherToRoot(rows);
  if (!comm.root()) return {};
  std::vector<Real> out(static_cast<std::size_t>(model * stride), 0.0);
  for (std::size_t k = 0; k < all_ids.size(); ++k)
    for (std::int64_t c = 0; c < stride; ++c)
      out[static_cast<std::size_t>(all_ids[k] * stride + c)] =
          all[static_cast<std::size_t>(static_cast<std::int64_t>(k) * stride + c)];
  return out;
}

void RankArchiveWriter::vector(const std::string& name, const std::vector<Real>& v) {
  if (isPartSum(name)) {
    std::vector<Real> sum = v;
    l_.comm->sum(sum.data(), static_cast<int>(sum.size()));
    if (h_) h_->write("/" + name, sum.data(), {static_cast<std::uint64_t>(sum.size())});
    return;
  }
  if (!isGroupWork(name))
    throw std::logic_error("distributed restart: no rule for the vector '" + name + "'");
  // Per part over the owned groups, summed over the ranks: the one-rank run's groups.
  std::vector<Real> per_part(
      l_.model_group_parts.empty() ? 0 : static_cast<std::size_t>(l_.model_group_parts.back() + 1),
      0.0);
  for (std::size_t g = 0; g < v.size(); ++g)
    if (l_.hexes->ownedGroup(g)) per_part[l_.hexes->groups()[g].part] += v[g];
  l_.comm->sum(per_part.data(), static_cast<int>(per_part.size()));
  std::vector<Real> out;
  for (const Index part : l_.model_group_parts) out.push_back(per_part[part]);
  if (h_) h_->write("/" + name, out.data(), {static_cast<std::uint64_t>(out.size())});
}

void RankArchiveWriter::scalar(const std::string& name, const Real& v) {
  Real value = v;
  if (additive(name)) l_.comm->sum(&value, 1);
  if (h_) h_->attribute(name, value);
}
void RankArchiveWriter::scalar(const std::string& name, const std::int64_t& v) {
  // The model's next particle id: its particle count (ids 0 .. n - 1, births included); the
  // converted elements: each rank counts its own.
  const std::int64_t value = name == "particles/next_global_id"
                                 ? static_cast<std::int64_t>(l_.model_particles)
                             : name == "conversion/elements" ? l_.comm->sum(v)
                                                             : v;
  if (h_) h_->attribute(name, value);
}
void RankArchiveWriter::scalar(const std::string& name, const Index& v) {
  std::int64_t value = v;
  // The step's limit as the one-rank run names it: an element by its global id, a particle by
  // its row (the particles are written in global-id order: the row is the id).
  using driver::LimitKind;
  if (name == "limit_kind")
    value = static_cast<std::int64_t>(l_.limiting >= 0            ? LimitKind::Element
                                      : l_.limiting_particle >= 0 ? LimitKind::Particle
                                                                  : LimitKind::None);
  if (name == "limit_index") value = l_.limiting >= 0 ? l_.limiting : l_.limiting_particle;
  if (h_) h_->attribute(name, value);
}
void RankArchiveWriter::scalar(const std::string& name, const bool& v) {
  if (h_) h_->attribute(name, static_cast<std::int64_t>(v ? 1 : 0));
}

std::vector<Real> RankArchiveReader::rows(const std::string& name,
                                          const std::vector<Real>& model) const {
  if (model.empty()) return {};
  const Piece& p = *l_.piece;
  const Entity kind = entityOf(name);
  // Every row: the SPH restore keeps the share, the contact system its slaves.
  if (kind == Entity::Particle || kind == Entity::Model) return model;
  const std::vector<GlobalId>& ids = kind == Entity::Node ? p.nodes : p.elements;
  const Index count = kind == Entity::Node ? l_.model_nodes : l_.model_elements;
  const std::size_t stride = model.size() / static_cast<std::size_t>(count);
  std::vector<Real> out;
  out.reserve(ids.size() * stride);
  for (const GlobalId g : ids)
    for (std::size_t c = 0; c < stride; ++c)
      out.push_back(model[static_cast<std::size_t>(g) * stride + c]);
  if (name == "hexes/connectivity") {  // global node ids -> this rank's node indices
    std::vector<Real> local(static_cast<std::size_t>(l_.model_nodes), -1.0);
    for (std::size_t k = 0; k < p.nodes.size(); ++k) local[p.nodes[k]] = static_cast<Real>(k);
    for (Real& n : out) n = local[static_cast<std::size_t>(n)];
  }
  return out;
}

void RankArchiveReader::vector(const std::string& name, std::vector<Real>& v) {
  if (isPartSum(name)) {  // rank 0 carries the model's sums
    v = h_.readDouble("/" + name);
    if (!l_.comm->root()) std::fill(v.begin(), v.end(), 0.0);
    return;
  }
  if (!isGroupWork(name))
    throw std::logic_error("distributed restart: no rule for the vector '" + name + "'");
  const std::vector<Real> per_group = h_.readDouble("/" + name);
  // Each part's sum goes to the first owned group of that part on the lowest rank owning one.
  std::fill(v.begin(), v.end(), 0.0);
  const Comm& comm = *l_.comm;
  for (std::size_t k = 0; k < l_.model_group_parts.size() && k < per_group.size(); ++k) {
    const Index part = l_.model_group_parts[k];
    std::int64_t mine = -1;
    for (std::size_t g = 0; g < v.size() && mine < 0; ++g)
      if (l_.hexes->ownedGroup(g) && l_.hexes->groups()[g].part == part)
        mine = static_cast<std::int64_t>(g);
    const Real first =
        comm.min(mine >= 0 ? static_cast<Real>(comm.rank()) : std::numeric_limits<Real>::max());
    if (mine >= 0 && static_cast<Real>(comm.rank()) == first)
      v[static_cast<std::size_t>(mine)] = per_group[k];
  }
}

void RankArchiveReader::scalar(const std::string& name, Real& v) {
  v = h_.attributeDouble(name);
  if (additive(name) && !l_.comm->root()) v = 0.0;  // rank 0 carries the model's sum
}

void RankArchiveReader::scalar(const std::string& name, Index& v) {
  const std::int64_t value = h_.attributeInt64(name);
  if (name == "limit_kind" && value == static_cast<std::int64_t>(driver::LimitKind::Particle)) {
    // A particle by its row of the file: its global id names it on every rank (Remote here:
    // the step's limit is recomputed at the next force pass).
    const std::vector<std::int64_t> ids = h_.readInt64("/particles/global_id");
    limiting_particle_ = ids.at(static_cast<std::size_t>(h_.attributeInt64("limit_index")));
    limit_kind_ = 1;
    v = static_cast<Index>(driver::LimitKind::Remote);
    return;
  }
  if (name == "limit_index" && limit_kind_ == 1) {
    v = -1;
    return;
  }
  if (name == "limit_kind") {
    // Element only on the ranks holding the limiting element; Remote elsewhere.
    limiting_ = h_.attributeInt64("limit_index");
    const auto& ids = l_.piece->elements;
    const bool here = limiting_ >= 0 && std::find(ids.begin(), ids.end(), limiting_) != ids.end();
    v = static_cast<Index>(limiting_ < 0 ? driver::LimitKind::None
                           : here        ? driver::LimitKind::Element
                                         : driver::LimitKind::Remote);
    return;
  }
  if (name == "limit_index") {
    const auto& ids = l_.piece->elements;
    const auto it = std::find(ids.begin(), ids.end(), value);
    v = value >= 0 && it != ids.end() ? static_cast<Index>(it - ids.begin()) : Index(-1);
    return;
  }
  v = static_cast<Index>(value);
}

}  // namespace ejecta::parallel
