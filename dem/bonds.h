// Cementation bonds between grains (DESIGN §3 "Bonds").
//
// Parallel bond (Potyondy & Cundall 2004, "A bonded-particle model for rock", IJRMMS 41): a disc
// of cement of radius R̄ between two grains, acting in parallel with their contact law, with
//   A = pi R̄^2,  I = pi R̄^4 / 4,  J = pi R̄^4 / 2
// and forces and moments that grow incrementally with the relative motion of the grains:
//   dF_n = k̄_n A du_n,   dF_s = -k̄_s A dU_s,   dM_n = -k̄_s J dθ_n,   dM_s = -k̄_n I dθ_s
// (k̄ stiffness per area [Pa/m]). It breaks when the largest tensile or shear stress on its
// rim reaches the strength:
//   σ_max = F_n/A + |M_s| R̄/I >= σ̄_c      τ_max = |F_s|/A + |M_n| R̄/J >= τ̄_c
// (F_n > 0 in tension here). A contact bond is a point bond: stiffnesses in N/m, strengths in
// N, no moments (used by the bonded-ball membrane). Bonds may join grains that do not touch;
// they carry no load when installed.
//
// Bonds are keyed by the grains' global ids, so they survive particle removal and reordering.
// The per-step force loop is parallel over bonds into per-bond slots and gathered in bond
// order, so the result does not depend on the number of threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/particle_store.h"
#include "dem/strength.h"
#include "dem/types.h"

namespace demfe::dem {

enum class BondKind { parallel, contact };

// How a bond failed (0 = still intact).
enum class BondFailure : std::uint8_t {
  intact = 0,
  tension = 1,        // σ_max reached the normal strength
  shear = 2,          // τ_max reached the shear strength
  grain_breakage = 3, // a bonded grain broke (mode `delete`) or was removed
};
std::string to_string(BondFailure failure);

// What happens to a grain's bonds when the grain breaks (DESIGN §3).
enum class BondBreakageMode {
  delete_bonds,  // a breaking grain's bonds vanish
  durable,       // the fragments are re-bonded to the former partners with the same properties
  protect,       // a grain cannot break while any intact bond is attached to it
};
// Parses "delete", "durable", "protect"; throws std::invalid_argument naming the value.
BondBreakageMode bond_breakage_mode_from_string(const std::string& name);
std::string to_string(BondBreakageMode mode);

// Constants of one bond. Parallel: radius [m], stiffnesses per area [Pa/m], strengths [Pa].
// Contact: radius 0, stiffnesses [N/m], strengths [N].
struct BondProperties {
  BondKind kind = BondKind::parallel;
  double radius = 0.0;
  double normal_stiffness = 0.0;
  double shear_stiffness = 0.0;
  double normal_strength = 0.0;
  double shear_strength = 0.0;
  double area() const;     // A [m^2] (1 for a contact bond: forces are its stresses)
  double bending() const;  // I [m^4] (0 for a contact bond)
  double polar() const;    // J [m^4] (0 for a contact bond)
};

struct Bond {
  GlobalId a = 0, b = 0;
  BondProperties properties;
  // State, as acting on grain b (grain a receives the opposite):
  double normal_force = 0.0;              // F_n [N], tension positive
  Vec3 shear_force = Vec3::Zero();        // F_s [N], in the bond plane
  double twist_moment = 0.0;              // M_n [N m] about the normal
  Vec3 bending_moment = Vec3::Zero();     // M_s [N m], in the bond plane
  Vec3 normal = Vec3::Zero();             // unit normal a -> b at the last step
  // Rim stresses of the last step: σ_max, τ_max [Pa] (parallel) or F_n, |F_s| [N] (contact).
  double sigma_max = 0.0, tau_max = 0.0;
  // Cached local indices (checked against the global ids every step).
  std::uint32_t ia = 0, ib = 0;
};

// A bond that failed, kept for the output (VTU lines with intact = 0, broken-bond log).
struct BrokenBond {
  Bond bond;                     // its last state
  BondFailure failure = BondFailure::tension;
  double time = 0.0;             // [s]
  Vec3 xa = Vec3::Zero(), xb = Vec3::Zero();  // grain centres when it failed [m]
};

// How bonds are made at installation: the radius rule, stiffnesses and strength distributions.
struct BondRecipe {
  BondKind kind = BondKind::parallel;
  double diameter = 0.0;           // > 0: fixed bond diameter [m] (parallel)
  double radius_multiplier = 1.0;  // else R̄ = multiplier * min(R_a, R_b) [-] (parallel)
  double normal_stiffness = 0.0;   // [Pa/m] parallel, [N/m] contact
  double shear_stiffness = 0.0;    // [Pa/m] parallel, [N/m] contact
  double normal_strength = 0.0;    // mean [Pa] parallel, [N] contact
  double shear_strength = 0.0;     // mean [Pa] parallel, [N] contact
  StrengthDistribution distribution{StrengthDistributionKind::single};
  // Throws std::invalid_argument naming the bad value.
  void validate() const;
  // Properties of a new bond between grains of radii ra, rb [m], strengths drawn from rng.
  BondProperties make(double ra, double rb, Rng& rng) const;
};

struct BondInstallReport {
  std::size_t bonds = 0;             // installed
  double gap = 0.0;                  // surface gap within which grains were bonded [m]
  double mean_per_particle = 0.0;    // 2 bonds / particles [-]
  double unbonded_fraction = 0.0;    // particles without any bond [-]
};

class BondSet {
 public:
  bool empty() const { return bonds_.empty(); }
  std::size_t size() const { return bonds_.size(); }  // intact bonds
  const std::vector<Bond>& bonds() const { return bonds_; }
  const std::vector<BrokenBond>& broken() const { return broken_; }
  // Initial normal strengths of every bond installed (for the strength histograms).
  const std::vector<double>& installed_normal_strengths() const { return installed_strengths_; }

  // Settings: real-time break checks (every step) or only at breakage rounds; mode with grains.
  bool real_time_checks = true;
  // Normal stiffness in compression as a fraction of k_n [-]: 1 for cement; below 1 a bond
  // shortens more easily than it stretches, elastically (no memory: it unloads along the same
  // line), the wrinkling of a membrane of bonded balls.
  double compression_stiffness_factor = 1.0;
  BondBreakageMode breakage_mode = BondBreakageMode::delete_bonds;

  // Adds one bond between the grains with global ids a and b (a != b); its state starts unloaded.
  void add(const ParticleStore& p, GlobalId a, GlobalId b, const BondProperties& properties);

  // Bonds every pair whose surfaces are within `gap` [m] (0: touching or overlapping grains,
  // i.e. at the existing contacts), with properties from the recipe. Pairs already bonded are
  // skipped. Pairs are taken in sorted order of local indices, so a seed gives the same bonds.
  BondInstallReport install_within_gap(const ParticleStore& p, double gap, const BondRecipe& recipe, Rng& rng);
  // The surface gap [m] that bonds a mean of `target` bonds per particle (2 bonds / particles):
  // the candidate gaps are sorted and the gap at the wanted count taken, so the target is met
  // up to ties. Throws std::invalid_argument when the target exceeds what a gap of `max_gap`
  // [m] can reach.
  static double gap_for_mean_bonds(const ParticleStore& p, double target, double max_gap);

  // Forces and moments of all intact bonds for a step of length dt [s] from the grains'
  // velocities at the half step, added to the particles' force and torque. With real-time
  // checks, bonds reaching their strength fail in this step (their load is not applied).
  // Returns the number of bonds that failed.
  std::size_t compute(ParticleStore& p, double dt, double time);
  // Breakage round: every bond whose last rim stresses reached its strength fails now.
  std::size_t check(const ParticleStore& p, double time);

  // Number of intact bonds attached to each particle (store order).
  std::vector<std::uint32_t> bonds_per_particle(const ParticleStore& p) const;
  // Indices (into bonds()) of the intact bonds attached to grain id.
  std::vector<std::size_t> bonds_of(GlobalId id) const;
  // The bond's rest length grows by delta [m] (its grains grew: the membrane's hoop-tension
  // relief): the normal force drops by k_n A delta (F_n = k_n A (stretch), tension positive;
  // beta k_n A in compression).
  void lengthen(std::size_t k, double delta);
  // Removes intact bond k, logging it as failed.
  void fail(std::size_t k, BondFailure failure, const ParticleStore& p, double time);
  // Re-bonds bond k: its end at grain old_id moves to grain new_id (a fragment of old_id), with
  // the same properties and an unloaded state (bond-breakage mode `durable`).
  void reattach(std::size_t k, GlobalId old_id, GlobalId new_id, const ParticleStore& p);

  // Elastic energy stored in the intact bonds [J]: F_n^2/2k_nA (k_n times the compression
  // stiffness factor when F_n < 0) + |F_s|^2/2k_sA + M_n^2/2k_sJ + |M_s|^2/2k_nI.
  double strain_energy() const;
  // Cumulative elastic energy lost with failed bonds [J].
  double released_energy() const { return released_energy_; }

  // Translational and rotational stiffness a bond adds to each of its grains for the critical
  // time step: max(k_n A, k_s A) and k_s A R^2 + max(k_n I, k_s J).
  static double translational_stiffness(const Bond& b);
  static double rotational_stiffness(const Bond& b, double grain_radius);

  // Contact point of bond k between the grain centres (middle of the gap or overlap) [m] and
  // the force on grain b [N], from the last compute().
  Vec3 contact_point(const ParticleStore& p, std::size_t k) const;
  Vec3 force_on_b(std::size_t k) const;
  // Calls f(ia, ib, contact point, force on b) for every intact bond whose grains exist, with
  // the local indices of its grains (the loads other measurements add up).
  template <class F>
  void for_each_load(const ParticleStore& p, F&& f) const {
    for (std::size_t k = 0; k < bonds_.size(); ++k) {
      std::size_t ia, ib;
      if (!grain_indices(p, bonds_[k], ia, ib)) continue;
      f(ia, ib, contact_point(p, k), force_out_[k]);
    }
  }
  // Local indices of a bond's grains: the cached ones while they still hold its global ids,
  // else looked up. False when a grain no longer exists.
  static bool grain_indices(const ParticleStore& p, const Bond& b, std::size_t& ia, std::size_t& ib);

  // Refreshes the cached local indices after particles were added, removed or reordered;
  // bonds whose grains no longer exist fail as grain_breakage. compute() does this itself.
  void resolve_indices(const ParticleStore& p, double time);

  std::size_t failed_count() const { return broken_.size(); }

  // Checkpoint of the bonds, the failed bonds and the last outputs (bit-exact).
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  double stored_energy(const Bond& b) const;
  bool over_strength(const Bond& b) const;
  void fail_marked(const ParticleStore& p, double time, std::vector<BondFailure>& marks);

  std::vector<Bond> bonds_;
  std::vector<BrokenBond> broken_;
  std::vector<double> installed_strengths_;
  std::vector<Vec3> force_out_, torque_a_, torque_b_;  // per bond, last compute()
  std::vector<BondFailure> marks_;
  double released_energy_ = 0.0;
};

}  // namespace demfe::dem
