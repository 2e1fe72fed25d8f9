/// \file
/// XDMF3 + HDF5 snapshots.
#include "core/io/field_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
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
};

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
    if (h.exists("/structure/coordinates")) {
      st.nodes = h.dims("/structure/coordinates")[0];
      st.elements = h.dims("/structure/connectivity")[0];
    }
    if (h.exists("/sph/coordinates")) st.particles = h.dims("/sph/coordinates")[0];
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
    const auto hconn = hostRead(H.connectivity());
    std::vector<std::int64_t> conn(hconn.begin(), hconn.end());
    h.write("/structure/connectivity", conn.data(), {ne, 8});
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
      const auto hpart = hostRead(H.part());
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
    std::vector<std::int64_t> ids(np);
    for (std::uint64_t i = 0; i < np; ++i) ids[i] = static_cast<std::int64_t>(i);
    h.write("/sph/connectivity", ids.data(), {np});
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
      const auto ppart = hostRead(P.part());
      std::vector<std::int32_t> part(ppart.begin(), ppart.end());
      h.write("/sph/part", part.data(), {np});
    }
    if (wants("status")) h.write("/sph/status", hostRead(P.status()).data(), {np});
  }
}

void FieldWriter::writeIndex() const {
  const bool f32 = scene_.output.field_float32;
  auto item = [&](std::ostream& o, const std::string& file, const std::string& path,
                  const std::string& dims, const char* type, int precision) {
    o << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\""
      << precision << "\" Format=\"HDF\">" << file << ":" << path << "</DataItem>";
  };
  const std::vector<Field> structure = {{"pressure", false, true, false},
                                        {"von_mises", false, true, false},
                                        {"plastic_strain", false, true, false},
                                        {"density", false, true, false},
                                        {"part", false, true, true},
                                        {"status", false, true, true},
                                        {"velocity", true, false, false},
                                        {"displacement", true, false, false},
                                        {"zone", false, true, true}};
  const std::vector<Field> sph = {
      {"velocity", true, false, false},   {"density", false, false, false},
      {"h", false, false, false},         {"pressure", false, false, false},
      {"von_mises", false, false, false}, {"plastic_strain", false, false, false},
      {"energy", false, false, false},    {"part", false, false, true},
      {"status", false, false, true},     {"id", false, false, true}};
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < steps_.size(); ++k) {
    const Step& st = steps_[k];
    o << "<Grid Name=\"step_" << k << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "<Time Value=\"" << st.time << "\"/>\n";
    if (st.elements > 0) {
      const std::string ne = std::to_string(st.elements), nn = std::to_string(st.nodes);
      o << "<Grid Name=\"structure\" GridType=\"Uniform\">\n<Topology TopologyType=\"Hexahedron\" "
        << "NumberOfElements=\"" << ne << "\">";
      item(o, st.file, "/structure/connectivity", ne + " 8", "Int", 8);
      o << "</Topology>\n<Geometry GeometryType=\"XYZ\">";
      item(o, st.file, "/structure/coordinates", nn + " 3", "Float", 8);
      o << "</Geometry>\n";
      for (const Field& f : structure) {
        if (!wants(f.name) || (f.name == "zone" && scene_.mesh.zone.empty())) continue;
        const std::string path = std::string("/structure/") + (f.cell ? "cell/" : "node/") + f.name;
        const std::string& n = f.cell ? ne : nn;
        o << "<Attribute Name=\"" << f.name << "\" AttributeType=\""
          << (f.vector ? "Vector" : "Scalar") << "\" Center=\"" << (f.cell ? "Cell" : "Node")
          << "\">";
        if (f.integer)
          item(o, st.file, path, n, f.name == "status" || f.name == "zone" ? "UChar" : "Int",
               f.name == "status" || f.name == "zone" ? 1 : 4);
        else
          item(o, st.file, path, f.vector ? n + " 3" : n, "Float", f32 ? 4 : 8);
        o << "</Attribute>\n";
      }
      o << "</Grid>\n";
    }
    if (st.particles > 0) {
      const std::string np = std::to_string(st.particles);
      o << "<Grid Name=\"sph\" GridType=\"Uniform\">\n<Topology TopologyType=\"Polyvertex\" "
        << "NumberOfElements=\"" << np << "\" NodesPerElement=\"1\">";
      item(o, st.file, "/sph/connectivity", np, "Int", 8);
      o << "</Topology>\n<Geometry GeometryType=\"XYZ\">";
      item(o, st.file, "/sph/coordinates", np + " 3", "Float", 8);
      o << "</Geometry>\n";
      for (const Field& f : sph) {
        if (!wants(f.name)) continue;
        o << "<Attribute Name=\"" << f.name << "\" AttributeType=\""
          << (f.vector ? "Vector" : "Scalar") << "\" Center=\"Node\">";
        if (f.integer)
          item(o, st.file, "/sph/" + f.name, np, f.name == "status" ? "UChar" : "Int",
               f.name == "status" ? 1 : (f.name == "id" ? 8 : 4));
        else
          item(o, st.file, "/sph/" + f.name, f.vector ? np + " 3" : np, "Float", f32 ? 4 : 8);
        o << "</Attribute>\n";
      }
      o << "</Grid>\n";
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
