// Particle data in structure-of-arrays form (DESIGN §3 "Data").
//
// Every core array has one entry per particle, indexed by the local index 0..size()-1.
// Removal swaps the last particle into the freed slot, so local indices change on removal;
// global ids never change and are never reused, which is what contact and bond histories key on.
// Optional arrays (cumulative rotation, strength, generation) exist only after an effect enables
// them: a scene that does not ask for them pays neither memory nor copy time.
#pragma once

#include <cstddef>
#include <limits>
#include <unordered_map>
#include <vector>

#include "dem/types.h"

namespace demfe::dem {

class StateWriter;
class StateReader;

struct ParticleFlags {
  static constexpr std::uint32_t fixed = 1u << 0;  // velocity and spin held at zero
  // A ball of a boundary made of particles (the bonded-ball membrane), not a grain of the
  // specimen: it has no contacts with walls or with other boundary balls (bonds join those),
  // never breaks, and specimen measurements (volumes, voids ratio, stresses, coordination,
  // grading, counts) leave it out.
  static constexpr std::uint32_t boundary = 1u << 1;
  // Velocity prescribed: the particle moves with the velocity set on it, forces do not act
  // (the membrane's end loops clamped to the platens). Spin is held at zero.
  static constexpr std::uint32_t driven = 1u << 2;
};

class ParticleStore {
 public:
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();

  // Adds a solid sphere of radius r [m] and density rho [kg/m^3]; returns its local index.
  std::size_t add(const Vec3& x, double r, double rho, int material);

  // Removes the particle at local index i (the last particle moves into slot i).
  void remove(std::size_t i);

  std::size_t size() const { return radius.size(); }
  bool empty() const { return radius.empty(); }

  // Reorders the particles: the particle at local index order[k] moves to index k (order is a
  // permutation of 0..size()-1). Every array moves, the optional ones included; global ids stay.
  void reorder(const std::vector<std::size_t>& order);

  // Local index of a global id, or npos.
  std::size_t index_of(GlobalId id) const;

  // Changes the radius of particle i [m], with mass and inertia for density rho [kg/m^3]
  // (radius expansion, fragments). Any density scaling of the particle is reset.
  void set_radius(std::size_t i, double r, double rho);

  // Sets the inertial mass scale of particle i (density scaling): inertial mass = scale * mass.
  void set_inertia_scale(std::size_t i, double scale);

  // Optional arrays.
  void enable_cumulative_rotation();
  bool has_cumulative_rotation() const { return cumulative_rotation_enabled_; }
  // Breakage arrays (strength, generation, origin, octahedral shear stress). New particles get
  // strength +infinity (unbreakable until a breakage model draws one), generation 0, their own
  // id as origin and stress 0.
  void enable_breakage_arrays();
  bool has_breakage_arrays() const { return breakage_enabled_; }

  double min_radius() const;
  // Grains only (particles without ParticleFlags::boundary): is particle i a grain, how many
  // grains there are, their smallest and largest radius [m] (0 without grains).
  bool is_grain(std::size_t i) const { return !(flags[i] & ParticleFlags::boundary); }
  std::size_t grain_count() const;
  double min_grain_radius() const;
  double max_grain_radius() const;

  // Checkpoint of every array, the id counter and the enabled optional arrays (bit-exact).
  void save(StateWriter& out) const;
  void load(StateReader& in);
  double max_radius() const;

  // Core arrays (public for the hot loops; sizes are kept equal by add/remove).
  std::vector<Vec3> position;          // [m]
  std::vector<Vec3> velocity;          // [m/s], at the half step (leapfrog)
  std::vector<Vec3> angular_velocity;  // [rad/s], at the half step
  std::vector<Vec3> force;             // [N], total force of the current step
  std::vector<Vec3> torque;            // [N m]
  std::vector<double> radius;          // [m]
  std::vector<double> mass;            // [kg], physical (gravitational) mass
  std::vector<double> inertia;         // [kg m^2], physical moment of inertia 2/5 m r^2
  std::vector<double> inv_inertial_mass;     // [1/kg], includes density scaling
  std::vector<double> inv_inertial_inertia;  // [1/(kg m^2)], includes density scaling
  std::vector<int> material;
  std::vector<GlobalId> global_id;
  std::vector<std::uint32_t> flags;

  // Optional: integrated rotation vector [rad] (for shear-band pictures).
  std::vector<Vec3> cumulative_rotation;
  // Optional (breakage): strength against the octahedral shear stress [Pa]; number of splits
  // since the original grain (0 = unbroken); global id of the original grain; octahedral shear
  // stress q at the last breakage check [Pa].
  std::vector<double> strength;
  std::vector<std::uint16_t> generation;
  std::vector<GlobalId> origin;
  std::vector<double> octahedral_stress;

 private:
  GlobalId next_id_ = 0;
  std::unordered_map<GlobalId, std::size_t> index_of_id_;
  bool cumulative_rotation_enabled_ = false;
  bool breakage_enabled_ = false;
};

}  // namespace demfe::dem
