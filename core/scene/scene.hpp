/// \file
/// A scene: everything a run needs, validated and in SI units, before any state is allocated.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/scene/material_params.hpp"
#include "kernels/fem/bulk_viscosity.hpp"
#include "kernels/fem/hex8_hourglass.hpp"

namespace ejecta::scene {

/// How the deck's conversion settings are used ([run] method): as written (hybrid), not at all
/// (fem: every part stays elements), or at t = 0 (sph: every element that could convert is
/// particles from the start, built from the same mesh). One deck, three methods to compare.
enum class Method : std::uint8_t { Hybrid, Fem, Sph };

struct RunConfig {
  std::string title;
  Method method = Method::Hybrid;
  Real end_time = 0;
  Real tssf = 0.9;              ///< time-step scale factor
  Real dt_max = 0;              ///< 0: no cap
  std::int64_t max_cycles = 0;  ///< 0: no cap
  /// A step below this fraction of the initial step is a numerical failure (0: off).
  Real min_step_ratio = 1e-6;
  fem::BulkViscosityParams bulk;
  std::array<Real, 3> gravity{0, 0, 0};
};

/// Run-health checks (core/driver/health.hpp), named in warnings and in [health] stop_on.
inline constexpr const char* kHealthChecks[] = {"energy_ratio",
                                                "energy_ratio_runaway",
                                                "hourglass_energy",
                                                "negative_contact_energy",
                                                "dropped_neighbor_pairs",
                                                "initial_penetration",
                                                "particles_in_solid",
                                                "coincident_particles",
                                                "particles_outside_periodic_box",
                                                "negative_jacobian",
                                                "step_collapse",
                                                "detonation_lights_nothing",
                                                "lone_element_step"};

/// [health]: thresholds of the run-health checks and the ones that stop the run.
struct HealthConfig {
  Real energy_ratio_band = 0.05;  ///< |E ratio - 1| beyond this
  Real hourglass_ratio = 0.10;    ///< a part's hourglass energy beyond this x its internal
  Real negative_contact = 0.01;   ///< contact energy below -this x the largest |total energy|
  Real step_collapse = 0.01;      ///< the step below this x the initial step
  /// |E ratio - 1| beyond this stops the run whatever stop_on says (0: never): ten times the
  /// initial energy made or lost is a runaway, not a modelling error, and such runs ground on
  /// at steps of picoseconds.
  Real energy_ratio_stop = 10.0;
  std::vector<std::string> stop_on;  ///< check names (or "all") that stop the run (exit 3)
};

struct OutputConfig {
  Real history_interval = 0;        ///< 0: every 100 cycles
  Real field_interval = 0;          ///< XDMF/HDF5 snapshots every this long (0: none)
  std::vector<std::string> fields;  ///< field names to write (empty: all)
  bool field_float32 = false;       ///< store real-valued fields as 32-bit floats
  /// On ranks: one field file per rank per snapshot (else gathered into rank 0's file).
  bool field_per_rank = false;
  std::int64_t checkpoint_cycles = 0;  ///< restart file every this many cycles (0: none)
  Real checkpoint_wall = 0;            ///< restart file every this many wall seconds (0: none)
  Real status_interval = 10;           ///< seconds between plain progress lines (not a terminal)
  bool element_strain = false;         ///< integrate and keep the total strain per element
};

/// SPH settings of a part (LS-DYNA *SECTION_SPH / *CONTROL_SPH analogues).
struct SphSettings {
  Real cslh = 1.2;               ///< h0 = cslh x initial particle spacing
  Real hmin = 0.2, hmax = 2.0;   ///< h bounds as multiples of h0
  Index memory = 250;            ///< neighbour budget per particle
  int kernel = 0;                ///< sph::KernelKind
  Real alpha = 1.0, beta = 2.0;  ///< Monaghan viscosity: linear and quadratic coefficients
  Real artificial_stress = 0.0;  ///< Monaghan epsilon; 0: off
  Real conductivity = 0.0;       ///< Price (2008) artificial conductivity alpha_u; 0: off
  /// The viscosity's mu_ij from velocities reconstructed to the pair midpoint, slope-limited
  /// (kernels/sph/sph_update.hpp forceSum): no viscous heating of smooth convergent flow.
  bool reconstruct_viscosity = false;
  bool gradient_correction = false;  ///< kernel-gradient-corrected velocity gradient
  /// Density by summation (rho = sum m_j W_ij, from the particle positions) in place of the
  /// continuity equation: for gases through strong shocks (issue 13); wrong at free surfaces.
  bool summation_density = false;
};

/// A part's `conversion = { ... }` (FEM -> SPH, DESIGN.md 5.4): an alive element turns into
/// nq^3 particles when any trigger fires.
/// How a converting part's elements couple to its particles (`conversion.zone`).
enum class ZoneRule : std::uint8_t {
  Mesh,       ///< per element from the mesh generator's tags (Uncoupled without tags)
  Uncoupled,  ///< converts into new free particles, no bonded ones (LS-DYNA ICPL = 0)
  Adaptable,  ///< bonded particles from t = 0, released when the element converts
  Transition  ///< bonded particles from t = 0; never converts
};

struct ConversionSettings {
  bool on = false;
  ZoneRule zone = ZoneRule::Mesh;
  int nq = 1;                 ///< particles per element edge: 1, 2 or 3
  Real failure_time = 0;      ///< t at or past this converts (0: no time trigger)
  Real principal_strain = 0;  ///< largest principal strain at or past this (0: none)
  Real min_time_step = 0;     ///< the element's critical step below this (s; 0: none)
  /// h0 of the new particles: CSLH x the undeformed particle spacing (LS-DYNA's rule), or
  /// CSLH x the spacing of the parent's current volume (`h = "current"`).
  bool h_from_current_volume = false;
  /// `h = "auto"`: an ellipsoidal h, CSLH x the particles' lattice spacing on the parent's
  /// current shape (semi-axes along its principal stretches, volume its current volume's),
  /// then evolving with the particle's velocity gradient; the ratio of its longest to its
  /// shortest semi-axis held to at most `max_aspect` (0: isotropic h).
  Real max_aspect = 0;
};

/// A part's `erosion = { ... }` (LS-DYNA's *MAT_ADD_EROSION): an alive element erodes (stops
/// loading its nodes, which keep its mass, and leaves contact surfaces) when any limit is hit.
struct ErosionSettings {
  bool on = false;
  Real plastic_strain = 0;    ///< effective plastic strain at or past this (0: none)
  Real principal_strain = 0;  ///< largest principal strain at or past this (0: none)
  Real min_time_step = 0;     ///< the element's critical step below this (s; 0: none)
};

/// A part's `geostatic = { surface, k0 }`: the soil starts at rest under gravity (along -z).
/// At depth h below the surface an element's vertical stress is -rho0 g h, its horizontal ones
/// k0 times that; its density is the compaction EOS's loading-curve density at that pressure.
struct GeostaticSettings {
  bool on = false;
  Real surface = 0;  ///< z of the free surface (m)
  Real k0 = 1;       ///< horizontal over vertical stress
};

struct Part {
  std::string name;
  Index material = 0;
  fem::HourglassForm hourglass_form = fem::HourglassForm::Viscous;
  Real hourglass_coef = 0.1;
  bool erode_on_failure = false;
  SphSettings sph;
  ConversionSettings conversion;
  ErosionSettings erosion;
  GeostaticSettings geostatic;
};

/// Global SPH controls ([sph]).
struct SphConfig {
  Real cfl = 0.3;      ///< particle step: cfl * min h / (c + |v|)
  Real skin = 0.4;     ///< Verlet skin as a fraction of the smallest initial h
  Index reorder = 20;  ///< reorder particles by cell every this many list builds (0: never)
  std::array<bool, 3> periodic{false, false, false};
  std::array<Real, 3> periodic_lo{0, 0, 0}, periodic_len{0, 0, 0};
  /// Dead particles ([sph] dead, the method's phase 3 per particle): a free particle becomes a
  /// point mass that only gravity and contact move, from the first list build at which it is
  /// above `dead_above` along z or has no neighbour (`dead_isolated`). Never revived.
  std::optional<Real> dead_above;
  bool dead_isolated = false;
  /// ... or whose density has fallen below its material's reference density / this (0: off):
  /// gas that expanded into the vacuum beyond a finite bed, whose few neighbours' continuity
  /// densities otherwise run away together.
  Real dead_expansion = 0;
  /// Keep every particle's velocity gradient where no pass needs it (not a deck key: for tests
  /// of the gradient itself and of the fused gradient-material pass).
  bool keep_velocity_gradient = false;
};

/// SPH particles generated from the deck, in SI units, sorted by part.
struct Particles {
  std::vector<Real> x;        ///< 3 per particle
  std::vector<Real> volume;   ///< initial volume (m^3)
  std::vector<Real> spacing;  ///< initial spacing (m)
  std::vector<Index> part;
  std::vector<Real> velocity;       ///< 3 per particle (initial velocity)
  std::vector<std::uint8_t> fixed;  ///< bit a set: velocity component a held at 0
  Index size() const { return static_cast<Index>(part.size()); }
  /// The particles listed in `ids`, in that order.
  Particles subset(const std::vector<Index>& ids) const {
    Particles out;
    for (Index k : ids) {
      for (int c = 0; c < 3; ++c) {
        out.x.push_back(x[3 * k + c]);
        out.velocity.push_back(velocity[3 * k + c]);
      }
      out.volume.push_back(volume[k]);
      out.spacing.push_back(spacing[k]);
      out.part.push_back(part[k]);
      out.fixed.push_back(fixed[k]);
    }
    return out;
  }
};

inline constexpr std::uint8_t kZonePlain = 0, kZoneTransition = 1, kZoneAdaptable = 2;

/// Conforming hexahedral mesh in SI units.
struct Mesh {
  std::vector<Real> x;      ///< 3 per node
  std::vector<Index> conn;  ///< 8 per element
  std::vector<Index> part;  ///< per element
  /// Conversion zone per element (kZonePlain / kZoneTransition / kZoneAdaptable); empty when
  /// no generator tagged zones.
  std::vector<std::uint8_t> zone;
  /// One rank's piece of a tagged mesh: per part, 1 where some element of the whole model has
  /// a zone tag (elementRoles() judges a part's tagging from the model, not from the piece).
  /// Empty: from `zone`.
  std::vector<std::uint8_t> tagged_parts;
  /// One rank's piece of a distributed mesh (core/parallel/): the global ids of its nodes and
  /// elements (empty: the index is the id) and how many of each it owns (-1: all). Owned come
  /// first, ghosts after, each in increasing global id.
  std::vector<GlobalId> node_id, element_id;
  Index owned_nodes = -1, owned_elements = -1;
  Index nodeCount() const { return static_cast<Index>(x.size() / 3); }
  Index elementCount() const { return static_cast<Index>(part.size()); }
};

struct NodeSet {
  std::string name;
  std::vector<Index> nodes;  ///< sorted, unique
  bool history = false;      ///< its mean motion is written to nodout.csv
};

/// A gauge ([[gauge]]): one element's stress state, written to elout.csv at every history
/// sample. Given by a point it is a tracer: it rides at the natural coordinates the point had
/// at t = 0 in the element holding it, so it follows the material; given by an element index it
/// sits at the element's centre.
struct Gauge {
  std::string name;
  Index element = 0;                ///< index in the mesh (the `element` cell field)
  std::array<Real, 3> xi{0, 0, 0};  ///< natural coordinates of the tracer in the element
};

/// Nodes of the elements of `part`, ascending.
inline std::vector<Index> partNodes(const Mesh& mesh, Index part) {
  std::vector<char> in(static_cast<std::size_t>(mesh.nodeCount()), 0);
  for (Index e = 0; e < mesh.elementCount(); ++e)
    if (mesh.part[e] == part)
      for (int k = 0; k < 8; ++k) in[static_cast<std::size_t>(mesh.conn[8 * e + k])] = 1;
  std::vector<Index> nodes;
  for (Index n = 0; n < mesh.nodeCount(); ++n)
    if (in[static_cast<std::size_t>(n)]) nodes.push_back(n);
  return nodes;
}

/// A symmetry plane ([[symmetry]]): the model is the part of the full one on `side` (+1: x_a
/// >= at) of x_a = at. FEM nodes on the plane hold their normal velocity at 0, SPH particles
/// see mirror images of their neighbours (kernels/sph/neighbors.hpp Mirror), faces on the
/// plane are not outer faces, a free rigid target holds its normal motion.
struct SymmetryPlane {
  int axis = 0;
  Real at = 0;
  Real side = 1;
};

struct Boundary {
  Index node_set = 0;
  std::array<bool, 3> fix{false, false, false};
  std::array<std::optional<Real>, 3> velocity{};  ///< prescribed velocity per axis
  /// Viscous non-reflecting boundary on the outer faces whose nodes are all in the set: traction
  /// -rho (c_p v_n n + c_s v_t) of the face's material (Lysmer and Kuhlemeyer 1969).
  bool non_reflecting = false;
};

struct InitialVelocity {
  std::optional<Index> part, node_set;
  std::array<Real, 3> velocity{0, 0, 0};
  std::array<Real, 3> angular_velocity{0, 0, 0};  ///< rad/s about center
  std::array<Real, 3> center{0, 0, 0};
  /// Speed along the unit vector from center (negative: converging; 0 at the centre itself).
  Real radial_speed = 0;
  /// The velocity this gives a point at x: velocity + angular_velocity x r + radial_speed r/|r|,
  /// r = x - center.
  void velocityAt(const Real* x, Real* v) const {
    const Real r[3] = {x[0] - center[0], x[1] - center[1], x[2] - center[2]};
    const auto& w = angular_velocity;
    const Real wxr[3] = {w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                         w[0] * r[1] - w[1] * r[0]};
    const Real len = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    const Real radial = len > 0.0 ? radial_speed / len : 0.0;
    for (int i = 0; i < 3; ++i) v[i] = velocity[i] + wxr[i] + radial * r[i];
  }
};

/// Energy added at t = 0 to the `count` particles of a part nearest to a point (ties by index),
/// at equal specific energy (a point blast smoothed over a stated number of particles).
struct EnergyDeposit {
  Index part = 0;
  std::array<Real, 3> center{0, 0, 0};
  Real energy = 0;               ///< J, of the model (a symmetric model's share)
  std::vector<Index> particles;  ///< the chosen ones (indices into Scene::particles)
};

/// Detonation of high-explosive parts: a point (lighting time t0 + |x - point| / D) or a plane
/// (t0 + max(0, n . (x - point)) / D, n the unit normal pointing into the charge), evaluated at
/// each element's initial centroid; the earliest lighting over all detonations wins.
struct Detonation {
  std::optional<Index> part;  ///< none: every high-explosive part
  bool plane = false;
  std::array<Real, 3> point{0, 0, 0};
  std::array<Real, 3> normal{0, 0, 1};
  Real time = 0;
};

/// Which faces of the surface part are master segments.
enum class ContactFaces : std::uint8_t {
  Outer,  ///< every outer face of the part's elements
  /// The outer faces of the part's plain elements (those without bonded particles that never
  /// convert), facing out of them: the surface free particles of a converting bed may not cross
  /// into the mesh that only contact makes them feel (its interface with the bonded zones, and
  /// its free surface).
  Plain
};

/// Penalty contact ([[contact]]): FEM nodes and SPH particles against the outer faces of one
/// solid part (the master surface).
struct ContactDef {
  std::string name;
  Index surface = 0;  ///< master part
  ContactFaces faces = ContactFaces::Outer;
  std::vector<Index> particle_parts;   ///< slave SPH parts
  std::vector<Index> node_sets;        ///< slave FEM node sets
  Real damping = 0;                    ///< VDC: % of critical damping on the normal motion
  Real stiffness_scale = 0.1;          ///< s in k = s m* / dt^2
  Real node_thickness = 0;             ///< contact thickness of FEM-node slaves (m)
  Real particle_thickness = 0.5;       ///< particles: this x their initial spacing
  Real mu_s = 0, mu_d = 0, decay = 0;  ///< Coulomb friction (decay in s/m)
  Real dt_factor = 0.5;                ///< beta of the contact step limit; 0: no limit
  Real skin = 0;                       ///< search skin (m); 0: automatic
  /// Only faces whose initial outward normal lies within 45 degrees of this unit vector are
  /// segments (the loaded face of a plate, not its sides); none: every outer face.
  std::optional<std::array<Real, 3>> surface_normal;
  std::optional<std::array<Real, 2>> impulse_reference;  ///< N s band for plots (|impulse|)
  std::array<Real, 3> moment_point{0, 0, 0};  ///< rcforc's moments are about this point (m)
  /// The master faces in this scene's node numbering, as contact::masterFaces gives them on
  /// the whole model: set by the distributed layer for a rank's scene (whose mesh is only its
  /// piece); empty: taken from the scene's mesh.
  std::vector<Index> segments;
  /// With segments: the thickest particle a converting part can give birth to (set with the
  /// adopted converting parts in particle_parts, from the whole model); < 0: from the mesh.
  Real born_thickness = -1;
  /// With segments, for a surface that changes (contact::surfaceChanges): the model's elements
  /// that can make its faces, 8 nodes each in this scene's numbering (the distributed layer
  /// brings every one of their nodes to every rank), and their global ids, in increasing id.
  std::vector<Index> model_hexes;
  std::vector<GlobalId> model_hex_ids;
};

/// Tied contact ([[tied]]): each node of a node set is held, by a stiff penalty spring, to the
/// point of the surface part's outer faces it lies on at t = 0 (null-shell load distributors).
/// One tie: a node held to the point sum N_k x_k of four surface nodes plus an offset.
struct TieRecord {
  Index slave = 0;
  Index master[4] = {0, 0, 0, 0};
  Real N[4] = {0, 0, 0, 0};
  Real offset[3] = {0, 0, 0};
};

struct TiedDef {
  std::string name;
  Index node_set = 0;
  Index surface = 0;
  Real tolerance = 0;  ///< largest distance from the surface a node may be tied at (m)
  Real stiffness_scale = 0.1;
  /// Set by the distributed layer for a rank's scene (whose mesh is only its piece): the ties
  /// as projected on the whole model, in this scene's node numbering.
  bool prebuilt = false;
  std::vector<TieRecord> records;
};

/// A constant point load ([[load]]) on every node of a node set (N per node).
struct NodalLoad {
  Index node_set = 0;
  std::array<Real, 3> force{0, 0, 0};
};

/// A rigid part that contact loads: fixed, or a free body translating under the contact force
/// (optionally along one axis only, optionally on a spring and dashpot to ground).
struct Target {
  Index part = 0;
  bool free = false;
  Real mass = 0;                    ///< kg; 0: density x volume of the part
  int axis = -1;                    ///< -1: free in x, y and z
  Real spring_k = 0, spring_c = 0;  ///< N/m and N s/m, along axis
};

/// COR probe ([[cor_probe]]): particles inside a box at t = 0 are tagged; the mean normal
/// velocity (along `normal`) of the tagged set is tracked: its most negative value (inbound)
/// and its value at the end of the run (rebound; run until the tagged particles have left the
/// surface) give COR = rebound / -inbound.
struct CorProbe {
  std::string name;
  std::array<Real, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::array<Real, 3> normal{0, 0, 1};
};

/// The systems a run can have, as bits of a set.
enum SystemBits : unsigned { kSystemHex = 1, kSystemSph = 2, kSystemContact = 4 };

/// Each system's deck name and what a scene must have for it to exist.
struct SystemName {
  unsigned bit;
  const char* name;
  const char* needs;
};
inline constexpr SystemName kSystemNames[] = {
    {kSystemHex, "hex", "hexahedral elements"},
    {kSystemSph, "sph", "SPH particles"},
    {kSystemContact, "contact", "a [[contact]], [[tied]], [[target]] or [[cor_probe]]"},
};

/// A phase ([[phase]]): from `start` until the next phase's start, only `systems` run (a system
/// that is off computes no forces: nodes and particles move ballistically under the others).
struct PhaseDef {
  std::string name;
  Real start = 0;        ///< s
  unsigned systems = 0;  ///< SystemBits
};

struct Scene {
  std::string deck_path;
  std::string deck_hash;  ///< FNV-1a of the deck text (after overrides are applied)
  std::string deck_text;  ///< that text (restart files keep it, to say what a new deck changed)
  RunConfig run;
  OutputConfig output;
  HealthConfig health;
  std::vector<Material> materials;
  std::vector<Part> parts;
  Mesh mesh;
  std::vector<NodeSet> node_sets;
  std::vector<Gauge> gauges;
  std::vector<Boundary> boundaries;
  std::vector<SymmetryPlane> symmetry;  ///< at most one per axis
  std::vector<InitialVelocity> initial_velocities;
  std::vector<Detonation> detonations;
  std::vector<EnergyDeposit> energy_deposits;
  Particles particles;
  SphConfig sph;
  std::vector<ContactDef> contacts;
  std::vector<TiedDef> ties;
  std::vector<NodalLoad> loads;
  std::vector<Target> targets;
  std::vector<CorProbe> cor_probes;
  std::vector<PhaseDef> phases;  ///< empty: one phase with every system the scene has
};

/// The systems the scene's content needs: elements (hex), particles (sph), contacts, ties,
/// targets or COR probes (contact).
inline unsigned sceneSystems(const Scene& s) {
  unsigned bits = 0;
  if (s.mesh.elementCount() > 0) bits |= kSystemHex;
  bool converts = false;
  for (const Part& p : s.parts) converts |= p.conversion.on;
  if (s.particles.size() > 0 || (converts && s.mesh.elementCount() > 0)) bits |= kSystemSph;
  if (!s.contacts.empty() || !s.ties.empty() || !s.targets.empty() || !s.cor_probes.empty())
    bits |= kSystemContact;
  return bits;
}

}  // namespace ejecta::scene
