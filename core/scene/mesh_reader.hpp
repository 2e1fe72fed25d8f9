/// \file
/// Readers of the geometry tables: [[mesh]] (elements) and [[particles]] (SPH blocks).
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// [[mesh]] tables, appended to s.mesh (parts must be read).
void readMeshes(io::DeckTable& root, Scene& s);
/// [[particles]] tables, appended to s.particles.
void readParticles(io::DeckTable& root, Scene& s);
/// Memory the generators may plan for, in bytes (0, the default: the machine's physical
/// memory). The fuzz target sets a small budget so that no input allocates gigabytes.
void setMemoryBudget(double bytes);

}  // namespace ejecta::scene
