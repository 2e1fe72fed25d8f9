/// \file
/// Reads the contact tables ([[contact]], [[tied]], [[load]], [[target]], [[cor_probe]]) into
/// a Scene (after parts, meshes, particles and node sets).
#pragma once

#include "core/io/deck.hpp"
#include "core/scene/scene.hpp"

namespace ejecta::scene {

void readContacts(io::DeckTable& root, Scene& s);

}  // namespace ejecta::scene
