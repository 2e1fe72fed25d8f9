/// \file
/// HDF5 C API wrappers.
#include "core/io/h5.hpp"

#include <hdf5.h>

#include <stdexcept>

namespace ejecta::io {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("HDF5: " + path + ": " + what);
}

void quiet() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

/// Closes an HDF5 handle of any kind at scope exit.
struct Handle {
  hid_t id;
  herr_t (*closer)(hid_t);
  ~Handle() {
    if (id >= 0) closer(id);
  }
};

/// Makes the groups on the way to name ("/a/b/c" makes /a and /a/b).
void makeGroups(hid_t file, const std::string& name) {
  for (std::size_t p = name.find('/', 1); p != std::string::npos; p = name.find('/', p + 1)) {
    const std::string g = name.substr(0, p);
    if (H5Lexists(file, g.c_str(), H5P_DEFAULT) > 0) continue;
    Handle h{H5Gcreate2(file, g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    if (h.id < 0) throw std::runtime_error("HDF5: cannot create group " + g);
  }
}

void writeRaw(hid_t file, const std::string& path, const std::string& name, hid_t mem_type,
              hid_t file_type, const void* data, const std::vector<std::uint64_t>& dims) {
  makeGroups(file, name);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  Handle space{H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), H5Sclose};
  Handle set{
      H5Dcreate2(file, name.c_str(), file_type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose};
  if (set.id < 0) fail(path, "cannot create dataset " + name);
  std::uint64_t n = 1;
  for (auto x : dims) n *= x;
  if (n > 0 && H5Dwrite(set.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path, "cannot write dataset " + name);
}

template <class T>
std::vector<T> readRaw(hid_t file, const std::string& path, const std::string& name, hid_t mem_type,
                       std::int64_t count) {
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) fail(path, "no dataset " + name);
  Handle set{H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (set.id < 0) fail(path, "cannot open dataset " + name);
  Handle space{H5Dget_space(set.id), H5Sclose};
  const hssize_t n = H5Sget_simple_extent_npoints(space.id);
  if (n < 0) fail(path, "bad dataspace of " + name);
  if (count >= 0 && n != count)
    fail(path, "dataset " + name + " has " + std::to_string(n) + " values, expected " +
                   std::to_string(count));
  std::vector<T> out(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(set.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(path, "cannot read dataset " + name);
  return out;
}

template <class T>
void writeAttribute(hid_t file, const std::string& path, const std::string& name, hid_t type,
                    const T* value) {
  if (H5Aexists(file, name.c_str()) > 0) H5Adelete(file, name.c_str());
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate2(file, name.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, type, value) < 0) fail(path, "cannot write attribute " + name);
}

template <class T>
T readAttribute(hid_t file, const std::string& path, const std::string& name, hid_t type) {
  if (H5Aexists(file, name.c_str()) <= 0) fail(path, "no attribute " + name);
  Handle a{H5Aopen(file, name.c_str(), H5P_DEFAULT), H5Aclose};
  T v{};
  if (a.id < 0 || H5Aread(a.id, type, &v) < 0) fail(path, "cannot read attribute " + name);
  return v;
}

}  // namespace

H5File H5File::create(const std::string& path) {
  quiet();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) fail(path, "cannot create the file");
  return H5File(id, path);
}

H5File H5File::open(const std::string& path) {
  quiet();
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) fail(path, "cannot open the file (missing, truncated or not HDF5)");
  return H5File(id, path);
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void H5File::close() {
  if (id_ < 0) return;
  const herr_t r = H5Fclose(id_);
  id_ = -1;
  if (r < 0) fail(path_, "cannot close the file");
}

void H5File::write(const std::string& name, const double* data,
                   const std::vector<std::uint64_t>& dims, bool as_float32) {
  writeRaw(id_, path_, name, H5T_NATIVE_DOUBLE, as_float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, data,
           dims);
}
void H5File::write(const std::string& name, const std::int64_t* data,
                   const std::vector<std::uint64_t>& dims) {
  writeRaw(id_, path_, name, H5T_NATIVE_INT64, H5T_STD_I64LE, data, dims);
}
void H5File::write(const std::string& name, const std::int32_t* data,
                   const std::vector<std::uint64_t>& dims) {
  writeRaw(id_, path_, name, H5T_NATIVE_INT32, H5T_STD_I32LE, data, dims);
}
void H5File::write(const std::string& name, const std::uint8_t* data,
                   const std::vector<std::uint64_t>& dims) {
  writeRaw(id_, path_, name, H5T_NATIVE_UINT8, H5T_STD_U8LE, data, dims);
}

bool H5File::exists(const std::string& name) const {
  return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::uint64_t> H5File::dims(const std::string& name) const {
  if (!exists(name)) fail(path_, "no dataset " + name);
  Handle set{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  Handle space{H5Dget_space(set.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank < 0) fail(path_, "bad dataspace of " + name);
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id, d.data(), nullptr);
  return std::vector<std::uint64_t>(d.begin(), d.end());
}

std::vector<double> H5File::readDouble(const std::string& name, std::int64_t count) const {
  return readRaw<double>(id_, path_, name, H5T_NATIVE_DOUBLE, count);
}
std::vector<std::int64_t> H5File::readInt64(const std::string& name, std::int64_t count) const {
  return readRaw<std::int64_t>(id_, path_, name, H5T_NATIVE_INT64, count);
}
std::vector<std::int32_t> H5File::readInt32(const std::string& name, std::int64_t count) const {
  return readRaw<std::int32_t>(id_, path_, name, H5T_NATIVE_INT32, count);
}
std::vector<std::uint8_t> H5File::readUInt8(const std::string& name, std::int64_t count) const {
  return readRaw<std::uint8_t>(id_, path_, name, H5T_NATIVE_UINT8, count);
}

void H5File::attribute(const std::string& name, double value) {
  writeAttribute(id_, path_, name, H5T_NATIVE_DOUBLE, &value);
}
void H5File::attribute(const std::string& name, std::int64_t value) {
  writeAttribute(id_, path_, name, H5T_NATIVE_INT64, &value);
}
void H5File::attribute(const std::string& name, const std::string& value) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.size() + 1);
  if (H5Aexists(id_, name.c_str()) > 0) H5Adelete(id_, name.c_str());
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate2(id_, name.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, type.id, value.c_str()) < 0)
    fail(path_, "cannot write attribute " + name);
}
double H5File::attributeDouble(const std::string& name) const {
  return readAttribute<double>(id_, path_, name, H5T_NATIVE_DOUBLE);
}
std::int64_t H5File::attributeInt64(const std::string& name) const {
  return readAttribute<std::int64_t>(id_, path_, name, H5T_NATIVE_INT64);
}
std::string H5File::attributeString(const std::string& name) const {
  if (H5Aexists(id_, name.c_str()) <= 0) fail(path_, "no attribute " + name);
  Handle a{H5Aopen(id_, name.c_str(), H5P_DEFAULT), H5Aclose};
  Handle type{H5Aget_type(a.id), H5Tclose};
  const std::size_t n = H5Tget_size(type.id);
  std::string s(n, '\0');
  if (H5Aread(a.id, type.id, s.data()) < 0) fail(path_, "cannot read attribute " + name);
  s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
  return s;
}

}  // namespace ejecta::io
