/// \file
/// Host halves of the material models: parse a [[material]] table with units, validate,
/// derive constants, and build the device POD model.
#pragma once

#include <string>
#include <variant>

#include "core/io/deck.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/j2_plastic.hpp"
#include "kernels/materials/johnson_cook.hpp"

namespace ejecta::scene {

/// Density, Young's modulus and Poisson ratio, shared by the solid models.
struct ElasticConstants {
  Real density = 0, E = 0, nu = 0;
  Real bulkModulus() const { return E / (3.0 * (1.0 - 2.0 * nu)); }
  Real shearModulus() const { return E / (2.0 * (1.0 + nu)); }
  static ElasticConstants parse(io::DeckTable& t);
};

struct ElasticParams {
  ElasticConstants elastic;
  static ElasticParams parse(io::DeckTable& t);
  materials::ElasticModel device() const;
};

struct J2PlasticParams {
  ElasticConstants elastic;
  materials::HardeningCurve curve{};
  Real cs_C = 0, cs_p = 1;
  static J2PlasticParams parse(io::DeckTable& t);
  materials::J2PlasticModel device() const;
};

struct JohnsonCookParams {
  ElasticConstants elastic;
  Real A = 0, B = 0, n = 1, C = 0, m = 1;
  Real T_melt = 0, T_room = 293.0, rate0 = 1.0, specific_heat = 0, chi = 0.9;
  static JohnsonCookParams parse(io::DeckTable& t);
  materials::JohnsonCookModel device() const;
};

/// A rigid part fixed in space: its nodes are constrained, its elements never updated.
struct RigidFixedParams {
  Real density = 0;
  static RigidFixedParams parse(io::DeckTable& t);
};

using MaterialModel =
    std::variant<ElasticParams, J2PlasticParams, JohnsonCookParams, RigidFixedParams>;

struct Material {
  std::string name;
  MaterialModel model;
  Real density() const;
  /// Longitudinal sound speed at the reference density (m/s); 0 for rigid.
  Real referenceSoundSpeed() const;
  int historyStride() const;
  bool isRigid() const { return std::holds_alternative<RigidFixedParams>(model); }
  const char* modelName() const;
};

/// Parses one [[material]] table (dispatching on its "model" key).
Material parseMaterial(io::DeckTable& t);

}  // namespace ejecta::scene
