/// \file
/// Non-owning, trivially copyable views into backend memory. Kernels capture them by value.
#pragma once

#include <type_traits>

#include "backends/macros.hpp"
#include "backends/types.hpp"

namespace ejecta {

/// A 1-D window onto contiguous memory. Multi-component fields (vectors, tensors) are stored
/// entity-major with the component fastest: component c of entity i is at (i * ncomp + c).
template <class T>
struct View {
  T* data_ = nullptr;
  Index size_ = 0;

  EJ_INLINE T& operator[](Index i) const { return data_[i]; }
  EJ_INLINE T& operator()(Index i) const { return data_[i]; }
  EJ_INLINE Index size() const { return size_; }
  EJ_INLINE T* data() const { return data_; }
  EJ_INLINE bool empty() const { return size_ == 0; }

  /// Read-only view of the same memory.
  EJ_INLINE View<const T> asConst() const { return View<const T>{data_, size_}; }
};

static_assert(std::is_trivially_copyable_v<View<double>>);

}  // namespace ejecta
