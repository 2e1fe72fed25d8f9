/// \file
/// [[part]] tables (core/scene/part_reader.hpp).
#include "core/scene/part_reader.hpp"

#include "core/io/units.hpp"
#include "core/scene/deck_lookup.hpp"

namespace ejecta::scene {

namespace d = units::dim;

namespace {

SphSettings readSphSettings(io::DeckTable& t) {
  SphSettings p;
  p.cslh = t.number("cslh", p.cslh);
  if (!(p.cslh > 0.0)) t.error("cslh", "must be positive");
  p.hmin = t.number("hmin", p.hmin);
  p.hmax = t.number("hmax", p.hmax);
  if (!(p.hmin > 0.0)) t.error("hmin", "must be positive");
  if (!(p.hmax >= p.hmin)) t.error("hmax", "must not be below hmin");
  const auto memory = t.integer("memory", p.memory);
  if (memory < 1 || memory > 100000) t.error("memory", "must be between 1 and 100000");
  p.memory = static_cast<Index>(memory);
  p.kernel =
      t.choice("kernel", {"cubic_spline", "wendland_c2"}, "cubic_spline") == "cubic_spline" ? 0 : 1;
  p.gradient_correction = t.boolean("gradient_correction", false);
  p.summation_density =
      t.choice("density", {"continuity", "summation"}, std::string("continuity")) == "summation";
  if (auto v = t.optTable("viscosity")) {
    p.alpha = v->number("linear", p.alpha);
    p.beta = v->number("quadratic", p.beta);
    if (!(p.alpha >= 0.0)) v->error("linear", "must not be negative");
    if (!(p.beta >= 0.0)) v->error("quadratic", "must not be negative");
    p.reconstruct_viscosity =
        v->choice("limiter", {"none", "reconstruction"}, std::string("none")) == "reconstruction";
    v->finish();
  }
  p.conductivity = t.number("conductivity", 0.0);
  if (!(p.conductivity >= 0.0 && p.conductivity <= 2.0))
    t.error("conductivity", "must lie in [0, 2] (Price's alpha_u; 1 is usual)");
  p.artificial_stress = t.number("artificial_stress", 0.0);
  if (!(p.artificial_stress >= 0.0 && p.artificial_stress <= 1.0))
    t.error("artificial_stress", "must lie in [0, 1] (Monaghan's epsilon; 0.2-0.3 is usual)");
  t.finish();
  return p;
}

}  // namespace

void readParts(io::DeckTable& root, Scene& s) {
  for (auto& t : root.tableArray("part")) {
    Part p;
    p.name = t.string("name");
    checkUniqueName(t, s.parts, p.name);
    p.material = findByName(t, "material", s.materials, "material");
    if (auto hg = t.optTable("hourglass")) {
      const std::string form = hg->choice("form", {"viscous", "stiffness", "none"}, "viscous");
      p.hourglass_form = form == "viscous"     ? fem::HourglassForm::Viscous
                         : form == "stiffness" ? fem::HourglassForm::Stiffness
                                               : fem::HourglassForm::None;
      p.hourglass_coef = hg->number("coefficient", 0.1);
      if (!(p.hourglass_coef >= 0.0 && p.hourglass_coef <= 0.5))
        hg->error("coefficient", "must lie in [0, 0.5] (LS-DYNA QM; 0.03-0.15 is usual)");
      hg->finish();
    }
    p.erode_on_failure = t.boolean("erode_on_failure", false);
    if (auto sph = t.optTable("sph")) p.sph = readSphSettings(*sph);
    if (auto cv = t.optTable("conversion")) {
      ConversionSettings& c = p.conversion;
      c.on = true;
      const auto nq = cv->integer("nq", 1);
      if (nq < 1 || nq > 3) cv->error("nq", "must be 1, 2 or 3 (1, 8 or 27 particles per element)");
      c.nq = static_cast<int>(nq);
      const std::string zone =
          cv->choice("zone", {"mesh", "uncoupled", "adaptable", "transition"}, "mesh");
      c.zone = zone == "uncoupled"    ? ZoneRule::Uncoupled
               : zone == "adaptable"  ? ZoneRule::Adaptable
               : zone == "transition" ? ZoneRule::Transition
                                      : ZoneRule::Mesh;
      c.failure_time = cv->quantity("failure_time", d::Time, 0.0);
      if (c.failure_time < 0.0) cv->error("failure_time", "must not be negative");
      c.principal_strain = cv->number("principal_strain", 0.0);
      if (c.principal_strain < 0.0) cv->error("principal_strain", "must not be negative");
      const std::string h = cv->choice("h", {"undeformed", "current", "auto"}, "undeformed");
      c.h_from_current_volume = h == "current";
      if (h == "auto") {
        c.max_aspect = cv->number("max_aspect", 4.0);
        if (!(c.max_aspect >= 1.0 && c.max_aspect <= 16.0))
          cv->error("max_aspect",
                    "must lie in [1, 16] (the longest over the shortest semi-axis of h; the "
                    "neighbour search's cost grows with its square)");
      } else if (cv->has("max_aspect")) {
        cv->error("max_aspect", "is read only with h = \"auto\"");
      }
      c.min_time_step = cv->quantity("min_time_step", d::Time, 0.0);
      if (c.min_time_step < 0.0) cv->error("min_time_step", "must not be negative");
      // Transition elements never convert: their table sets only the bonded particles.
      if (c.zone != ZoneRule::Transition && !(c.failure_time > 0.0) &&
          !(c.principal_strain > 0.0) && !(c.min_time_step > 0.0))
        cv->errorHere(
            "a conversion needs a trigger: failure_time, principal_strain and/or "
            "min_time_step (or zone = \"transition\", which never converts)");
      if (s.materials[p.material].isRigid())
        cv->errorHere("a rigid part cannot convert to particles");
      if (p.erode_on_failure) cv->errorHere("a converting part cannot also erode_on_failure");
      cv->finish();
    }
    if (auto er = t.optTable("erosion")) {
      ErosionSettings& e = p.erosion;
      e.on = true;
      e.plastic_strain = er->number("plastic_strain", 0.0);
      if (e.plastic_strain < 0.0) er->error("plastic_strain", "must not be negative");
      e.principal_strain = er->number("principal_strain", 0.0);
      if (e.principal_strain < 0.0) er->error("principal_strain", "must not be negative");
      e.min_time_step = er->quantity("min_time_step", d::Time, 0.0);
      if (e.min_time_step < 0.0) er->error("min_time_step", "must not be negative");
      if (!(e.plastic_strain > 0.0) && !(e.principal_strain > 0.0) && !(e.min_time_step > 0.0))
        er->errorHere(
            "erosion needs a limit: plastic_strain, principal_strain and/or min_time_step");
      if (p.conversion.on) er->errorHere("a part cannot both convert and erode");
      er->finish();
    }
    if (auto gs = t.optTable("geostatic")) {
      GeostaticSettings& g = p.geostatic;
      g.on = true;
      g.surface = gs->quantity("surface", d::Length, 0.0);
      g.k0 = gs->number("k0", 1.0);
      if (!(g.k0 >= 0.0)) gs->error("k0", "must not be negative");
      if (!std::holds_alternative<SoilParams>(s.materials[p.material].model))
        gs->errorHere(
            "geostatic stress needs a soil material (model \"soil\" or "
            "\"three_spring_soil\"): its compaction EOS gives the density at depth");
      const auto& gr = s.run.gravity;
      if (!(gr[2] < 0.0) || gr[0] != 0.0 || gr[1] != 0.0)
        gs->errorHere(
            "geostatic stress needs [run] gravity along -z (for example "
            "[0, 0, \"-9.81 m/s^2\"])");
      gs->finish();
    }
    t.finish();
    s.parts.push_back(p);
  }
  if (s.parts.empty()) root.errorHere("the deck defines no [[part]]");
}

}  // namespace ejecta::scene
