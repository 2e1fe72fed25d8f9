/// \file
/// Owning, labelled arrays in a backend's memory space (host memory for Serial and OpenMP).
#pragma once

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <utility>

#include "backends/types.hpp"
#include "backends/view.hpp"

namespace ejecta {

/// Owning array of trivially copyable T, 64-byte aligned, with a label for diagnostics and
/// memory reports. Resizing never happens inside a kernel: the host sizes arrays at set-up and
/// when the population changes (births, restart), with reserve() for amortised growth.
template <class T>
class Array {
  static_assert(std::is_trivially_copyable_v<T>, "Array holds trivially copyable types only");

 public:
  Array() = default;
  explicit Array(std::string label, Index n = 0, T value = T{}) : label_(std::move(label)) {
    resize(n, value);
  }
  Array(const Array&) = delete;
  Array& operator=(const Array&) = delete;
  Array(Array&& o) noexcept { swap(o); }
  Array& operator=(Array&& o) noexcept {
    Array tmp(std::move(o));
    swap(tmp);
    return *this;
  }
  ~Array() { std::free(data_); }

  /// Resize, keeping the first min(old, new) entries and filling new ones with value.
  void resize(Index n, T value = T{}) {
    reserve(n);
    for (Index i = size_; i < n; ++i) data_[i] = value;
    size_ = n;
  }
  /// Room for n entries without reallocation; keeps the contents.
  void reserve(Index n) {
    if (n <= capacity_) return;
    const std::size_t bytes = ((static_cast<std::size_t>(n) * sizeof(T) + 63) / 64) * 64;
    T* fresh = static_cast<T*>(std::aligned_alloc(64, bytes));
    if (!fresh) throw std::bad_alloc();
    if (size_ > 0) std::memcpy(fresh, data_, static_cast<std::size_t>(size_) * sizeof(T));
    std::free(data_);
    data_ = fresh;
    capacity_ = n;
  }
  Index capacity() const { return capacity_; }
  void fill(T value) { std::fill(data_, data_ + size_, value); }
  void clear() { size_ = 0; }

  Index size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const std::string& label() const { return label_; }
  void setLabel(std::string l) { label_ = std::move(l); }
  std::size_t bytes() const { return static_cast<std::size_t>(capacity_) * sizeof(T); }

  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](Index i) { return data_[i]; }
  const T& operator[](Index i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

  View<T> view() { return View<T>{data_, size_}; }
  View<const T> view() const { return View<const T>{data_, size_}; }
  View<const T> cview() const { return View<const T>{data_, size_}; }

 private:
  void swap(Array& o) noexcept {
    std::swap(label_, o.label_);
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
  }

  std::string label_;
  T* data_ = nullptr;
  Index size_ = 0;
  Index capacity_ = 0;
};

/// Copy between arrays of equal size (host backends share one memory space).
template <class T>
void deep_copy(Array<T>& dst, const Array<T>& src) {
  dst.resize(src.size());
  if (src.size() > 0) std::memcpy(dst.data(), src.data(), src.size() * sizeof(T));
}

}  // namespace ejecta
