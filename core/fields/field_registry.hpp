/// \file
/// One field registry per state class: every per-entity array is listed once, in
/// `forEachField(f)` as f(name, array, components per entity), and the generic operations here
/// (resize with amortised growth, permute, restart archive, memory bytes; later halo pack and
/// unpack) walk that list, so a new field cannot be forgotten by one of them.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "backends/array.hpp"
#include "backends/execution.hpp"

namespace ejecta::fields {

/// Base of a state class (CRTP): the registry visitor and memory bytes from the class's one
/// static field list `fieldList(self, f)` (made visible by befriending FieldSet).
template <class Derived>
class FieldSet {
 public:
  /// f(name, array, components per entity; 0 = not allocated) for every per-entity array.
  template <class F>
  void forEachField(F&& f) {
    Derived::fieldList(static_cast<Derived&>(*this), f);
  }
  template <class F>
  void forEachField(F&& f) const {
    Derived::fieldList(static_cast<const Derived&>(*this), f);
  }
  /// Bytes held (capacity, not size).
  std::size_t bytes() const;
};

/// Capacity for `needed` entities when `capacity` is too small: at least 1.5x the old one, so
/// repeated births reallocate O(log n) times.
inline Index grownCapacity(Index capacity, Index needed) {
  if (needed <= capacity) return capacity;
  return std::max(needed, capacity + capacity / 2);
}

/// Every array sized for n entities (contents of the first min(old, n) kept, new ones zero);
/// capacity grows geometrically when `amortised`.
template <class S>
void resizeFields(S& s, Index n, bool amortised) {
  s.forEachField([&](const char*, auto& arr, int stride) {
    if (stride == 0) return;
    if (amortised) arr.reserve(stride * grownCapacity(arr.capacity() / stride, n));
    arr.resize(stride * n);
  });
}

/// New entity k is old entity order[k], in every array.
template <class S>
void permuteFields(S& s, const std::vector<Index>& order) {
  const Index n = static_cast<Index>(order.size());
  s.forEachField([&](const char*, auto& arr, int stride) {
    if (stride == 0 || arr.size() == 0) return;
    using T = typename std::decay_t<decltype(arr)>::value_type;
    auto a = hostEdit(arr);
    const std::vector<T> copy(a.begin(), a.end());
    for (Index k = 0; k < n; ++k)
      for (int c = 0; c < stride; ++c) a[stride * k + c] = copy[stride * order[k] + c];
  });
}

/// Entity dst takes every field of entity src but its identity (global_id): births that start
/// as copies.
template <class S>
void copyEntity(S& s, Index dst, Index src) {
  s.forEachField([&](const char* name, auto& arr, int stride) {
    if (std::string_view(name) == "global_id" || stride == 0) return;
    auto a = hostEdit(arr);
    for (int c = 0; c < stride; ++c) a[stride * dst + c] = a[stride * src + c];
  });
}

/// Restart archive of every array under prefix/ (see core/io/checkpoint.hpp).
template <class S, class Ar>
void archiveFields(S& s, Ar& ar, const std::string& prefix) {
  s.forEachField([&](const char* name, auto& arr, int) { ar(prefix + name, arr); });
}

template <class Derived>
std::size_t FieldSet<Derived>::bytes() const {
  std::size_t b = 0;
  forEachField([&](const char*, const auto& arr, int) { b += arr.bytes(); });
  return b;
}

/// Stable order that makes runs of equal part contiguous (groups), by part then old index.
inline std::vector<Index> orderByPart(const Array<Index>& part_array, Index n) {
  const auto part = hostRead(part_array);
  std::vector<Index> order(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return part[a] < part[b]; });
  return order;
}

/// Groups as the runs of equal part in `part` (entities sorted by part); a group also starts at
/// `split` (the first ghost: owned and ghost entities never share a group).
template <class Group>
std::vector<Group> groupsByPart(const Array<Index>& part_array, Index n, Index split = 0) {
  const auto part = hostRead(part_array);
  std::vector<Group> g;
  for (Index e = 0; e < n; ++e) {
    if (e == 0 || part[e] != part[e - 1] || e == split)
      g.push_back(Group{Range{e, e + 1}, part[e]});
    else
      g.back().range.end = e + 1;
  }
  return g;
}

}  // namespace ejecta::fields
