/// \file
/// Each element's role in the hybrid method (DESIGN.md 5.4), from its part's conversion
/// settings and the mesh's zone tags: what the conversion, the bonded particles, plain-soil
/// contact surfaces and the cost estimate read.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// What an element does in the hybrid method: stays a plain element (Fem), converts into new
/// particles (Uncoupled), carries bonded particles and releases them when it converts
/// (Adaptable), or carries bonded particles and never converts (Transition).
enum class ElementRole : std::uint8_t { Fem, Uncoupled, Adaptable, Transition };

/// Every element's role from its part's conversion settings and the mesh's zone tags: a part
/// without `conversion` is plain FEM; with the rule Mesh, a part the generator tagged takes its
/// tags (adaptable, transition; its plain elements stay FEM: the far soil), and a part with no
/// tagged element (the charge of a tagged bed) converts uncoupled.
inline std::vector<ElementRole> elementRoles(const Scene& s) {
  const Index n = s.mesh.elementCount();
  std::vector<char> tagged(s.parts.size(), 0);
  if (!s.mesh.tagged_parts.empty())
    for (std::size_t p = 0; p < tagged.size() && p < s.mesh.tagged_parts.size(); ++p)
      tagged[p] = static_cast<char>(s.mesh.tagged_parts[p]);
  else if (!s.mesh.zone.empty())
    for (Index e = 0; e < n; ++e)
      if (s.mesh.zone[static_cast<std::size_t>(e)] != kZonePlain)
        tagged[static_cast<std::size_t>(s.mesh.part[e])] = 1;
  std::vector<ElementRole> roles(static_cast<std::size_t>(n), ElementRole::Fem);
  for (Index e = 0; e < n; ++e) {
    const std::size_t p = static_cast<std::size_t>(s.mesh.part[e]);
    const ConversionSettings& c = s.parts[p].conversion;
    ElementRole& r = roles[static_cast<std::size_t>(e)];
    if (!c.on) continue;
    switch (c.zone) {
      case ZoneRule::Uncoupled:
        r = ElementRole::Uncoupled;
        continue;
      case ZoneRule::Adaptable:
        r = ElementRole::Adaptable;
        continue;
      case ZoneRule::Transition:
        r = ElementRole::Transition;
        continue;
      case ZoneRule::Mesh:
        break;
    }
    if (!tagged[p]) {
      r = ElementRole::Uncoupled;
      continue;
    }
    const std::uint8_t z = s.mesh.zone[static_cast<std::size_t>(e)];
    r = z == kZoneAdaptable    ? ElementRole::Adaptable
        : z == kZoneTransition ? ElementRole::Transition
                               : ElementRole::Fem;
  }
  return roles;
}

/// Per element, 1 where it is a plain element (ElementRole::Fem: no bonded particles, never
/// converts): the body of a ContactFaces::Plain surface.
inline std::vector<std::uint8_t> plainElements(const Scene& s) {
  const std::vector<ElementRole> roles = elementRoles(s);
  std::vector<std::uint8_t> plain(roles.size());
  for (std::size_t e = 0; e < roles.size(); ++e) plain[e] = roles[e] == ElementRole::Fem ? 1 : 0;
  return plain;
}

/// Some element carries bonded particles.
inline bool hasBondedZones(const Scene& s) {
  for (ElementRole r : elementRoles(s))
    if (r == ElementRole::Adaptable || r == ElementRole::Transition) return true;
  return false;
}

}  // namespace ejecta::scene
