/// \file
/// Reads [[phase]] tables into Scene::phases (after everything else, so each phase's systems
/// can be checked against what the scene has).
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

void readPhases(io::DeckTable& root, Scene& s);

}  // namespace ejecta::scene
