/// \file
/// Three-spring soil builder (docs/theory/soil.md).
#include "core/scene/three_spring_soil.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ejecta::scene {

namespace {

// Sjoebo sand, Laine & Sandvik (2001), as tabulated in ../shared/VALIDATION.md section 2 [seen]:
// plastic compaction curve (density, pressure) at initial density 1674 kg/m^3, grain density
// (TMD) 2641 kg/m^3, fully compacted line p = c_s^2 (rho - rho_TMD) with c_s = 4636 m/s.
constexpr double kSjoboRho0 = 1674.0;
constexpr double kSjoboTmd = 2641.0;
constexpr double kGrainWaveSpeed = 4636.0;
constexpr double kSjoboRho[] = {1674.0, 1739.5, 1873.8, 1997.0, 2143.8,
                                2250.0, 2380.0, 2485.0, 2585.0, 2671.3};
constexpr double kSjoboP[] = {0.0,     4.577e6, 14.98e6, 29.15e6, 59.18e6,
                              98.10e6, 179.4e6, 289.4e6, 450.2e6, 650.7e6};

// Water: LS-DYNA Grueneisen card for water (VALIDATION.md section 4) [seen].
constexpr double kWaterRho = 1000.0;
constexpr double kWaterC = 1500.0;
constexpr double kWaterS = 1.75;

/// Sub-intervals per skeleton segment (the skeleton pressure is linear in xi between the
/// reference points; the sub-points resolve the curvature the matrix adds).
constexpr int kSubdivisions = 4;
/// Points past void closure, at p_close * 2^j.
constexpr int kClosedPoints = 3;

}  // namespace

const SkeletonCurve& sjoboSkeleton() {
  static const SkeletonCurve curve = [] {
    SkeletonCurve c;
    const double a0 = 1.0 - kSjoboRho0 / kSjoboTmd;
    for (std::size_t k = 0; k < std::size(kSjoboRho); ++k) {
      const double p = kSjoboP[k];
      const double rho_matrix = kSjoboTmd + p / (kGrainWaveSpeed * kGrainWaveSpeed);
      const double air = kSjoboRho0 / kSjoboRho[k] - kSjoboRho0 / rho_matrix;
      // The last point lies on the fully compacted line to the table's four digits (air = -6e-6
      // of the volume): it is the closure point by construction.
      const double xi = k + 1 == std::size(kSjoboRho) ? 1.0 : 1.0 - air / a0;
      c.xi.push_back(xi);
      c.pressure.push_back(p);
    }
    return c;
  }();
  return curve;
}

double waterVolume(double p) {
  // Us = C + S up gives p = K eta / (1 - S eta)^2 with eta = 1 - V/V0, K = rho C^2; the smaller
  // root of p S^2 eta^2 - (2 p S + K) eta + p = 0, written without cancellation.
  if (p <= 0.0) return 1.0 - p / (kWaterRho * kWaterC * kWaterC);
  const double K = kWaterRho * kWaterC * kWaterC, S = kWaterS;
  const double b = 2.0 * p * S + K;
  const double eta = 2.0 * p / (b + std::sqrt(b * b - 4.0 * p * p * S * S));
  return 1.0 - eta;
}

double waterModulus(double p) {
  const double K = kWaterRho * kWaterC * kWaterC, S = kWaterS;
  const double eta = 1.0 - waterVolume(std::max(p, 0.0));
  // -V dp/dV = (1 - eta) dp/deta.
  return (1.0 - eta) * K * (1.0 + S * eta) / std::pow(1.0 - S * eta, 3);
}

double grainVolume(double p, double grain_density) {
  return grain_density / (grain_density + p / (kGrainWaveSpeed * kGrainWaveSpeed));
}

double grainModulus(double p, double grain_density) {
  return (grain_density + p / (kGrainWaveSpeed * kGrainWaveSpeed)) * kGrainWaveSpeed *
         kGrainWaveSpeed;
}

ThreeSpringSoil buildThreeSpringSoil(const ThreeSpringInput& in) {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!(in.dry_density > 0.0)) fail("dry_density must be positive");
  if (!(in.grain_density > in.dry_density))
    fail("grain_density must exceed dry_density (the soil would have no pores)");
  ThreeSpringSoil s;
  s.porosity = 1.0 - in.dry_density / in.grain_density;
  s.grain_fraction = 1.0 - s.porosity;
  const double w_sat = s.porosity * kWaterRho / in.dry_density;
  s.moisture = in.saturated ? w_sat : in.moisture;
  if (!(s.moisture >= 0.0)) fail("moisture must not be negative");
  if (s.moisture > w_sat * (1.0 + 1e-12)) {
    std::ostringstream os;
    os.precision(4);
    os << "moisture " << s.moisture << " exceeds the saturation moisture " << w_sat
       << " of this dry and grain density";
    fail(os.str());
  }
  s.water_fraction = std::min(s.moisture * in.dry_density / kWaterRho, s.porosity);
  s.air_fraction = s.porosity - s.water_fraction;
  s.saturation = s.water_fraction / s.porosity;
  s.bulk_density = in.dry_density * (1.0 + s.moisture);

  // Matrix (water + grains) in series: every phase carries the same pressure, volumes add.
  auto matrixVolume = [&](double p) {
    return s.water_fraction * waterVolume(p) + s.grain_fraction * grainVolume(p, in.grain_density);
  };
  auto matrixModulus = [&](double p) {
    const double vw = s.water_fraction * waterVolume(p);
    const double vg = s.grain_fraction * grainVolume(p, in.grain_density);
    return (vw + vg) / (vw / waterModulus(p) + vg / grainModulus(p, in.grain_density));
  };
  s.mixture_modulus = matrixModulus(0.0);

  // Loading curve: at skeleton state xi (fraction of the air voids closed) the pressure is the
  // reference skeleton's, and V/V0 = a0 (1 - xi) + matrix volume at that pressure.
  const SkeletonCurve& ref = sjoboSkeleton();
  std::vector<double> xi_pts;
  for (std::size_t k = 0; k + 1 < ref.xi.size(); ++k) {
    for (int j = 0; j < kSubdivisions; ++j) {
      const double f = static_cast<double>(j) / kSubdivisions;
      xi_pts.push_back(ref.xi[k] + f * (ref.xi[k + 1] - ref.xi[k]));
      s.pressure.push_back(ref.pressure[k] + f * (ref.pressure[k + 1] - ref.pressure[k]));
    }
  }
  xi_pts.push_back(1.0);
  s.pressure.push_back(ref.pressure.back());
  for (int j = 1; j <= kClosedPoints; ++j) {
    xi_pts.push_back(1.0);
    s.pressure.push_back(ref.pressure.back() * std::pow(2.0, j));
  }
  for (std::size_t k = 0; k < xi_pts.size(); ++k) {
    const double v = s.air_fraction * (1.0 - xi_pts[k]) + matrixVolume(s.pressure[k]);
    s.strain.push_back(std::log(v));
  }
  s.strain[0] = 0.0;  // matrixVolume(0) + a0 = 1 up to round-off
  s.closure_strain = s.air_fraction > 0.0 ? s.strain[xi_pts.size() - 1 - kClosedPoints] : 0.0;
  for (std::size_t k = 1; k < s.strain.size(); ++k)
    if (!(s.strain[k] < s.strain[k - 1]))
      fail("internal: the built compaction curve is not monotonic");

  // Unloading modulus: the stiffer of the local loading slope and a geometric blend, in xi, of
  // the initial loading slope (intact skeleton) and the matrix modulus (voids closed).
  const std::size_t n = s.strain.size();
  const double k0 = s.pressure[1] / (s.strain[0] - s.strain[1]);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k + 1 < n ? k : k - 1;
    const double slope = (s.pressure[a + 1] - s.pressure[a]) / (s.strain[a] - s.strain[a + 1]);
    const double xi = xi_pts[k];
    const double blend = std::pow(k0, 1.0 - xi) * std::pow(matrixModulus(s.pressure[k]), xi);
    s.bulk.push_back(std::max(slope, blend));
  }

  // Strength: friction line capped by a plateau that falls linearly with saturation from the dry
  // to the saturated value (the saturated skeleton carries little of the pressure).
  s.plateau = in.plateau_dry - (in.plateau_dry - in.plateau_saturated) * s.saturation;
  if (in.cohesion >= s.plateau || in.friction_slope <= 0.0) {
    s.yield_pressure = {0.0, 1.0};
    s.yield_stress = {s.plateau, s.plateau};
  } else {
    s.yield_pressure = {0.0, (s.plateau - in.cohesion) / in.friction_slope};
    s.yield_stress = {in.cohesion, s.plateau};
  }
  return s;
}

SoilParams parseThreeSpringSoil(io::DeckTable& t) {
  namespace d = units::dim;
  ThreeSpringInput in;
  in.dry_density = t.quantity("dry_density", d::Density);
  in.grain_density = t.quantity("grain_density", d::Density, in.grain_density);
  in.saturated = t.boolean("saturated", false);
  if (in.saturated && t.has("moisture"))
    t.error("moisture", "must not be given with saturated = true (it follows from the voids)");
  if (!in.saturated) in.moisture = t.number("moisture");
  in.friction_slope = t.number("friction_slope", in.friction_slope);
  in.cohesion = t.quantity("cohesion", d::Pressure, in.cohesion);
  in.plateau_dry = t.quantity("strength_plateau_dry", d::Pressure, in.plateau_dry);
  in.plateau_saturated =
      t.quantity("strength_plateau_saturated", d::Pressure, in.plateau_saturated);
  in.poisson_ratio = t.number("poisson_ratio", in.poisson_ratio);
  in.tensile_strength = t.quantity("tensile_strength", d::Pressure, 0.0);
  if (!(in.friction_slope >= 0.0)) t.error("friction_slope", "must not be negative");
  if (!(in.cohesion >= 0.0)) t.error("cohesion", "must not be negative");
  if (!(in.plateau_dry >= 0.0)) t.error("strength_plateau_dry", "must not be negative");
  if (!(in.plateau_saturated >= 0.0 && in.plateau_saturated <= in.plateau_dry))
    t.error("strength_plateau_saturated", "must lie in [0, strength_plateau_dry]");
  if (!(in.poisson_ratio >= 0.0 && in.poisson_ratio < 0.5))
    t.error("poisson_ratio", "must lie in [0, 0.5)");
  if (!(in.tensile_strength >= 0.0)) t.error("tensile_strength", "must not be negative");
  if (!(in.dry_density > 0.0)) t.error("dry_density", "must be positive");
  if (!(in.grain_density > in.dry_density))
    t.error("grain_density", "must exceed dry_density (the soil would have no pores)");
  ThreeSpringSoil s;
  try {
    s = buildThreeSpringSoil(in);
  } catch (const std::invalid_argument& e) {
    t.error(in.saturated ? "dry_density" : "moisture",
            std::string("describes no soil: ") + e.what());
  }
  SoilParams p;
  p.density = s.bulk_density;
  std::vector<double> x(s.strain.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = -s.strain[k];
  using E = materials::Table::Extend;
  p.eos.pressure = makeTable(t, "dry_density", x, "dry_density", s.pressure, E::Slope);
  p.eos.bulk = makeTable(t, "dry_density", x, "dry_density", s.bulk, E::Hold);
  p.yield = makeTable(t, "dry_density", s.yield_pressure, "dry_density", s.yield_stress, E::Hold);
  p.nu = in.poisson_ratio;
  p.tensile_strength = in.tensile_strength;
  return p;
}

}  // namespace ejecta::scene
