/// \file
/// Deck -> Scene: reads every section, checks references and physical sanity, generates meshes.
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// Builds a validated scene. Throws io::DeckError ("file:line:col: error: ...") on bad input.
Scene buildScene(io::Deck& deck);

/// FNV-1a 64-bit hash, hex-encoded (deck hash, state hash).
std::string fnv1aHex(const void* data, std::size_t bytes,
                     std::uint64_t seed = 1469598103934665603ull);

}  // namespace ejecta::scene
