/// \file
/// Deck -> Scene: reads every section, checks references and physical sanity, generates meshes.
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// Builds a validated scene. Throws io::DeckError ("file:line:col: error: ...") on bad input.
Scene buildScene(io::Deck& deck);

/// Natural coordinates xi of point p in the trilinear hexahedron with nodes X (Newton from the
/// centre); false when the solve does not converge (p far outside, or a degenerate element).
bool hex8NaturalCoordinates(const Real X[8][3], const Real p[3], Real xi[3]);

/// The first element of the mesh (in its order; only part `only` unless it is -1) whose
/// undeformed volume holds p, faces and edges included, with p's natural coordinates in it;
/// -1 when none does.
Index locatePoint(const Mesh& m, const Real p[3], Index only, Real xi[3]);

/// FNV-1a 64-bit hash; chain calls by passing the previous hash as the seed.
std::uint64_t fnv1a(const void* data, std::size_t bytes,
                    std::uint64_t seed = 1469598103934665603ull);
/// 16 hex digits (deck hash, state hash).
std::string hex64(std::uint64_t h);

}  // namespace ejecta::scene
