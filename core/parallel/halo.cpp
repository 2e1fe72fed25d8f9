/// \file
/// NodeHalo: plan, exchange and the step reduction.
#include "core/parallel/halo.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/parallel/halo_detail.hpp"

namespace ejecta::parallel {

using detail::since;

NodeHalo::NodeHalo(const Comm& comm, const Decomposition& d, const Piece& p,
                   std::vector<std::uint8_t> contact_only)
    : comm_(comm),
      owned_nodes_(p.owned_nodes),
      contact_only_(std::move(contact_only)),
      fixed_(static_cast<std::size_t>(comm.size())),
      contact_(static_cast<std::size_t>(comm.size())),
      node_id_(p.nodes),
      elements_(static_cast<GlobalId>(d.element_rank.size())) {
  for (const GlobalId n : p.nodes) node_owner_.push_back(d.node_rank[n]);
  // Ghosts by owner, ascending global id within each (the piece lists ghosts ascending); those
  // only contact brings wait for wantMasterNodes.
  std::vector<std::vector<std::int64_t>> wanted(static_cast<std::size_t>(comm.size()));
  for (std::size_t k = static_cast<std::size_t>(p.owned_nodes); k < p.nodes.size(); ++k) {
    if (!contact_only_.empty() && contact_only_[k]) continue;
    const int owner = d.node_rank[p.nodes[k]];
    fixed_[owner].recv.push_back(static_cast<Index>(k));
    wanted[owner].push_back(p.nodes[k]);
  }
  // Each owner learns which of its nodes each rank wants, in the order that rank receives them.
  const std::vector<std::vector<std::int64_t>> asked = comm.allToAll(wanted);
  for (int r = 0; r < comm.size(); ++r) fixed_[r].send = ownedIndices(asked[r], r);
  joinLists();
}

std::vector<Index> NodeHalo::ownedIndices(const std::vector<std::int64_t>& ids, int from) const {
  const auto owned_begin = node_id_.begin(), owned_end = node_id_.begin() + owned_nodes_;
  std::vector<Index> local;
  for (const std::int64_t g : ids) {
    const auto it = std::lower_bound(owned_begin, owned_end, g);
    if (it == owned_end || *it != g)
      throw std::logic_error("halo: rank " + std::to_string(from) + " asked for node " +
                             std::to_string(g) + ", which this rank does not own");
    local.push_back(static_cast<Index>(it - owned_begin));
  }
  return local;
}

void NodeHalo::joinLists() {
  links_.clear();
  for (std::size_t r = 0; r < fixed_.size(); ++r) {
    const Lists &f = fixed_[r], &c = contact_[r];
    if (f.send.empty() && f.recv.empty() && c.send.empty() && c.recv.empty()) continue;
    Link l;
    l.rank = static_cast<int>(r);
    l.send = f.send, l.recv = f.recv;
    l.send.insert(l.send.end(), c.send.begin(), c.send.end());
    l.recv.insert(l.recv.end(), c.recv.begin(), c.recv.end());
    l.send_buf.resize(6 * l.send.size());
    l.recv_buf.resize(6 * l.recv.size());
    links_.push_back(std::move(l));
  }
  sends_.clear(), recvs_.clear();
  for (Link& l : links_) {  // links_ no longer grows: the buffers stay where they are
    if (!l.send.empty()) sends_.push_back({l.rank, &l.send_buf});
    if (!l.recv.empty()) recvs_.push_back({l.rank, &l.recv_buf});
  }
}

void NodeHalo::wantMasterNodes(const std::vector<Index>& wanted, NodeState& nodes) {
  if (contact_only_.empty()) return;
  finishGhostNodes(nodes);  // (nothing in flight while the plan changes)
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Index> mine;
  for (const Index n : wanted)
    if (contact_only_[static_cast<std::size_t>(n)]) mine.push_back(n);
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  std::vector<std::vector<std::int64_t>> ids(static_cast<std::size_t>(comm_.size()));
  for (Lists& c : contact_) c = Lists{};
  for (const Index n : mine) {
    const int owner = node_owner_[static_cast<std::size_t>(n)];
    contact_[owner].recv.push_back(n);
    ids[owner].push_back(node_id_[static_cast<std::size_t>(n)]);
  }
  const std::vector<std::vector<std::int64_t>> asked = comm_.allToAll(ids);
  for (int r = 0; r < comm_.size(); ++r) contact_[r].send = ownedIndices(asked[r], r);
  joinLists();
  halo_s_ += since(t0);
  // Their state now (they have not travelled since they were last wanted), through the whole
  // plan: the others are current already and take the same bits again.
  updateGhostNodes(nodes);
  updateGhostMasses(nodes);
}

Index NodeHalo::contactOnlyGhosts() const {
  return static_cast<Index>(std::count(contact_only_.begin(), contact_only_.end(), 1));
}
Index NodeHalo::contactNodesReceived() const {
  Index n = 0;
  for (const Lists& c : contact_) n += static_cast<Index>(c.recv.size());
  return n;
}

Index NodeHalo::sentNodes() const {
  Index n = 0;
  for (const Link& l : links_) n += static_cast<Index>(l.send.size());
  return n;
}
Index NodeHalo::receivedNodes() const {
  Index n = 0;
  for (const Link& l : links_) n += static_cast<Index>(l.recv.size());
  return n;
}

void NodeHalo::updateGhostNodes(NodeState& nodes) {
  beginGhostNodes(nodes);
  finishGhostNodes(nodes);
}

/// The node halo's message tag: no other exchange uses it, so the particles' refreshes (tag 17)
/// may run while the nodes' messages are in flight.
constexpr int kNodeTag = 18;

void NodeHalo::beginGhostNodes(NodeState& nodes) {
  if (links_.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const auto x = hostRead(nodes.position()), v = hostRead(nodes.velocity());
  for (Link& l : links_)
    for (std::size_t k = 0; k < l.send.size(); ++k)
      for (int a = 0; a < 3; ++a) {
        l.send_buf[6 * k + a] = x[3 * l.send[k] + a];
        l.send_buf[6 * k + 3 + a] = v[3 * l.send[k] + a];
      }
  comm_.post(sends_, recvs_, kNodeTag, pending_);
  halo_s_ += since(t0);
}

void NodeHalo::finishGhostNodes(NodeState& nodes) {
  if (links_.empty() || !pending_.active()) return;
  const auto t0 = std::chrono::steady_clock::now();
  comm_.wait(pending_);
  auto x = hostEdit(nodes.position()), v = hostEdit(nodes.velocity());
  for (Link& l : links_)
    for (std::size_t k = 0; k < l.recv.size(); ++k)
      for (int a = 0; a < 3; ++a) {
        x[3 * l.recv[k] + a] = l.recv_buf[6 * k + a];
        v[3 * l.recv[k] + a] = l.recv_buf[6 * k + 3 + a];
      }
  halo_s_ += since(t0);
}

Real NodeHalo::inIdOrder(const std::vector<std::pair<GlobalId, Real>>& mine) const {
  std::vector<Real> flat;
  for (const auto& [id, v] : mine) flat.insert(flat.end(), {static_cast<Real>(id), v});
  const std::vector<Real> all = comm_.allGather(flat);
  std::vector<std::pair<GlobalId, Real>> pairs;
  for (std::size_t k = 0; k < all.size(); k += 2)
    pairs.emplace_back(static_cast<GlobalId>(all[k]), all[k + 1]);
  std::sort(pairs.begin(), pairs.end());
  Real total = 0.0;
  for (const auto& [id, v] : pairs) total += v;
  return total;
}

void NodeHalo::updateGhostMasses(NodeState& nodes) {
  if (links_.empty()) return;
  std::vector<std::vector<Real>> send(links_.size()), recv(links_.size());
  std::vector<Message> sends, recvs;
  auto m = hostEdit(nodes.mass());
  for (std::size_t k = 0; k < links_.size(); ++k) {
    const Link& l = links_[k];
    for (const Index n : l.send) send[k].push_back(m[n]);
    recv[k].resize(l.recv.size());
    if (!send[k].empty()) sends.push_back({l.rank, &send[k]});
    if (!recv[k].empty()) recvs.push_back({l.rank, &recv[k]});
  }
  comm_.exchange(sends, recvs);
  for (std::size_t k = 0; k < links_.size(); ++k)
    for (std::size_t i = 0; i < links_[k].recv.size(); ++i) m[links_[k].recv[i]] = recv[k][i];
}

void NodeHalo::reduceStep(driver::StepLimit& limit, const State& st) {
  const auto t0 = std::chrono::steady_clock::now();
  using driver::LimitKind;
  if (limit.kind != LimitKind::None && limit.kind != LimitKind::Element &&
      limit.kind != LimitKind::Particle)
    throw std::logic_error("distributed runs reduce element and particle step limits only");
  // One id space for the min-loc: elements' global ids, then particles' after them.
  const bool mine = limit.kind != LimitKind::None;
  GlobalId id = std::numeric_limits<GlobalId>::max();
  if (limit.kind == LimitKind::Element) id = hostRead(st.hexes.globalId())[limit.index];
  if (limit.kind == LimitKind::Particle)
    id = elements_ + hostRead(st.particles.globalId())[limit.index];
  const auto [dt, gid] = comm_.minLoc(mine ? limit.dt : std::numeric_limits<Real>::infinity(), id);
  limiting_ = limiting_particle_ = -1;
  if (gid == std::numeric_limits<GlobalId>::max()) {
    limit = {};
  } else {
    if (gid < elements_)
      limiting_ = gid;
    else
      limiting_particle_ = gid - elements_;
    if (!(mine && id == gid)) limit = {dt, LimitKind::Remote, -1};
  }
  reduce_s_ += since(t0);
}

}  // namespace ejecta::parallel
