/// \file
/// A small RAII layer over the HDF5 C API: create / open a file, write and read contiguous
/// datasets (groups made on the way), scalar attributes. Errors throw std::runtime_error with
/// the file and dataset named; the library's own error printing is silenced.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ejecta::io {

class H5File {
 public:
  /// Truncates or creates.
  static H5File create(const std::string& path);
  /// Read-only.
  static H5File open(const std::string& path);
  H5File(H5File&& o) noexcept : id_(o.id_), path_(std::move(o.path_)) { o.id_ = -1; }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  ~H5File();
  /// Flushes and closes (also done by the destructor, which cannot report errors).
  void close();

  /// Dataset `name` ("/a/b/c"; groups created as needed) of shape dims from data. as_float32
  /// stores doubles as 32-bit floats.
  void write(const std::string& name, const double* data, const std::vector<std::uint64_t>& dims,
             bool as_float32 = false);
  void write(const std::string& name, const std::int64_t* data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& name, const std::int32_t* data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& name, const std::uint8_t* data,
             const std::vector<std::uint64_t>& dims);

  bool exists(const std::string& name) const;
  /// Shape of a dataset.
  std::vector<std::uint64_t> dims(const std::string& name) const;
  /// Reads a whole dataset, converting to the requested type; throws on a missing dataset or
  /// when the element count is not `count` (count < 0: any).
  std::vector<double> readDouble(const std::string& name, std::int64_t count = -1) const;
  std::vector<std::int64_t> readInt64(const std::string& name, std::int64_t count = -1) const;
  std::vector<std::int32_t> readInt32(const std::string& name, std::int64_t count = -1) const;
  std::vector<std::uint8_t> readUInt8(const std::string& name, std::int64_t count = -1) const;

  void attribute(const std::string& name, double value);
  void attribute(const std::string& name, std::int64_t value);
  void attribute(const std::string& name, const std::string& value);
  double attributeDouble(const std::string& name) const;
  std::int64_t attributeInt64(const std::string& name) const;
  std::string attributeString(const std::string& name) const;

  const std::string& path() const { return path_; }

 private:
  H5File(std::int64_t id, std::string path) : id_(id), path_(std::move(path)) {}
  std::int64_t id_ = -1;
  std::string path_;
};

}  // namespace ejecta::io
