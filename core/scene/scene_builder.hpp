/// \file
/// Deck -> Scene: reads every section, checks references and physical sanity, generates meshes.
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// Builds a validated scene. Throws io::DeckError ("file:line:col: error: ...") on bad input.
Scene buildScene(io::Deck& deck);

/// FNV-1a 64-bit hash; chain calls by passing the previous hash as the seed.
std::uint64_t fnv1a(const void* data, std::size_t bytes,
                    std::uint64_t seed = 1469598103934665603ull);
/// 16 hex digits (deck hash, state hash).
std::string hex64(std::uint64_t h);

}  // namespace ejecta::scene
