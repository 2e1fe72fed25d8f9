/// \file
/// Deck helpers shared by the scene readers: references by name with "did you mean" errors,
/// unique names, axis names.
#pragma once

#include <string>
#include <vector>

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// Index of the item called `name`, or -1 with the closest other name in *near.
template <class T>
Index indexOfName(const std::vector<T>& items, const std::string& name, std::string* near) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<Index>(i);
    names.push_back(items[i].name);
  }
  *near = io::closestMatch(name, names);
  return -1;
}

/// Name -> index lookup with "did you mean" errors.
template <class T>
Index findByName(io::DeckTable& t, const std::string& key, const std::vector<T>& items,
                 const char* what) {
  const std::string name = t.string(key);
  std::string near;
  const Index i = indexOfName(items, name, &near);
  if (i < 0)
    t.error(key, "refers to undefined " + std::string(what) + " '" + name + "'" +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  return i;
}

template <class T>
void checkUniqueName(io::DeckTable& t, const std::vector<T>& items, const std::string& name) {
  for (const auto& it : items)
    if (it.name == name) t.error("name", "'" + name + "' is defined twice");
}

inline int parseAxis(io::DeckTable& t, const std::string& key) {
  const std::string a = t.choice(key, {"x", "y", "z"});
  return a == "x" ? 0 : (a == "y" ? 1 : 2);
}

/// Indices of the names in t[key] (an array of strings), each resolved like findByName.
template <class T>
std::vector<Index> namesToIndices(io::DeckTable& t, const std::string& key,
                                  const std::vector<T>& items, const char* what) {
  std::vector<Index> out;
  if (!t.has(key)) return out;
  for (const std::string& name : t.stringArray(key)) {
    std::string near;
    const Index i = indexOfName(items, name, &near);
    if (i < 0)
      t.error(key, std::string("names unknown ") + what + " '" + name + "'" +
                       (near.empty() ? "" : "; did you mean '" + near + "'?"));
    out.push_back(i);
  }
  return out;
}

}  // namespace ejecta::scene
