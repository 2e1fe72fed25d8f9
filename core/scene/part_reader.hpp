/// \file
/// Reads [[part]] tables into Scene::parts: material, hourglass control, and the optional sph,
/// conversion (FEM -> SPH, with its zone rule, h rule and triggers) and erosion tables.
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

/// After the materials (a part names one).
void readParts(io::DeckTable& root, Scene& s);

}  // namespace ejecta::scene
