/// \file
/// Host halves of the material models: parse a [[material]] table with units, validate,
/// derive constants, and build the device POD model.
#pragma once

#include <string>
#include <variant>

#include "core/io/deck.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/high_explosive.hpp"
#include "kernels/materials/j2_plastic.hpp"
#include "kernels/materials/johnson_cook.hpp"
#include "kernels/materials/null_eos.hpp"
#include "kernels/materials/soil.hpp"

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
  /// The deck's limit on hardening points (the device table holds up to Table::kMaxPoints).
  static constexpr int kMaxHardeningPoints = 16;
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

/// Null material with an EOS (water, gases): pressure only. E0 is the initial internal energy
/// per unit initial volume (J/m^3), as in LS-DYNA.
template <class Eos>
struct NullParams {
  Real density = 0;
  Real tensile_strength = 0;  ///< tension cutoff magnitude (Pa); infinity: none
  Real E0 = 0;
  Eos eos{};
  materials::NullModel<Eos> device() const;
  Real referenceSoundSpeed() const;
  Real initialSpecificEnergy() const { return E0 / density; }
};

/// High explosive, programmed burn on JWL (MAT_HIGH_EXPLOSIVE_BURN + EOS_JWL analogue).
struct HighExplosiveParams {
  std::string preset;  ///< "" when every constant was given
  Real density = 0, D = 0, P_cj = 0, E0 = 0;
  materials::JwlEos jwl{};
  int burn = materials::HighExplosiveModel::kProgrammedBeta;
  static HighExplosiveParams parse(io::DeckTable& t);
  materials::HighExplosiveModel device() const;
  Real referenceSoundSpeed() const;
  Real initialSpecificEnergy() const { return E0 / density; }
};

/// Soil: tabulated compaction EOS with pressure-dependent strength. Built from explicit tables
/// (model "soil") or by the three-spring builder (model "three_spring_soil").
struct SoilParams {
  Real density = 0;
  materials::TabulatedCompactionEos eos{};
  materials::Table yield{};
  Real G = 0, nu = -1;  ///< nu < 0: G given
  Real tensile_strength = 0;
  static SoilParams parse(io::DeckTable& t);
  materials::SoilModel device() const;
  Real referenceSoundSpeed() const;
};

using MaterialModel =
    std::variant<ElasticParams, J2PlasticParams, JohnsonCookParams, RigidFixedParams,
                 NullParams<materials::LinearPolynomialEos>, NullParams<materials::GruneisenEos>,
                 HighExplosiveParams, SoilParams>;

struct Material {
  std::string name;
  MaterialModel model;
  Real density() const;
  /// Longitudinal sound speed at the reference density (m/s); 0 for rigid.
  Real referenceSoundSpeed() const;
  /// Shear wave speed at the reference density (m/s): sqrt(G / rho); 0 for fluids, explosives
  /// and rigid parts.
  Real referenceShearSpeed() const;
  int historyStride() const;
  /// Specific internal energy at t = 0 (J/kg): E0 / rho0 for EOS materials, 0 otherwise.
  Real initialSpecificEnergy() const;
  bool isRigid() const { return std::holds_alternative<RigidFixedParams>(model); }
  const char* modelName() const;
};

/// Parses one [[material]] table (dispatching on its "model" key).
Material parseMaterial(io::DeckTable& t);

/// Fills a Table from parallel lists (x strictly increasing, at least 2 and at most
/// Table::kMaxPoints points); errors name the table's keys.
materials::Table makeTable(io::DeckTable& t, const std::string& x_key, const std::vector<double>& x,
                           const std::string& y_key, const std::vector<double>& y,
                           materials::Table::Extend extend);

}  // namespace ejecta::scene
