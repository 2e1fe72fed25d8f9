/// \file
/// Three-spring soil builder: from dry density and moisture content, the compaction tables and
/// the pressure-dependent strength of a SoilParams. The derivation, with its assumptions, is in
/// docs/theory/soil.md.
#pragma once

#include <vector>

#include "core/io/deck.hpp"
#include "core/scene/material_params.hpp"

namespace ejecta::scene {

struct ThreeSpringInput {
  double dry_density = 0;          ///< kg/m^3
  double moisture = 0;             ///< water mass / grain mass
  double grain_density = 2650;     ///< kg/m^3 (quartz, specific gravity 2.65)
  bool saturated = false;          ///< fill every void with water (moisture is then derived)
  double friction_slope = 1.4;     ///< d sigma_y / d p below the plateau
  double cohesion = 0;             ///< sigma_y at p = 0 (Pa)
  double plateau_dry = 50e6;       ///< strength plateau of the dry soil (Pa)
  double plateau_saturated = 1e6;  ///< strength plateau of the saturated soil (Pa)
  double poisson_ratio = 0.3;
  double tensile_strength = 0;
};

/// The derived soil: phase fractions per unit initial volume, and the tables.
struct ThreeSpringSoil {
  double porosity = 0, water_fraction = 0, air_fraction = 0, grain_fraction = 0;
  double saturation = 0, moisture = 0, bulk_density = 0;
  double closure_strain = 0;     ///< ln(V/V0) at which the air voids are closed
  double mixture_modulus = 0;    ///< series (Reuss) modulus of the water and grains at p = 0
  double plateau = 0;            ///< strength plateau (Pa)
  std::vector<double> strain;    ///< ln(V/V0): 0, then decreasing
  std::vector<double> pressure;  ///< loading curve (Pa)
  std::vector<double> bulk;      ///< unloading bulk modulus (Pa)
  std::vector<double> yield_pressure, yield_stress;
};

/// The reference skeleton curve: Sjoebo sand (Laine & Sandvik 2001), pressure vs the fraction of
/// its compactable voids closed. xi[0] = 0, xi.back() = 1.
struct SkeletonCurve {
  std::vector<double> xi, pressure;
};
const SkeletonCurve& sjoboSkeleton();

/// Water (Us-up Hugoniot, used as its compression curve) and grains (the fully compacted Sjoebo
/// line) under pressure p: volume per unit unloaded volume, and the tangent bulk modulus.
double waterVolume(double p);
double waterModulus(double p);
double grainVolume(double p, double grain_density);
double grainModulus(double p, double grain_density);

/// Throws std::invalid_argument on inputs that describe no soil (moisture beyond saturation, ...).
ThreeSpringSoil buildThreeSpringSoil(const ThreeSpringInput& in);

/// Parses a model = "three_spring_soil" table and builds its SoilParams.
SoilParams parseThreeSpringSoil(io::DeckTable& t);

}  // namespace ejecta::scene
