/// \file
/// Parsing and validation of the material models' parameters.
#include "core/scene/material_params.hpp"

#include <cmath>

namespace ejecta::scene {

namespace d = units::dim;

namespace {
void requirePositive(io::DeckTable& t, const std::string& key, double v) {
  if (!(v > 0.0)) t.error(key, "must be positive, got " + std::to_string(v));
}
void requireNonNegative(io::DeckTable& t, const std::string& key, double v) {
  if (!(v >= 0.0)) t.error(key, "must not be negative, got " + std::to_string(v));
}
}  // namespace

ElasticConstants ElasticConstants::parse(io::DeckTable& t) {
  ElasticConstants c;
  c.density = t.quantity("density", d::Density);
  requirePositive(t, "density", c.density);
  c.E = t.quantity("youngs_modulus", d::Pressure);
  requirePositive(t, "youngs_modulus", c.E);
  c.nu = t.number("poisson_ratio");
  if (!(c.nu > -1.0 && c.nu < 0.5))
    t.error("poisson_ratio",
            "must lie in (-1, 0.5) for a stable isotropic solid, got " + std::to_string(c.nu));
  return c;
}

ElasticParams ElasticParams::parse(io::DeckTable& t) {
  return {ElasticConstants::parse(t)};
}

materials::ElasticModel ElasticParams::device() const {
  return {elastic.bulkModulus(), elastic.shearModulus()};
}

J2PlasticParams J2PlasticParams::parse(io::DeckTable& t) {
  J2PlasticParams p;
  p.elastic = ElasticConstants::parse(t);
  auto& c = p.curve;
  if (auto h = t.optTable("hardening")) {
    // Piecewise-linear curve: yield stress vs equivalent plastic strain, starting at 0.
    const auto eps = h->quantityList("plastic_strain", d::None);
    const auto sig = h->quantityList("stress", d::Pressure);
    if (eps.size() != sig.size()) h->error("stress", "must have as many entries as plastic_strain");
    if (eps.size() < 2 ||
        eps.size() > static_cast<std::size_t>(materials::HardeningCurve::kMaxPoints))
      h->error("plastic_strain", "must have between 2 and " +
                                     std::to_string(materials::HardeningCurve::kMaxPoints) +
                                     " points");
    if (eps[0] != 0.0) h->error("plastic_strain", "must start at 0");
    for (std::size_t k = 0; k < eps.size(); ++k) {
      if (k > 0 && !(eps[k] > eps[k - 1])) h->error("plastic_strain", "must increase strictly");
      if (k > 0 && sig[k] < sig[k - 1])
        h->error("stress", "must not decrease (softening is not supported)");
      if (!(sig[k] > 0.0)) h->error("stress", "must be positive");
      c.eps[k] = eps[k];
      c.sig[k] = sig[k];
    }
    c.n = static_cast<int>(eps.size());
    h->finish();
  } else {
    const double sy = t.quantity("yield_stress", d::Pressure);
    requirePositive(t, "yield_stress", sy);
    const double Et = t.quantity("tangent_modulus", d::Pressure, 0.0);
    requireNonNegative(t, "tangent_modulus", Et);
    if (!(Et < p.elastic.E)) t.error("tangent_modulus", "must be below youngs_modulus");
    // Linear hardening as a two-point curve with plastic slope H = E Et / (E - Et).
    const double H = p.elastic.E * Et / (p.elastic.E - Et);
    c.n = 2;
    c.eps[0] = 0.0;
    c.sig[0] = sy;
    c.eps[1] = 1.0;
    c.sig[1] = sy + H;
  }
  p.cs_C = t.quantity("cowper_symonds_C", d::Rate, 0.0);
  requireNonNegative(t, "cowper_symonds_C", p.cs_C);
  p.cs_p = t.number("cowper_symonds_p", 1.0);
  requirePositive(t, "cowper_symonds_p", p.cs_p);
  return p;
}

materials::J2PlasticModel J2PlasticParams::device() const {
  return {elastic.bulkModulus(), elastic.shearModulus(), curve, cs_C, cs_p};
}

JohnsonCookParams JohnsonCookParams::parse(io::DeckTable& t) {
  JohnsonCookParams p;
  p.elastic = ElasticConstants::parse(t);
  p.A = t.quantity("A", d::Pressure);
  requirePositive(t, "A", p.A);
  p.B = t.quantity("B", d::Pressure);
  requireNonNegative(t, "B", p.B);
  p.n = t.number("n");
  requirePositive(t, "n", p.n);
  p.C = t.number("C", 0.0);
  requireNonNegative(t, "C", p.C);
  p.m = t.number("m");
  requirePositive(t, "m", p.m);
  p.T_melt = t.quantity("melt_temperature", d::Temperature);
  p.T_room = t.quantity("room_temperature", d::Temperature, 293.0);
  requirePositive(t, "room_temperature", p.T_room);
  if (!(p.T_melt > p.T_room)) t.error("melt_temperature", "must exceed room_temperature");
  p.specific_heat = t.quantity("specific_heat", d::SpecificHeat);
  requirePositive(t, "specific_heat", p.specific_heat);
  p.rate0 = t.quantity("reference_strain_rate", d::Rate, 1.0);
  requirePositive(t, "reference_strain_rate", p.rate0);
  p.chi = t.number("taylor_quinney", 0.9);
  if (!(p.chi >= 0.0 && p.chi <= 1.0)) t.error("taylor_quinney", "must lie in [0, 1]");
  return p;
}

materials::JohnsonCookModel JohnsonCookParams::device() const {
  return {elastic.bulkModulus(),
          elastic.shearModulus(),
          A,
          B,
          n,
          C,
          m,
          T_melt,
          T_room,
          rate0,
          specific_heat,
          chi};
}

RigidFixedParams RigidFixedParams::parse(io::DeckTable& t) {
  RigidFixedParams p;
  p.density = t.quantity("density", d::Density);
  requirePositive(t, "density", p.density);
  return p;
}

Real Material::density() const {
  return std::visit(
      [](const auto& m) -> Real {
        if constexpr (requires { m.elastic; })
          return m.elastic.density;
        else
          return m.density;
      },
      model);
}

Real Material::referenceSoundSpeed() const {
  return std::visit(
      [](const auto& m) -> Real {
        if constexpr (requires { m.elastic; }) {
          const auto& e = m.elastic;
          return std::sqrt((e.bulkModulus() + 4.0 * e.shearModulus() / 3.0) / e.density);
        } else {
          return 0.0;
        }
      },
      model);
}

int Material::historyStride() const {
  return std::holds_alternative<JohnsonCookParams>(model) ? materials::JohnsonCookModel::kHistory
                                                          : 0;
}

const char* Material::modelName() const {
  switch (model.index()) {
    case 0:
      return "elastic";
    case 1:
      return "elastic_plastic";
    case 2:
      return "johnson_cook";
    default:
      return "rigid";
  }
}

Material parseMaterial(io::DeckTable& t) {
  Material m;
  m.name = t.string("name");
  const std::string kind =
      t.choice("model", {"elastic", "elastic_plastic", "johnson_cook", "rigid"});
  if (kind == "elastic")
    m.model = ElasticParams::parse(t);
  else if (kind == "elastic_plastic")
    m.model = J2PlasticParams::parse(t);
  else if (kind == "johnson_cook")
    m.model = JohnsonCookParams::parse(t);
  else
    m.model = RigidFixedParams::parse(t);
  t.finish();
  return m;
}

}  // namespace ejecta::scene
