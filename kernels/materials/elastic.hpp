/// \file
/// Isotropic hypo-elastic material (Jaumann rate), device half.
#pragma once

#include "kernels/materials/strain_increment.hpp"

namespace ejecta::materials {

struct ElasticModel {
  static constexpr int kHistory = 0;
  Real K;  ///< bulk modulus (Pa)
  Real G;  ///< shear modulus (Pa)

  /// Updates the stress; returns the sound speed (m/s).
  EJ_FORCEINLINE Real update(const StrainIncrement& inc, MaterialPoint& mp) const {
    mp.sigma = elasticTrialStress(mp.sigma, inc, K, G);
    return elasticSoundSpeed(K, G, inc.rho);
  }
};

}  // namespace ejecta::materials
