/// \file
/// The device model of a material: the variant of POD models is derived from the list of host
/// parameter types (scene::MaterialModel), alternative for alternative, so the list is written
/// once. A parameter type without device() (rigid) maps to std::monostate: never updated.
#pragma once

#include <utility>
#include <variant>

#include "core/scene/scene.hpp"

namespace ejecta::scene {

namespace detail {
template <class P>
struct DeviceOf {
  using type = std::monostate;
};
template <class P>
requires requires(const P& p) {
  p.device();
}
struct DeviceOf<P> {
  using type = decltype(std::declval<const P&>().device());
};
template <class V>
struct DeviceVariant;
template <class... Ps>
struct DeviceVariant<std::variant<Ps...>> {
  using type = std::variant<typename DeviceOf<Ps>::type...>;
};
}  // namespace detail

/// Alternative I holds the device model of MaterialModel's alternative I.
using DeviceModel = typename detail::DeviceVariant<MaterialModel>::type;

template <std::size_t I = 0>
DeviceModel deviceModel(const MaterialModel& m) {
  if constexpr (I + 1 < std::variant_size_v<MaterialModel>)
    if (m.index() != I) return deviceModel<I + 1>(m);
  const auto& p = std::get<I>(m);
  if constexpr (requires { p.device(); })
    return DeviceModel(std::in_place_index<I>, p.device());
  else
    return DeviceModel(std::in_place_index<I>);
}

inline DeviceModel deviceModel(const Material& m) {
  return deviceModel<0>(m.model);
}

}  // namespace ejecta::scene
