/// \file
/// SPH particle state, structure of arrays (DESIGN.md §4), contiguous by part so that a part's
/// material dispatches once. Allocated only when a scene has particles; grows by births
/// (append, count-then-fill) with amortised capacity.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "backends/array.hpp"
#include "backends/execution.hpp"
#include "core/fields/field_accessors.hpp"
#include "core/fields/field_registry.hpp"
#include "kernels/math/sym_tensor.hpp"

namespace ejecta {

/// Particle status codes.
/// kParticleBorn: made or released by this pass's conversion, with its parent's state at this
/// time (the SPH material pass takes no step for it, then it is active).
enum ParticleStatus : std::uint8_t {
  kParticleActive = 0,
  kParticleBonded = 1,
  kParticleDead = 2,
  kParticleBorn = 3
};

struct ParticleGroup {
  Range range;
  Index part = 0;
};

/// What a scene's particles carry beyond the always-present fields.
struct ParticleLayout {
  int history_stride = 0;            ///< history values per particle (the widest material's)
  bool artificial_stress = false;    ///< some part uses Monaghan's artificial stress
  bool gradient_correction = false;  ///< some part uses the corrected kernel gradient
  bool summation_density = false;    ///< some part takes its density by summation
  bool contact_force = false;        ///< the scene has contacts (particles may be slaves)
  bool anisotropic_h = false;        ///< some part's particles take an ellipsoidal h (h = "auto")
  bool bonded = false;  ///< some part converts: particles may ride on an element (its xi)
  /// Every particle's velocity gradient L (9) is kept, where a pass reads another particle's
  /// (reconstructed viscosity, ellipsoidal h, bonded reactions, a rank's ghosts); else the
  /// gradient and material passes are one and only tr L (1) is kept, for the next mid-step.
  bool velocity_gradient = true;
};

/// Vectors and tensors are entity-major (3 or 6 or 9 components of particle i contiguous).
/// The velocity gradient L (9, row-major L_ab = dv_a/dx_b) is the rate pass's output; the
/// artificial stress R (6) exists only when a part uses it. Owned particles first, ghosts
/// after (ghosts are the halo layer's; births need none present).
class ParticleState : public fields::FieldSet<ParticleState> {
  friend class fields::FieldSet<ParticleState>;

 public:
  /// Sized for n_owned + n_ghost particles; new particles are zero, unbonded (parent -1),
  /// isotropic (h_shape I, where it exists), with
  /// global ids continuing. `parent` is the global id of the element a particle rides on
  /// (bonded) or came from (born by conversion); -1 for the deck's particles.
  void resize(Index n_owned, Index n_ghost, const ParticleLayout& layout) {
    layout_ = layout;
    grow(n_owned, n_ghost, false);
  }

  /// Births, step one of count-then-fill: room for `count` more owned particles at the end
  /// (amortised growth), returned as their range for the caller to fill. sortByPart() then
  /// restores the part groups.
  Range append(Index count) {
    if (n_ghost_ != 0)
      throw std::logic_error("ParticleState::append: ghosts must be dropped before births");
    const Index first = n_owned_;
    grow(n_owned_ + count, 0, true);
    return Range{first, n_owned_};
  }

  /// Stable sort by part (groups contiguous again after births); returns the permutation applied
  /// (new particle k is old order[k]).
  std::vector<Index> sortByPart() {
    std::vector<Index> order = fields::orderByPart(part_, size());
    permute(order);
    return order;
  }
  /// Reorders every per-particle array: new particle k is old particle order[k]. Groups must
  /// stay contiguous (the caller keeps the order stable within each part).
  void permute(const std::vector<Index>& order) {
    fields::permuteFields(*this, order);
    rebuildGroups();
  }
  void rebuildGroups() { groups_ = fields::groupsByPart<ParticleGroup>(part_, size(), n_owned_); }
  /// Whether group g holds owned particles (a rank's ghost groups come after its owned ones).
  bool ownedGroup(std::size_t g) const { return groups_[g].range.begin < n_owned_; }

  Index size() const { return n_owned_ + n_ghost_; }
  /// Particles with status `st` (ParticleStatus).
  Index countWithStatus(std::uint8_t st) const {
    const auto status = hostRead(status_);
    Index n = 0;
    for (Index i = 0; i < size(); ++i) n += status[i] == st ? 1 : 0;
    return n;
  }
  Index ownedCount() const { return n_owned_; }
  Index ghostCount() const { return n_ghost_; }
  Range owned() const { return Range{0, n_owned_}; }
  Range all() const { return Range{0, size()}; }
  int historyStride() const { return layout_.history_stride; }
  const ParticleLayout& layout() const { return layout_; }
  std::vector<ParticleGroup>& groups() { return groups_; }
  const std::vector<ParticleGroup>& groups() const { return groups_; }

  /// Restart archive of the state (see core/io/checkpoint.hpp): the arrays and the next id.
  template <class Ar>
  void archive(Ar& ar) {
    fields::archiveFields(*this, ar, "particles/");
    ar.scalar("particles/next_global_id", next_id_);
    if constexpr (Ar::kReads) gradientAsLaidOut();
  }

  EJECTA_FIELD(position, x_, Real)
  EJECTA_FIELD(velocity, v_, Real)
  EJECTA_FIELD(acceleration, a_, Real)
  EJECTA_FIELD(mass, mass_, Real)
  EJECTA_FIELD(density, density_, Real)
  EJECTA_FIELD(volume, volume_, Real)  ///< m / rho, kept by the material pass
  EJECTA_FIELD(smoothingLength, h_, Real)
  EJECTA_FIELD(initialSmoothingLength, h0_, Real)
  EJECTA_FIELD(spacing, spacing_, Real)
  EJECTA_FIELD(energy, energy_, Real)
  EJECTA_FIELD(heating, heating_, Real)
  /// The acceleration of the non-stress pair forces (viscosity, artificial stress) of the last
  /// force pass, 3 per particle: the integrator books their work at the step's mean velocity.
  EJECTA_FIELD(viscousAcceleration, visc_a_, Real)
  EJECTA_FIELD(stress, stress_, Real)
  EJECTA_FIELD(plasticStrain, plastic_strain_, Real)
  EJECTA_FIELD(velocityGradient, grad_v_, Real)
  /// Without a kept gradient (ParticleLayout::velocity_gradient): tr L of the last gradient pass.
  EJECTA_FIELD(velocityDivergence, div_v_, Real)
  EJECTA_FIELD(soundSpeed, sound_speed_, Real)
  EJECTA_FIELD(artificialStress, art_stress_, Real)
  /// With gradient correction: M^-1 of the last gradient pass (I where uncorrected; 6,
  /// symmetric, or 9 row-major with an ellipsoidal h, where M is not symmetric), and
  /// sigma M^-T (9, row-major), what the force pass pairs.
  EJECTA_FIELD(gradientCorrection, correction_, Real)
  EJECTA_FIELD(correctedStress, corrected_stress_, Real)
  /// With summation density: sum_j m_j W_ij at the end of the step, from the gradient pass.
  EJECTA_FIELD(summedDensity, summed_density_, Real)
  /// With an ellipsoidal h (a part's h = "auto"): the shape S (6, symmetric, largest
  /// eigenvalue 1) of the kernel's semi-axis tensor h S; I for the isotropic particles.
  EJECTA_FIELD(smoothingShape, h_shape_, Real)
  /// With contacts: the penalty force of the last contact pass on the particle (3; zero for
  /// particles that are no slave). A field so that it follows the particle through re-sorts,
  /// births, migration and restarts.
  EJECTA_FIELD(contactForce, contact_force_, Real)
  EJECTA_FIELD(part, part_, Index)
  EJECTA_FIELD(status, status_, std::uint8_t)
  EJECTA_FIELD(fixedAxes, fixed_, std::uint8_t)
  EJECTA_FIELD(parent, parent_, Index)
  EJECTA_FIELD(naturalCoordinates, xi_, Real)
  EJECTA_FIELD(history, history_, Real)
  EJECTA_FIELD(globalId, global_id_, GlobalId)

 private:
  void grow(Index n_owned, Index n_ghost, bool amortised) {
    const Index old = size();
    n_owned_ = n_owned;
    n_ghost_ = n_ghost;
    fields::resizeFields(*this, size(), amortised);
    auto parent = hostEdit(parent_);
    auto id = hostEdit(global_id_);
    for (Index i = old; i < size(); ++i) {
      parent[i] = -1;
      id[i] = next_id_++;
    }
    if (layout_.anisotropic_h) {  // isotropic until a rule says otherwise
      auto shape = hostEdit(h_shape_);
      for (Index i = old; i < size(); ++i)
        for (int k = 0; k < 6; ++k) shape[6 * i + k] = k < 3 ? 1.0 : 0.0;
    }
  }

  /// After a restart read: a file of a run that kept the other form of the velocity gradient
  /// (another rank count: ParticleLayout::velocity_gradient) gives this layout's form. Only
  /// tr L is read before the next gradient pass where either form is kept (the mid-step), and
  /// it keeps its bits: tr L as the mid-step sums it (math::trace3x3), or L = diag(tr L, 0,
  /// 0), whose sum is tr L again.
  void gradientAsLaidOut() {
    const Index n = size();
    if (layout_.velocity_gradient && grad_v_.size() != 9 * n && div_v_.size() == n) {
      grad_v_.resize(9 * n);
      auto L = hostEdit(grad_v_);
      const auto div = hostRead(div_v_);
      for (Index i = 0; i < n; ++i)
        for (int c = 0; c < 9; ++c) L[9 * i + c] = c == 0 ? div[i] : 0.0;
    } else if (!layout_.velocity_gradient && div_v_.size() != n && grad_v_.size() == 9 * n) {
      div_v_.resize(n);
      auto div = hostEdit(div_v_);
      const auto L = hostRead(grad_v_);
      for (Index i = 0; i < n; ++i) div[i] = math::trace3x3(&L[9 * i]);
    }
    Array<Real>& other = layout_.velocity_gradient ? div_v_ : grad_v_;
    other = Array<Real>(other.label());  // (its storage returned)
  }

  template <class Self, class F>
  static void fieldList(Self& s, F& f) {
    const ParticleLayout& l = s.layout_;
    f("x", s.x_, 3), f("v", s.v_, 3), f("a", s.a_, 3), f("mass", s.mass_, 1);
    f("density", s.density_, 1), f("volume", s.volume_, 1), f("h", s.h_, 1);
    f("h0", s.h0_, 1), f("spacing", s.spacing_, 1), f("energy", s.energy_, 1);
    f("heating", s.heating_, 1), f("visc_a", s.visc_a_, 3), f("stress", s.stress_, 6);
    f("plastic_strain", s.plastic_strain_, 1), f("grad_v", s.grad_v_, l.velocity_gradient ? 9 : 0);
    f("div_v", s.div_v_, l.velocity_gradient ? 0 : 1);
    f("sound_speed", s.sound_speed_, 1),
        f("art_stress", s.art_stress_, l.artificial_stress ? 6 : 0);
    f("correction", s.correction_, l.gradient_correction ? (l.anisotropic_h ? 9 : 6) : 0);
    f("corrected_stress", s.corrected_stress_, l.gradient_correction ? 9 : 0);
    f("summed_density", s.summed_density_, l.summation_density ? 1 : 0);
    f("h_shape", s.h_shape_, l.anisotropic_h ? 6 : 0);
    f("contact_force", s.contact_force_, l.contact_force ? 3 : 0);
    f("part", s.part_, 1), f("status", s.status_, 1), f("fixed", s.fixed_, 1);
    f("parent", s.parent_, 1), f("xi", s.xi_, l.bonded ? 3 : 0),
        f("history", s.history_, l.history_stride);
    f("global_id", s.global_id_, 1);
  }

  Index n_owned_ = 0, n_ghost_ = 0;
  GlobalId next_id_ = 0;
  ParticleLayout layout_;
  std::vector<ParticleGroup> groups_;
  Array<Real> x_{"ejecta::sph::position"}, v_{"ejecta::sph::velocity"};
  Array<Real> a_{"ejecta::sph::acceleration"}, mass_{"ejecta::sph::mass"};
  Array<Real> density_{"ejecta::sph::density"}, volume_{"ejecta::sph::volume"};
  Array<Real> h_{"ejecta::sph::smoothing_length"}, h0_{"ejecta::sph::initial_smoothing_length"};
  Array<Real> spacing_{"ejecta::sph::initial_spacing"};
  Array<Real> energy_{"ejecta::sph::specific_internal_energy"};
  Array<Real> heating_{"ejecta::sph::viscous_heating_rate"}, stress_{"ejecta::sph::stress"};
  Array<Real> visc_a_{"ejecta::sph::viscous_acceleration"};
  Array<Real> plastic_strain_{"ejecta::sph::plastic_strain"};
  Array<Real> grad_v_{"ejecta::sph::velocity_gradient"}, sound_speed_{"ejecta::sph::sound_speed"};
  Array<Real> div_v_{"ejecta::sph::velocity_divergence"};
  Array<Real> art_stress_{"ejecta::sph::artificial_stress"};
  Array<Real> correction_{"ejecta::sph::gradient_correction"};
  Array<Real> corrected_stress_{"ejecta::sph::corrected_stress"};
  Array<Real> summed_density_{"ejecta::sph::summed_density"};
  Array<Real> h_shape_{"ejecta::sph::smoothing_shape"};
  Array<Real> contact_force_{"ejecta::sph::contact_force"};
  Array<Index> part_{"ejecta::sph::part"};
  Array<std::uint8_t> status_{"ejecta::sph::status"}, fixed_{"ejecta::sph::fixed_axes"};
  Array<Index> parent_{"ejecta::sph::parent_element"};
  Array<Real> xi_{"ejecta::sph::parent_natural_coordinates"}, history_{"ejecta::sph::history"};
  Array<GlobalId> global_id_{"ejecta::sph::global_id"};
};

}  // namespace ejecta
