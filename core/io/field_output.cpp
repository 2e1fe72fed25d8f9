/// \file
/// XDMF3 + HDF5 snapshots.
#include "core/io/field_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/io/h5.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta::io {

namespace fs = std::filesystem;

namespace {

/// Pressure (-tr sigma / 3) and von Mises stress of a symmetric stress (xx yy zz xy yz zx).
void pressureAndMises(const Real* s, Real& p, Real& vm) {
  const math::Sym a{{s[0], s[1], s[2], s[3], s[4], s[5]}};
  p = -math::trace(a) / 3.0;
  vm = math::vonMises(a);
}

struct Field {
  std::string name;
  bool vector;  ///< 3 components
  bool cell;    ///< cell-centred (structure) rather than node
  bool integer;
  const char* unit;  ///< SI; "1" for a dimensionless quantity, "" for an index or a code
};

/// Contiguous runs of equal part index over n rows.
template <class PartOf>
std::vector<std::int64_t> partRuns(std::uint64_t n, PartOf part) {
  std::vector<std::int64_t> runs;  // part, begin, count
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::int64_t p = part(i);
    if (runs.empty() || runs[runs.size() - 3] != p)
      runs.insert(runs.end(), {p, std::int64_t(i), 0});
    ++runs.back();
  }
  return runs;
}

}  // namespace

FieldWriter::FieldWriter(const fs::path& dir, const scene::Scene& s,
                         std::optional<double> resume_time)
    : dir_(dir), scene_(s) {
  if (!resume_time) return;
  // Snapshots of the run being continued, in order, up to the restart time.
  for (std::size_t k = 0;; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "fields_%04zu.h5", k);
    if (!fs::exists(dir / name)) break;
    const H5File h = H5File::open((dir / name).string());
    const double t = h.attributeDouble("time");
    if (t > *resume_time * (1 + 1e-12)) break;
    Step st;
    st.time = t;
    st.file = name;
    auto runs = [&](const std::string& path, std::vector<Run>& out) {
      const auto r = h.readInt64(path);
      for (std::size_t j = 0; j + 2 < r.size(); j += 3) out.push_back({r[j], r[j + 1], r[j + 2]});
    };
    if (h.exists("/structure/coordinates")) {
      st.nodes = h.dims("/structure/coordinates")[0];
      runs("/structure/runs", st.hex_runs);
      for (const Run& r : st.hex_runs) st.elements += static_cast<std::uint64_t>(r.count);
    }
    if (h.exists("/sph/coordinates")) {
      st.particles = h.dims("/sph/coordinates")[0];
      runs("/sph/runs", st.sph_runs);
    }
    steps_.push_back(st);
  }
}

bool FieldWriter::wants(const std::string& field) const {
  const auto& f = scene_.output.fields;
  return f.empty() || std::find(f.begin(), f.end(), field) != f.end();
}

void FieldWriter::write(const State& state) {
  char name[32];
  std::snprintf(name, sizeof name, "fields_%04zu.h5", steps_.size());
  const fs::path final_path = dir_ / name, tmp = dir_ / (std::string(name) + ".tmp");
  Step st;
  st.time = state.clock.time;
  st.file = name;
  if (!mesh_written_ && state.hexes.size() > 0) writeMesh(state);
  {
    H5File h = H5File::create(tmp.string());
    h.attribute("time", static_cast<double>(state.clock.time));
    h.attribute("cycle", static_cast<std::int64_t>(state.clock.cycle));
    writeStructure(h, state, st);
    writeParticles(h, state, st);
    h.close();
  }
  fs::rename(tmp, final_path);
  last_bytes_ = fs::file_size(final_path);
  steps_.push_back(st);
  writeIndex();
}

void FieldWriter::writeStructure(H5File& h, const State& state, Step& st) const {
  const bool f32 = scene_.output.field_float32;
  const NodeState& N = state.nodes;
  const HexState& H = state.hexes;
  const std::uint64_t nn = static_cast<std::uint64_t>(N.size()),
                      ne = static_cast<std::uint64_t>(H.size());
  st.nodes = nn;
  st.elements = ne;
  if (ne > 0) {
    h.write("/structure/coordinates", hostRead(N.position()).data(), {nn, 3});
    const auto hpart = hostRead(H.part());
    const auto runs = partRuns(ne, [&](std::uint64_t e) { return hpart[static_cast<Index>(e)]; });
    h.write("/structure/runs", runs.data(), {runs.size() / 3, 3});
    for (std::size_t k = 0; k < runs.size(); k += 3)
      st.hex_runs.push_back({runs[k], runs[k + 1], runs[k + 2]});
    std::vector<double> p(ne), vm(ne);
    const auto sigma = hostRead(H.stress());
    for (std::uint64_t e = 0; e < ne; ++e) pressureAndMises(sigma.data() + 6 * e, p[e], vm[e]);
    if (wants("pressure")) h.write("/structure/cell/pressure", p.data(), {ne}, f32);
    if (wants("von_mises")) h.write("/structure/cell/von_mises", vm.data(), {ne}, f32);
    if (wants("plastic_strain"))
      h.write("/structure/cell/plastic_strain", hostRead(H.plasticStrain()).data(), {ne}, f32);
    if (wants("density"))
      h.write("/structure/cell/density", hostRead(H.density()).data(), {ne}, f32);
    if (wants("part")) {
      std::vector<std::int32_t> part(hpart.begin(), hpart.end());
      h.write("/structure/cell/part", part.data(), {ne});
    }
    if (wants("status")) h.write("/structure/cell/status", hostRead(H.status()).data(), {ne});
    if (!scene_.mesh.zone.empty() && wants("zone"))
      h.write("/structure/cell/zone", scene_.mesh.zone.data(), {ne});
    if (wants("velocity"))
      h.write("/structure/node/velocity", hostRead(N.velocity()).data(), {nn, 3}, f32);
    if (wants("displacement")) {
      std::vector<double> u(3 * nn);
      const auto x = hostRead(N.position());
      for (std::uint64_t i = 0; i < 3 * nn; ++i) u[i] = x[static_cast<Index>(i)] - scene_.mesh.x[i];
      h.write("/structure/node/displacement", u.data(), {nn, 3}, f32);
    }
  }
}

void FieldWriter::writeParticles(H5File& h, const State& state, Step& st) const {
  const bool f32 = scene_.output.field_float32;
  const ParticleState& P = state.particles;
  const std::uint64_t np = static_cast<std::uint64_t>(P.size());
  st.particles = np;
  if (np > 0) {
    h.write("/sph/coordinates", hostRead(P.position()).data(), {np, 3});
    // Polyvertex cells: particle i is cell i (each part's grid takes its first `count` rows,
    // indices into its own slab of the coordinates).
    std::vector<std::int32_t> ids(np);
    for (std::uint64_t i = 0; i < np; ++i) ids[i] = static_cast<std::int32_t>(i);
    h.write("/sph/connectivity", ids.data(), {np});
    const auto ppart = hostRead(P.part());
    const auto runs = partRuns(np, [&](std::uint64_t i) { return ppart[static_cast<Index>(i)]; });
    h.write("/sph/runs", runs.data(), {runs.size() / 3, 3});
    for (std::size_t k = 0; k < runs.size(); k += 3)
      st.sph_runs.push_back({runs[k], runs[k + 1], runs[k + 2]});
    if (wants("velocity")) h.write("/sph/velocity", hostRead(P.velocity()).data(), {np, 3}, f32);
    if (wants("density")) h.write("/sph/density", hostRead(P.density()).data(), {np}, f32);
    if (wants("h")) h.write("/sph/h", hostRead(P.smoothingLength()).data(), {np}, f32);
    if (wants("pressure") || wants("von_mises")) {
      std::vector<double> p(np), vm(np);
      const auto sigma = hostRead(P.stress());
      for (std::uint64_t i = 0; i < np; ++i) pressureAndMises(sigma.data() + 6 * i, p[i], vm[i]);
      if (wants("pressure")) h.write("/sph/pressure", p.data(), {np}, f32);
      if (wants("von_mises")) h.write("/sph/von_mises", vm.data(), {np}, f32);
    }
    if (wants("plastic_strain"))
      h.write("/sph/plastic_strain", hostRead(P.plasticStrain()).data(), {np}, f32);
    if (wants("energy")) h.write("/sph/energy", hostRead(P.energy()).data(), {np}, f32);
    if (wants("id")) {
      // Persistent: particles are re-sorted during a run; the id follows one between steps.
      std::vector<std::int64_t> gid(np);
      const auto id = hostRead(P.globalId());
      for (Index i = 0; i < P.size(); ++i) gid[i] = static_cast<std::int64_t>(id[i]);
      h.write("/sph/id", gid.data(), {np});
    }
    if (wants("part")) {
      std::vector<std::int32_t> part(ppart.begin(), ppart.end());
      h.write("/sph/part", part.data(), {np});
    }
    if (wants("status")) h.write("/sph/status", hostRead(P.status()).data(), {np});
  }
}

void FieldWriter::writeMesh(const State& state) {
  const HexState& H = state.hexes;
  const std::uint64_t ne = static_cast<std::uint64_t>(H.size());
  const auto hconn = hostRead(H.connectivity());
  const auto hpart = hostRead(H.part());
  const auto runs = partRuns(ne, [&](std::uint64_t e) { return hpart[static_cast<Index>(e)]; });
  // Each run's connectivity counts from the lowest node its cells use.
  std::vector<std::int64_t> conn(hconn.begin(), hconn.end()), slabs;
  node_slabs_.clear();
  for (std::size_t k = 0; k < runs.size(); k += 3) {
    std::int64_t lo = std::numeric_limits<std::int64_t>::max(), hi = -1;
    for (std::int64_t i = 8 * runs[k + 1]; i < 8 * (runs[k + 1] + runs[k + 2]); ++i)
      lo = std::min(lo, conn[i]), hi = std::max(hi, conn[i]);
    for (std::int64_t i = 8 * runs[k + 1]; i < 8 * (runs[k + 1] + runs[k + 2]); ++i) conn[i] -= lo;
    node_slabs_.push_back({runs[k], lo, hi - lo + 1});
    slabs.insert(slabs.end(), {runs[k], lo, hi - lo + 1});
  }
  conn32_ = state.nodes.size() <= std::numeric_limits<std::int32_t>::max();
  const fs::path final_path = dir_ / "fields_mesh.h5", tmp = dir_ / "fields_mesh.h5.tmp";
  {
    H5File h = H5File::create(tmp.string());
    if (conn32_) {
      std::vector<std::int32_t> c32(conn.begin(), conn.end());
      h.write("/structure/connectivity", c32.data(), {ne, 8});
    } else {
      h.write("/structure/connectivity", conn.data(), {ne, 8});
    }
    h.write("/structure/node_slabs", slabs.data(), {slabs.size() / 3, 3});
    // Each cell's index in the whole mesh (a part's block numbers its cells from 0): the id
    // glstat's limiting_id, [[gauge]] element and the log name.
    std::vector<std::int32_t> ids(ne);
    for (std::uint64_t e = 0; e < ne; ++e) ids[e] = static_cast<std::int32_t>(e);
    h.write("/structure/element", ids.data(), {ne});
    h.close();
  }
  fs::rename(tmp, final_path);
  mesh_written_ = true;
}

void FieldWriter::writeIndex() const {
  const bool f32 = scene_.output.field_float32;
  auto item = [&](std::ostream& o, const std::string& file, const std::string& path,
                  const std::string& dims, const char* type, int precision) {
    o << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\""
      << precision << "\" Format=\"HDF\">" << file << ":" << path << "</DataItem>";
  };
  // Rows [begin, begin + count) of a dataset of `rows` rows and `cols` columns (0: 1-D).
  auto slab = [&](std::ostream& o, const std::string& file, const std::string& path,
                  std::uint64_t rows, int cols, const Run& r, const char* type, int precision) {
    const std::string c = std::to_string(r.count), n = std::to_string(rows);
    const std::string k = std::to_string(cols);
    o << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << c << (cols ? " " + k : "")
      << "\" Type=\"HyperSlab\"><DataItem Dimensions=\"3 " << (cols ? 2 : 1)
      << "\" Format=\"XML\">";
    if (cols)
      o << r.begin << " 0 1 1 " << c << " " << k;
    else
      o << r.begin << " 1 " << c;
    o << "</DataItem>";
    item(o, file, path, cols ? n + " " + k : n, type, precision);
    o << "</DataItem>";
  };
  auto typeOf = [&](const Field& f) -> std::pair<const char*, int> {
    if (!f.integer) return {"Float", f32 ? 4 : 8};
    if (f.name == "status" || f.name == "zone") return {"UChar", 1};
    return {"Int", f.name == "id" ? 8 : 4};
  };
  auto attributeHead = [](std::ostream& o, const Field& f, const char* center) {
    o << "<Attribute Name=\"" << f.name << "\" AttributeType=\"" << (f.vector ? "Vector" : "Scalar")
      << "\" Center=\"" << center << "\">";
    if (*f.unit) o << "<Information Name=\"units\" Value=\"" << f.unit << "\"/>";
  };
  // A part's grid is named after it; a part in several runs gets " (2)", ... after the first.
  auto gridNames = [&](const std::vector<Run>& runs) {
    std::vector<std::string> names;
    std::vector<int> seen(scene_.parts.size(), 0);
    for (const Run& r : runs) {
      const auto p = static_cast<std::size_t>(r.part);
      std::string n = p < scene_.parts.size() ? scene_.parts[p].name : "part " + std::to_string(p);
      if (p < seen.size() && seen[p]++ > 0) n += " (" + std::to_string(seen[p]) + ")";
      names.push_back(n);
    }
    return names;
  };
  const std::vector<Field> structure = {{"pressure", false, true, false, "Pa"},
                                        {"von_mises", false, true, false, "Pa"},
                                        {"plastic_strain", false, true, false, "1"},
                                        {"density", false, true, false, "kg/m^3"},
                                        {"part", false, true, true, ""},
                                        {"status", false, true, true, ""},
                                        {"velocity", true, false, false, "m/s"},
                                        {"displacement", true, false, false, "m"},
                                        {"zone", false, true, true, ""}};
  const std::vector<Field> sph = {
      {"velocity", true, false, false, "m/s"},  {"density", false, false, false, "kg/m^3"},
      {"h", false, false, false, "m"},          {"pressure", false, false, false, "Pa"},
      {"von_mises", false, false, false, "Pa"}, {"plastic_strain", false, false, false, "1"},
      {"energy", false, false, false, "J/kg"},  {"part", false, false, true, ""},
      {"status", false, false, true, ""},       {"id", false, false, true, ""}};
  // One grid of one part at one snapshot, with its Time.
  auto hexGrid = [&](std::ostream& o, const std::string& name, const Step& st, std::size_t r) {
    const Run& run = st.hex_runs[r];
    o << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n<Time Value=\"" << st.time
      << "\"/>\n<Topology TopologyType=\"Hexahedron\" NumberOfElements=\"" << run.count << "\">";
    slab(o, "fields_mesh.h5", "/structure/connectivity", st.elements, 8, run, "Int",
         conn32_ ? 4 : 8);
    const Run nodes =
        r < node_slabs_.size() ? node_slabs_[r] : Run{run.part, 0, std::int64_t(st.nodes)};
    o << "</Topology>\n<Geometry GeometryType=\"XYZ\">";
    slab(o, st.file, "/structure/coordinates", st.nodes, 3, nodes, "Float", 8);
    o << "</Geometry>\n";
    o << "<Attribute Name=\"element\" AttributeType=\"Scalar\" Center=\"Cell\">";
    slab(o, "fields_mesh.h5", "/structure/element", st.elements, 0, run, "Int", 4);
    o << "</Attribute>\n";
    for (const Field& f : structure) {
      if (!wants(f.name) || (f.name == "zone" && scene_.mesh.zone.empty())) continue;
      const std::string path = std::string("/structure/") + (f.cell ? "cell/" : "node/") + f.name;
      const auto [type, precision] = typeOf(f);
      attributeHead(o, f, f.cell ? "Cell" : "Node");
      if (f.cell)
        slab(o, st.file, path, st.elements, 0, run, type, precision);
      else
        slab(o, st.file, path, st.nodes, f.vector ? 3 : 0, nodes, type, precision);
      o << "</Attribute>\n";
    }
    o << "</Grid>\n";
  };
  auto sphGrid = [&](std::ostream& o, const std::string& name, const Step& st, std::size_t r) {
    const Run& run = st.sph_runs[r];
    o << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n<Time Value=\"" << st.time
      << "\"/>\n<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << run.count
      << "\" NodesPerElement=\"1\">";
    slab(o, st.file, "/sph/connectivity", st.particles, 0, Run{run.part, 0, run.count}, "Int", 4);
    o << "</Topology>\n<Geometry GeometryType=\"XYZ\">";
    slab(o, st.file, "/sph/coordinates", st.particles, 3, run, "Float", 8);
    o << "</Geometry>\n";
    for (const Field& f : sph) {
      if (!wants(f.name)) continue;
      const auto [type, precision] = typeOf(f);
      attributeHead(o, f, "Node");
      slab(o, st.file, "/sph/" + f.name, st.particles, f.vector ? 3 : 0, run, type, precision);
      o << "</Attribute>\n";
    }
    o << "</Grid>\n";
  };
  // A Spatial collection of Temporal collections, one per block: ParaView names each block
  // after its collection ("plate", "soil particles"); a block is absent at the snapshots
  // where its part has no entity (particles not born yet).
  struct Block {
    std::string name;
    bool sph;
    std::vector<std::pair<std::size_t, std::size_t>> at;  ///< (step, run)
  };
  std::vector<Block> blocks;
  auto blockFor = [&](const std::string& name, bool is_sph) -> Block& {
    for (Block& b : blocks)
      if (b.name == name && b.sph == is_sph) return b;
    return blocks.emplace_back(Block{name, is_sph, {}});
  };
  for (std::size_t k = 0; k < steps_.size(); ++k) {
    const Step& st = steps_[k];
    if (st.elements > 0) {
      const auto names = gridNames(st.hex_runs);
      for (std::size_t r = 0; r < names.size(); ++r) blockFor(names[r], false).at.push_back({k, r});
    }
    if (st.particles > 0) {
      const auto names = gridNames(st.sph_runs);
      for (std::size_t r = 0; r < names.size(); ++r)
        blockFor(names[r] + " particles", true).at.push_back({k, r});
    }
  }
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"ejecta\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
  for (const Block& b : blocks) {
    o << "<Grid Name=\"" << b.name << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& [k, r] : b.at) {
      if (b.sph)
        sphGrid(o, b.name, steps_[k], r);
      else
        hexGrid(o, b.name, steps_[k], r);
    }
    o << "</Grid>\n";
  }
  o << "</Grid>\n</Domain>\n</Xdmf>\n";
  const fs::path tmp = dir_ / "fields.xdmf.tmp";
  {
    std::ofstream f(tmp);
    f << o.str();
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, dir_ / "fields.xdmf");
}

}  // namespace ejecta::io
