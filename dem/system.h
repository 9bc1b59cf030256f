// The DEM system: particles, materials, one contact law, walls, the contact lists with their
// history, and the kernel operations a step loop calls (DESIGN §3).
//
// A step (as the scene's StepLoop orders it):
//   update_neighbours()  rebuild the Verlet lists when a particle moved more than its skin margin
//   compute_forces()     sphere–sphere and sphere–wall contacts (forces, torques, wall loads)
//   compute_bond_forces() cementation bonds, added to the contact forces (nothing without bonds)
//   integrate()          gravity, local damping, leapfrog update of velocities and positions
//   move_walls()         walls advance with their current velocity
// Each contact adds its forces to its particles directly; threads take chunks of the pair list
// (compute_pair_forces), and every sum has a fixed order for a given thread count: runs are
// bit-identical for one thread count, and agree to round-off between thread counts.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "dem/bonds.h"
#include "dem/contact_law.h"
#include "dem/material.h"
#include "dem/neighbour_search.h"
#include "dem/particle_store.h"
#include "dem/walls.h"

namespace demfe::dem {

struct KernelSettings {
  Vec3 gravity = Vec3::Zero();       // [m/s^2]
  double local_damping = 0.7;        // alpha of Cundall's local non-viscous damping [-]
  double viscous_damping = 0.0;      // critical damping ratio of contact dashpots [-]
  double skin_fraction = 0.1;        // Verlet skin as a fraction of the smallest radius [-]
  double moving_skin_steps = 20.0;   // a moving particle's share of the skin covers this many
                                     // steps of its speed, |v| dt x this, up to the mean radius
                                     // (0: one skin for all) [-]; see System::rebuild_lists
  double time_step_safety = 0.8;     // fraction of the PFC critical step [-]
  int time_step_update_interval = 50;  // steps between critical-step re-evaluations
  double fixed_time_step = 0.0;      // [s]; > 0 overrides the automatic step
  double density_scaling_step = 0.0; // [s]; > 0: inertial masses raised so this step is stable
  double max_time_step = 0.0;        // [s]; > 0: upper bound from other participants (membrane)
  double reference_overlap = 0.005;  // Hertz: overlap/R~ at which the step's stiffness is taken
                                     // at least (new contacts, particles in flight) [-]
  bool track_energy = false;         // energy accounting (costs a serial pass per step)
  int spatial_sort_interval = 0;     // neighbour-list rebuilds between spatial sorts of the
                                     // particles (0: never); see System::update_neighbours
};

// Running energy tallies [J] (DESIGN §3, issue "energy accounting"). Balance:
//   kinetic + strain + slip + local damping + viscous - wall work - body work = initial total.
struct EnergyTally {
  double kinetic = 0.0;             // current, translational + rotational (inertial masses)
  double strain = 0.0;              // current elastic energy in all contact springs
  double slip_dissipated = 0.0;     // cumulative Coulomb sliding
  double damping_dissipated = 0.0;  // cumulative local damping
  double viscous_dissipated = 0.0;  // cumulative contact dashpots
  double wall_work = 0.0;           // cumulative work done by moving walls on the particles
                                    // (always tracked: walls are few)
  double body_work = 0.0;           // cumulative work of gravity
  double bond_released = 0.0;       // cumulative elastic energy lost with failed bonds
  double balance() const {
    return kinetic + strain + slip_dissipated + damping_dissipated + viscous_dissipated + bond_released -
           wall_work - body_work;
  }
};

class System {
 public:
  System(std::vector<Material> materials, ContactLaw law, KernelSettings settings);

  // Particles. Adding or removing invalidates the Verlet lists (rebuilt at the next update);
  // histories of untouched pairs are kept because they are keyed by global ids.
  std::size_t add_particle(const Vec3& x, double r, int material);
  void remove_particle(std::size_t index);
  void particles_changed() {
    lists_valid_ = false;
    lists_follow_particle_order_ = false;
    dt_due_ = true;
  }
  // Changes a particle's radius (mass follows its material density); the lists (which cache
  // radius-dependent law coefficients) and the time step are renewed at the next step.
  void set_radius(std::size_t index, double r);

  ParticleStore& particles() { return particles_; }
  const ParticleStore& particles() const { return particles_; }
  WallSet& walls() { return walls_; }
  const WallSet& walls() const { return walls_; }
  const std::vector<Material>& materials() const { return materials_; }
  // Changes the friction coefficient of a material (e.g. low friction while generating).
  void set_friction(int material, double mu);
  // Changes the linear-law normal and shear stiffness of a material [N/m].
  void set_stiffness(int material, double normal, double shear);
  const ContactLaw& law() const { return law_; }
  // Cementation bonds (empty unless a scene installs them). After installing bonds, call
  // update_time_step(): bond stiffnesses enter the critical step.
  BondSet& bonds() { return bonds_; }
  const BondSet& bonds() const { return bonds_; }
  // Bonds between boundary balls (the bonded-ball membrane), kept apart from the cementation:
  // they enter the critical step and the checkpoint like cement bonds, but no cement count,
  // output or stress measurement sees them.
  BondSet& boundary_bonds() { return boundary_bonds_; }
  const BondSet& boundary_bonds() const { return boundary_bonds_; }
  const KernelSettings& settings() const { return settings_; }
  KernelSettings& settings() { return settings_; }

  // Kernel operations (the phases of a step).
  // Rebuilds the contact lists when needed. Every spatial_sort_interval-th rebuild first puts the
  // particles in Z-order (Morton order of their cells), so that particles close in space are
  // close in memory: local indices change then, global ids never. Code that keeps particles
  // across steps must keep global ids.
  void update_neighbours();
  void compute_forces();
  // Bond forces and moments (after compute_forces(), which resets the particle forces).
  std::size_t compute_bond_forces();  // returns the bonds that failed (real-time checks)
  std::size_t compute_boundary_bond_forces();  // the same for the boundary bonds
  void integrate();
  void move_walls();
  // One full step in the order above, for tests and simple drivers.
  void step();

  // Time step.
  double time_step() const { return dt_; }
  void set_time_step(double dt);
  // PFC-style estimate: min over particles of sqrt(m/k_tran), sqrt(I/k_rot) from the tangent
  // stiffnesses of the contacts, as the last compute_forces() found them when it gathered them
  // for the step, else at the pairs' current geometry (a reference contact when a particle has
  // none, or when particles have changed since; Hertz stiffnesses taken at least at the
  // reference overlap).
  double pfc_critical_time_step() const;
  // Per-particle PFC critical steps (same order as the store).
  std::vector<double> particle_critical_steps() const;
  // Largest inertial mass factor applied by density scaling (1 without it).
  double max_inertia_scale() const { return max_inertia_scale_; }
  // Rayleigh estimate pi R sqrt(rho/G)/(0.1631 nu + 0.8766), minimum over particles; 0 for
  // laws without an elastic modulus.
  double rayleigh_time_step() const;
  // Re-evaluates the automatic step (safety * PFC estimate) unless a fixed step is set.
  void update_time_step();
  // Re-evaluates the step when its interval has elapsed or the particles changed.
  void update_time_step_if_due();

  double time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }

  // Measurements.
  std::size_t contact_count() const { return active_contacts_; }
  std::size_t wall_contact_count() const { return active_wall_contacts_; }
  std::size_t neighbour_rebuilds() const { return rebuilds_; }
  double kinetic_energy() const;
  // Sum over particles of |unbalanced force| divided by the sum of |contact force|, a
  // quasi-static measure (0 = equilibrium). Fixed and driven particles are left out.
  double unbalanced_force_ratio() const;
  const EnergyTally& energy() const { return energy_; }

  // An overlap being released (release_overlap): the force acts on the overlap minus
  // overlap * (end - step) / steps until step `end`.
  struct OverlapRelease {
    double overlap = 0.0;  // [m]
    std::uint64_t end = 0;
    std::uint32_t steps = 0;
  };
  // A contact between two particles with its history (local indices valid until rebuild). Only
  // what the force loop reads every step is here (48 bytes), since the loop streams the whole
  // list; the global ids and the overlap releases are kept beside it (pair_global_ids,
  // pair_released_part).
  struct PairContact {
    std::uint32_t i = 0, j = 0;
    Vec3 shear_force = Vec3::Zero();  // history: shear force on j [N]
    Coefficients coefficients;        // of the contact law, prepared at the rebuild
  };
  const std::vector<PairContact>& pair_list() const { return pairs_; }
  // Global ids of pair-list entry c's particles i and j.
  std::pair<GlobalId, GlobalId> pair_global_ids(std::size_t c) const { return pair_ids_[c]; }
  // The part of pair c's geometric overlap still being released at this step, zero otherwise
  // (release_overlap) [m].
  double pair_released_part(std::size_t c) const {
    if (pair_release_.empty()) return 0.0;
    const OverlapRelease& r = pair_release_[c];
    return r.overlap > 0.0 && steps_ < r.end ? r.overlap * static_cast<double>(r.end - steps_) / r.steps : 0.0;
  }
  // True while the pair and wall lists match the particles (false after add/remove until the
  // next neighbour update or force computation).
  bool contact_lists_current() const { return lists_valid_; }
  // Force on j of pair-list entry c from the last compute_forces() (zero when not touching).
  const Vec3& pair_force(std::size_t c) const { return pair_force_[c]; }
  // A particle's contact with a wall, with its history and the output of the last step.
  struct WallContact {
    std::uint32_t particle = 0;
    std::uint32_t wall = 0;  // planes first, then cylinders
    GlobalId gid = 0;
    Vec3 shear_force = Vec3::Zero();
    Coefficients coefficients;              // of the contact law, prepared at the rebuild
    Vec3 force_on_particle = Vec3::Zero();  // zero when not touching [N]
    Vec3 arm = Vec3::Zero();                // contact point minus particle centre [m]
    Vec3 torque = Vec3::Zero();
    double tangent_stiffness = 0.0, shear_stiffness = 0.0;
    double strain = 0.0, slip = 0.0, viscous = 0.0;
  };
  const std::vector<WallContact>& wall_contacts() const { return wall_contacts_; }

  // Gradual release of an overlap that exists from the start (fragments of a split grain
  // overlap inside their parent, DESIGN §3): the pair's force is computed from its overlap
  // minus an offset that falls linearly from `overlap` [m] to zero over `steps` steps, so the
  // stored elastic energy is let out over that time instead of in one step. steps = 0: no-op.
  void release_overlap(GlobalId a, GlobalId b, double overlap, std::uint32_t steps);
  // The releases still running for particle `id`: partner, offset left [m], steps left.
  struct ActiveRelease {
    GlobalId partner = 0;
    double offset = 0.0;
    std::uint32_t steps_left = 0;
  };
  std::vector<ActiveRelease> active_releases(GlobalId id) const;
  // True while any overlap release has steps left.
  bool overlap_release_running() const;

  // History lookup by global ids: the shear force on b from a [N] (zero when the pair has none).
  Vec3 shear_history(GlobalId a, GlobalId b) const;

  // Checkpoint of the whole kernel state: particles, walls, contact lists with their histories
  // and last outputs, overlap releases, bonds, time, step counters and energy tallies. A loaded
  // system continues bit-identically (same build). The contact law and the materials' other
  // properties come from the scene; the friction coefficients, which runs change, are stored.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  template <class Law>
  void compute_forces_impl(const Law&);
  // Law coefficients of the contacts of the lists, except those whose `carried` entry is set
  // (carried over by a merge; an empty vector carries none).
  template <class Law>
  void prepare_coefficients(const Law&, const std::vector<char>& carried_pairs, const std::vector<char>& carried_walls);
  void rebuild_lists();
  void sort_particles_spatially();
  // Hertz: the least tangent and shear stiffness the step assumes for each contact of the lists
  // (see particle_critical_steps), which depends only on the radii and materials fixed at the
  // rebuild.
  void compute_hertz_stiffness_floors() const;

  struct PairStiffness {
    double tangent = 0.0;  // dF_n/dU [N/m], for the critical time step
    double shear = 0.0;    // k_s [N/m]
  };
  // Energies of contacts [J] (energy accounting).
  struct PairEnergy {
    double strain = 0.0, slip = 0.0, viscous = 0.0;  // [J]
  };
  // The share of a contact for a particle of a later chunk (see compute_pair_forces).
  struct CrossingShare {
    std::uint32_t particle = 0;
    Vec3 force = Vec3::Zero();   // [N]
    Vec3 torque = Vec3::Zero();  // [N m]
    double step_translational = 0.0;  // [N/m], see contact_step_translational_
    double step_rotational = 0.0;     // [N m/rad]
  };
  // What one contact gives its particles in a step.
  struct PairOutput {
    Vec3 force_on_j = Vec3::Zero();
    Vec3 torque_i = Vec3::Zero();
    Vec3 torque_j = Vec3::Zero();
    double overlap = 0.0;           // geometric overlap [m], zero for a pair that does not overlap
    double pressing_overlap = 0.0;  // the part of it that presses (less while being released) [m]
    PairStiffness stiffness;        // the law's at the pressing overlap, zero when not pressing
    PairEnergy energy;
  };
  template <class Law, bool with_energy>
  bool evaluate_pair(std::size_t c, double dt, double beta, PairOutput& out);
  template <class Law>
  PairStiffness step_share(std::size_t c, double overlap, double pressing, PairStiffness pressing_stiffness) const;
  bool step_sums_due() const;
  template <class Law, bool energy, bool step_sums>
  PairEnergy compute_pair_forces();
  template <class Law>
  void sum_step_shares(const Law&, std::vector<double>& k_tran, std::vector<double>& k_rot) const;

  std::vector<Material> materials_;
  ContactLaw law_;
  KernelSettings settings_;
  ParticleStore particles_;
  WallSet walls_;
  HierarchicalGrid grid_;
  BondSet bonds_;
  BondSet boundary_bonds_;

  std::unordered_map<std::uint64_t, OverlapRelease> releases_;  // by pair_key
  std::vector<PairContact> pairs_;
  std::vector<std::pair<GlobalId, GlobalId>> pair_ids_;  // global ids of pairs_[c].i, .j
  // The release of each pair of pairs_ (zero overlap: none); empty when no pair of the lists
  // is being released, the common case.
  std::vector<OverlapRelease> pair_release_;
  std::vector<Vec3> pair_force_;               // force on j [N]
  // Per particle, from the sphere–sphere contacts of the last compute_forces(), the sums the
  // critical step takes (particle_critical_steps): Σ max(k_t, k_s) [N/m] and Σ k_s r_i^2
  // [N m/rad], each contact's stiffness raised to its Hertz floor. Summed in the force loop,
  // which visits every contact anyway, when the step is evaluated before the next loop
  // (step_sums_due); a separate pass over the contacts for every evaluation cost a third as
  // much as the force loop itself (docs/performance.md). Empty when that loop did not gather
  // them or the particle order has changed since.
  std::vector<double> contact_step_translational_, contact_step_rotational_;
  // Cache of compute_hertz_stiffness_floors() for pairs_ and wall_contacts_ (a sqrt and two cube
  // roots per contact, which made each evaluation of the step cost as much as a force loop).
  // An entry is NaN until computed: a rebuild carries the entries of surviving contacts over
  // (merge) or clears them all; the next evaluation of the step fills the rest.
  mutable std::vector<PairStiffness> pair_floor_, wall_floor_;
  mutable bool floors_pending_ = true;
  std::vector<std::size_t> chunk_particle_, chunk_pair_;  // per thread chunk: first particle, pair
  std::vector<std::vector<CrossingShare>> crossing_;       // per chunk
  std::vector<WallContact> wall_contacts_;
  std::vector<Vec3> reference_position_;
  std::vector<double> reference_radius_;
  std::vector<double> skin_margin_;  // a_i of the last rebuild: a particle may move a_i [m]
  std::vector<PlaneWall> wall_reference_planes_;        // wall positions at the last rebuild
  std::vector<CylinderWall> wall_reference_cylinders_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> candidate_scratch_;
  bool lists_valid_ = false;  // the lists index the current particles (none added, removed, resized)
  bool rebuild_due_ = false;  // a wall has moved past the lists' margin: rebuild at the next update
  // True while pairs_ and wall_contacts_ index the particles in their current order (no particle
  // added, removed or sorted since the rebuild): the next rebuild then carries the histories
  // over by merging the old and new lists, both sorted by index, instead of by global-id keys.
  bool lists_follow_particle_order_ = false;
  std::vector<PairContact> previous_pairs_;             // the lists being merged (rebuild_lists)
  std::vector<WallContact> previous_wall_contacts_;
  std::vector<PairStiffness> previous_pair_floor_, previous_wall_floor_;
  std::vector<char> carried_pairs_, carried_walls_;     // merge: entry kept from the old list
  bool dt_due_ = true;
  bool dt_after_forces_ = false;
  double skin_ = 0.0;

  double dt_ = 0.0;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t steps_since_dt_ = 0;
  std::size_t active_contacts_ = 0;
  std::size_t active_wall_contacts_ = 0;
  std::size_t rebuilds_ = 0;
  double max_inertia_scale_ = 1.0;
  std::vector<Vec3> pending_plane_moves_;       // wall displacements of the last move [m]
  std::vector<double> pending_cylinder_moves_;  // radius changes of the last move [m]
  EnergyTally energy_;
};

}  // namespace demfe::dem
