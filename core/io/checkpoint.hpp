/// \file
/// Restart archives: one visitor interface, two directions. State owners describe themselves
/// once in `template <class Ar> void archive(Ar& ar)` by calling ar(name, array), ar.scalar(name,
/// value) and ar.vector(name, std::vector); CheckpointWriter stores each as an HDF5 dataset,
/// CheckpointReader reads it back, sizing each array from the file.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "backends/array.hpp"
#include "core/io/h5.hpp"

namespace ejecta::io {

class CheckpointWriter {
 public:
  static constexpr bool kReads = false;
  explicit CheckpointWriter(H5File& h) : h_(h) {}
  template <class T, class S>
  void operator()(const std::string& name, const Array<T, S>& a) {
    h_.write("/" + name, hostRead(a).data(), {static_cast<std::uint64_t>(a.size())});
  }
  void vector(const std::string& name, const std::vector<Real>& v) {
    h_.write("/" + name, v.data(), {static_cast<std::uint64_t>(v.size())});
  }
  void scalar(const std::string& name, const Real& v) { h_.attribute(name, v); }
  void scalar(const std::string& name, const std::int64_t& v) { h_.attribute(name, v); }
  void scalar(const std::string& name, const Index& v) {
    h_.attribute(name, static_cast<std::int64_t>(v));
  }
  void scalar(const std::string& name, const bool& v) {
    h_.attribute(name, static_cast<std::int64_t>(v ? 1 : 0));
  }

 private:
  H5File& h_;
};

class CheckpointReader {
 public:
  static constexpr bool kReads = true;
  explicit CheckpointReader(const H5File& h) : h_(h) {}
  /// Reads the array, sized from the file (the state takes the file's entity counts: births
  /// change them after set-up).
  template <class T, class S>
  void operator()(const std::string& name, Array<T, S>& a) {
    const auto v = read<T>("/" + name, -1);
    a.resize(static_cast<Index>(v.size()));
    std::copy(v.begin(), v.end(), hostEdit(a).begin());
  }
  void vector(const std::string& name, std::vector<Real>& v) {
    const auto r = h_.readDouble("/" + name, static_cast<std::int64_t>(v.size()));
    std::copy(r.begin(), r.end(), v.begin());
  }
  void scalar(const std::string& name, Real& v) { v = h_.attributeDouble(name); }
  void scalar(const std::string& name, std::int64_t& v) { v = h_.attributeInt64(name); }
  void scalar(const std::string& name, Index& v) {
    v = static_cast<Index>(h_.attributeInt64(name));
  }
  void scalar(const std::string& name, bool& v) { v = h_.attributeInt64(name) != 0; }

 private:
  template <class T>
  std::vector<T> read(const std::string& name, Index n) const {
    if constexpr (std::is_same_v<T, Real>)
      return h_.readDouble(name, n);
    else if constexpr (std::is_same_v<T, std::int64_t>)
      return h_.readInt64(name, n);
    else if constexpr (std::is_same_v<T, std::int32_t>)
      return h_.readInt32(name, n);
    else
      return h_.readUInt8(name, n);
  }
  const H5File& h_;
};

}  // namespace ejecta::io
