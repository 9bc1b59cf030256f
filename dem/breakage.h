// Grain crushing (DESIGN §3 "Particle breakage"): grains whose octahedral shear stress q reaches
// their strength split into 2, 3 or 4 equal fragments that overlap inside the parent.
//
// A breakage check looks at the whole sample at once (all grains over strength split in the
// same round); the load program decides when checks happen (every check interval, after each
// load step until nothing breaks). Strengths come from a GrainStrengthModel and are drawn again
// for each fragment at its own size. Time-dependent strength (creep) multiplies every strength
// by a common factor.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/particle_stress.h"
#include "dem/strength.h"
#include "dem/system.h"

namespace demfe::dem {

// Offsets of the fragment centres from the parent centre [m] (DESIGN §3), all at the distance
// a = r - r' so that each fragment touches the parent's surface from inside:
//   2: +-a on the minor principal axis;
//   3: one at +a on the major axis, two at -a/2 on it and +-(sqrt 3/2) a along the minor axis;
//   4: a square with sides along the major and minor axes, corners at (+-a, +-a)/sqrt 2.
// The offsets sum to zero, so the centre of mass stays where it was.
std::vector<Vec3> fragment_offsets(int fragments, const Vec3& major, const Vec3& minor, double a);

// Radius of each of n equal fragments with the parent's volume: r' = r n^(-1/3).
double fragment_radius(double parent_radius, int fragments);

// Replaces particle `index` by `fragments` equal spheres placed by fragment_offsets() with the
// principal directions (columns: major, intermediate, minor). Each fragment moves with the
// parent's rigid-body velocity field v + w x offset and spins with w, so mass, linear momentum
// and centre of mass are kept exactly. Fragments have generation + 1 and the parent's origin;
// their strengths are left to the caller. With release_steps > 0 the fragments' mutual overlap
// is released over that many steps (System::release_overlap); 0 lets it act at once, as in the
// reference study. A parent that is still releasing an overlap hands the rest of that release
// on to its fragments. Returns the fragments' local indices. The parent's local index is reused by
// the store (swap-remove), so indices taken before the call are stale.
std::vector<std::size_t> split_particle(System& system, std::size_t index, const Mat3& directions,
                                        int fragments, std::uint32_t release_steps = 0);

struct BreakageSettings {
  GrainStrengthModel strength;
  int fragments = 2;  // 2, 3 or 4
  std::uint32_t release_steps = 0;  // steps over which fragments' mutual overlap is released
  void validate() const;
};

// One grain that broke.
struct BreakageEvent {
  double time = 0.0;          // [s] of the clock given to check() (DEM time, or creep time)
  GlobalId parent = 0;
  GlobalId origin = 0;        // original grain the parent came from
  double diameter = 0.0;      // of the parent [m]
  double q = 0.0;             // octahedral shear stress at breakage [Pa]
  double strength = 0.0;      // effective strength at breakage [Pa]
  unsigned generation = 0;    // of the parent (0: an original grain)
};

class BreakageModel {
 public:
  BreakageModel(const BreakageSettings& settings, std::uint64_t seed);

  // Enables the particle breakage arrays and draws a strength for every grain that has none
  // (+infinity): the initial specimen, or particles added from outside.
  void assign_strengths(System& system);

  // One breakage round over the whole sample at the current contact forces (call after
  // System::compute_forces). Every grain with q >= factor * strength splits; fragments draw
  // strengths at their size. Records q of every grain in ParticleStore::octahedral_stress.
  // Bonds follow the system's BondSet::breakage_mode: `protect` keeps bonded grains whole,
  // `durable` moves each bond of a broken grain to the fragment nearest its partner, `delete`
  // lets them fail with the grain. Forces on grains from boundaries outside the kernel (the FE
  // membrane) enter the grain stresses through `boundary_contacts` (particle_stresses). Returns
  // the number of grains that broke.
  std::size_t check(System& system, double time, const std::vector<BoundaryContact>& boundary_contacts = {});

  // Creep: every strength is multiplied by this factor (t_0/t)^(1/n) (1 = no degradation).
  void set_strength_factor(double factor);
  double strength_factor() const { return strength_factor_; }

  const BreakageSettings& settings() const { return settings_; }
  // Events since the last take_events() (the scene writes them to the breakage log).
  std::vector<BreakageEvent> take_events();
  std::size_t total_breakages() const { return total_; }
  std::size_t original_grains_broken() const { return originals_broken_; }
  double original_mass_broken() const { return original_mass_broken_; }  // [kg]

  Rng& rng() { return rng_; }

  // Checkpoint of the random engine, the creep factor, pending events and the totals.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  BreakageSettings settings_;
  Rng rng_;
  double strength_factor_ = 1.0;
  std::vector<Mat3> stress_;
  std::vector<BreakageEvent> events_;
  std::size_t total_ = 0, originals_broken_ = 0;
  double original_mass_broken_ = 0.0;
};

}  // namespace demfe::dem
