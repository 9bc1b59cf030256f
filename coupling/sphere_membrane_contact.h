// Contact of DEM spheres with the triangulated interface mesh of the FE membrane (DESIGN §5).
//
// Eigen only (no deal.II): the coupling hands in the current nodal positions, velocities and
// lumped masses of the interface mesh and receives the nodal contact reactions, so the contact
// can be tested and used without the FE side.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "dem/particle_store.h"
#include "dem/particle_stress.h"
#include "dem/state_archive.h"

namespace demfe::coupling {

using dem::Vec3;

// Closest point of x on triangle (a, b, c) (Ericson, Real-Time Collision Detection §5.1.5).
struct ClosestPoint {
  Vec3 point;
  std::array<double, 3> weights;  // barycentric weights of a, b, c (sum 1, each >= 0)
  enum class Region { face, edge, vertex } region;
  std::array<int, 2> local;  // vertex-local indices of the feature: edge (i,j), vertex (i,-1), face (-1,-1)
};
ClosestPoint closest_point_on_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c);

// Current state of the interface mesh (the membrane), all arrays indexed by node.
struct MembraneSurface {
  const std::vector<Vec3>* positions = nullptr;   // [m]
  const std::vector<Vec3>* velocities = nullptr;  // [m/s]
  const std::vector<double>* masses = nullptr;    // lumped nodal masses [kg]
  const std::vector<std::array<unsigned, 3>>* triangles = nullptr;  // oriented: (x2-x1)x(x3-x1) points OUT of the specimen
};

struct SphereMembraneSettings {
  double normal_stiffness = 0.0;  // penalty stiffness k [N/m], F_n = k U (required > 0)
  double shear_stiffness = 0.0;   // [N/m]; 0 means equal to normal_stiffness
  double friction = 0.0;          // Coulomb coefficient [-]
  double viscous_ratio = 0.0;     // critical damping ratio with m_eff = 1/(1/m_s + 1/m_w) [-]
  // Verlet skin of the broad phase as a fraction of the smallest particle radius [-] (the scene
  // passes Numerics/neighbour skin): each particle's candidate triangles are kept until the
  // particles and the nodes have moved, together, more than the skin. The contacts found do not
  // depend on it; 0 searches afresh every step.
  double skin_fraction = 0.0;
  // Keep the contacts of each compute (particle, arm, force on it) for the grain stresses of a
  // breakage check; off unless the scene breaks grains, so other scenes pay nothing for it.
  bool record_contacts = false;
};

// A sphere whose centre lies outside the membrane (on the outer side of its closest triangle).
class MembranePenetration : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A sphere-triangle contact found by the narrow phase of a compute, before its force.
struct MembraneContactGeometry {
  std::size_t particle;             // index in the particle store
  unsigned triangle;
  Vec3 point;                       // closest point on the triangle [m]
  std::array<double, 3> weights;    // its barycentric weights
  Vec3 normal;                      // unit, from the membrane to the sphere centre
  double distance;                  // of the centre from the point [m]
  bool frictional;                  // the particle's deepest contact, which holds its shear history
};

class SphereMembraneContact {
 public:
  explicit SphereMembraneContact(const SphereMembraneSettings& s);  // throws std::invalid_argument naming a bad setting

  // One step of length dt: finds contacts of every particle with the surface, adds contact forces
  // and torques to p.force / p.torque, and writes the nodal reactions f_i = -lambda_i F into
  // nodal_forces (resized to the node count and zeroed first). Friction history is keyed by the
  // particle's global id ("sphere, membrane"), carried across triangles and rotated into the new
  // contact plane; erased when the particle leaves contact. Throws MembranePenetration naming the
  // particle's global id and position when a sphere centre lies outside the membrane (detected for
  // centres less than r beyond the surface: checked every step, a crossing centre is caught in the
  // first step after it passes the membrane).
  void compute(dem::ParticleStore& p, const MembraneSurface& surface, double dt, std::vector<Vec3>& nodal_forces);

  std::size_t contact_count() const { return contact_count_; }         // contacts of the last compute
  std::uint64_t broad_phase_builds() const { return list_builds_; }    // candidate-list builds so far
  std::size_t candidate_count() const { return lists_.triangles.size(); }  // in the current lists, all particles
  double normal_force_sum() const { return normal_force_sum_; }        // sum of |F_n| of the last compute [N]
  double strain_energy() const { return strain_energy_; }              // sum 1/2 k U^2 + 1/2 |F_s|^2/k_s [J]
  double slip_dissipation() const { return slip_dissipation_; }        // of the last compute [J]
  // Per-node sum of contact normal force magnitudes lambda_i |F_n| of the last compute [N]
  // (for the contact-pressure output: divide by the node's tributary area).
  const std::vector<double>& nodal_normal_forces() const { return nodal_normal_forces_; }
  // Contacts of the last compute as forces on the grains (empty unless record_contacts is set).
  const std::vector<dem::BoundaryContact>& grain_contacts() const { return grain_contacts_; }

  // Checkpoint of the friction histories and the outputs of the last compute.
  void save(dem::StateWriter& out) const;
  void load(dem::StateReader& in);

 private:
  // Hashed uniform grid over the triangle boxes inflated by the largest particle radius and the
  // skin, stored as compressed buckets (bucket b holds triangles[start[b] .. start[b+1])).
  struct TriangleGrid {
    double cell = 0.0;                 // cell edge [m]
    Vec3 origin = Vec3::Zero();        // lower corner of all inflated boxes [m]
    std::uint64_t mask = 0;            // bucket count - 1 (a power of two)
    std::vector<Vec3> box_min, box_max;  // inflated triangle boxes [m]
    std::vector<std::size_t> start;
    std::vector<unsigned> triangles;
    std::vector<std::size_t> visited;  // per triangle: 1 + index of the last particle that saw it
  };
  // inflation: of the triangle boxes [m]; r_max: the largest particle radius [m].
  void build_grid(const MembraneSurface& surface, double inflation, double r_max);

  // Per particle, the triangles that lay within r + skin of its centre when the lists were
  // built (particle k: triangles[start[k] .. start[k+1]), ascending), with the state they were
  // built at. They hold every triangle within reach of the particle now while the largest
  // particle displacement plus the largest node displacement since then is at most the skin
  // (no point of a triangle has moved farther than its farthest node).
  struct CandidateLists {
    std::vector<std::size_t> start;
    std::vector<unsigned> triangles;
    std::vector<dem::GlobalId> global_id;
    std::vector<double> radius;
    std::vector<Vec3> particle_position, node_position;
    std::size_t triangle_count = 0;
    double skin = 0.0;
  };
  bool lists_hold(const dem::ParticleStore& p, const MembraneSurface& surface) const;
  void build_lists(const dem::ParticleStore& p, const MembraneSurface& surface);

  // The narrow phase on all threads: fills found_, throws MembranePenetration for the first
  // particle (in index order) whose centre has crossed the membrane.
  void find_contacts(const dem::ParticleStore& p, const MembraneSurface& surface);
  struct ThreadContacts {
    std::vector<MembraneContactGeometry> contacts;  // in particle order
    std::string penetration;                        // message of the first crossing found, or empty
  };
  std::vector<ThreadContacts> found_;

  struct History {
    Vec3 shear_force = Vec3::Zero();  // on the sphere [N]
    std::uint64_t step = 0;           // last compute that used it
  };

  SphereMembraneSettings settings_;
  TriangleGrid grid_;
  CandidateLists lists_;
  std::uint64_t list_builds_ = 0;
  std::unordered_map<dem::GlobalId, History> history_;
  std::uint64_t step_ = 0;
  std::size_t contact_count_ = 0;
  double normal_force_sum_ = 0.0;
  double strain_energy_ = 0.0;
  double slip_dissipation_ = 0.0;
  std::vector<double> nodal_normal_forces_;
  std::vector<dem::BoundaryContact> grain_contacts_;
};

}  // namespace demfe::coupling
