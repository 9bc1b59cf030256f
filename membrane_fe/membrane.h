// Explicit dynamics of the membrane sleeve (DESIGN §4), driven step by step from outside: the
// caller adds external nodal forces (contacts), calls compute_forces(t) and advance(dt). Lumped
// mass, central difference with optional mass-proportional damping, follower (or dead) pressure,
// prescribed motion of constrained node components (the end rings follow the platens).
// Nodes are the vertices of the triangulation (vertex indices); the DoFHandler on
// FESystem<2,3>(FE_SimplexP<2,3>(1), 3) numbers them for the implicit solver and output.
#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/tria.h>

#include <array>
#include <functional>
#include <vector>

#include "membrane_fe/hinge_bending.h"
#include "membrane_fe/neo_hookean.h"
#include "membrane_fe/parameters.h"
#include "membrane_fe/sleeve.h"
#include "membrane_fe/triangle_kernel.h"

namespace demfe::membrane_fe {

// Energy account at the time of the last force evaluation. For an undamped run with stationary
// constrained nodes, kinetic + elastic - pressure_work - external_work is conserved to O(dt^2).
struct MembraneEnergy {
  double time = 0.0;
  double kinetic = 0.0;        // (1/2) sum m v^2 with the on-step velocity (v- + v+)/2 [J]
  double elastic = 0.0;        // sum A0 H W(C) plus the hinge bending energy [J]
  double bending = 0.0;        // the hinge bending energy alone (zero without bending) [J]
  double pressure_work = 0.0;  // trapezoidal sum of the pressure forces times displacement [J]
  double external_work = 0.0;  // the same for the external nodal forces [J]
  double damping_work = 0.0;   // work of the damping forces -alpha m v, midpoint rule (<= 0) [J]
};

// Everything that changes while the membrane runs (for checkpoints): restoring it with
// Membrane::set_state continues the dynamics exactly where state() was taken.
struct MembraneRunState {
  std::vector<dealii::Point<3>> positions;
  std::vector<dealii::Tensor<1, 3>> velocities, forces, pressure_forces, external_forces, prescribed_velocities;
  std::vector<dealii::Tensor<1, 3>> last_pressure_forces, last_external_forces, last_increment;
  bool have_last_step = false;
  MembraneEnergy energy;
  double min_area_ratio = 1.0;
  unsigned int inverted_triangles = 0;
  std::vector<double> hoop_growth;  // per triangle (relieve_hoop_tension); empty: none
  std::vector<double> pressure_corrections;  // per triangle corner, 3 t + a (correct_pressure_for_*) [Pa]; empty: none
};

class Membrane {
 public:
  // Builds the membrane on a copy of `reference`: a sleeve as made by make_sleeve (boundary ids
  // bottom_ring_id and top_ring_id on its two rings) or a closed surface without boundary (a
  // balloon, make_balloon). Validates `parameters`.
  Membrane(const dealii::Triangulation<2, 3>& reference, const MembraneParameters& parameters);

  const MembraneParameters& parameters() const { return parameters_; }
  const NeoHookeanMembrane& material() const { return material_; }
  const dealii::Triangulation<2, 3>& triangulation() const { return triangulation_; }
  const dealii::DoFHandler<2, 3>& dof_handler() const { return dof_handler_; }
  // Global DoF index of component c of node n.
  dealii::types::global_dof_index dof(unsigned int node, unsigned int component) const {
    return node_dofs_[node][component];
  }

  unsigned int n_nodes() const { return static_cast<unsigned int>(positions_.size()); }
  const std::vector<std::array<unsigned int, 3>>& triangles() const { return mesh_.triangles; }
  const std::vector<TriangleReference>& triangle_references() const { return references_; }
  // Bending hinges on the interior edges (empty unless bending is discrete hinge).
  const std::vector<Hinge>& hinges() const { return hinges_; }
  // Ring 0 is the bottom ring, ring 1 the top ring (ordered as enclosed_volume expects).
  const std::vector<unsigned int>& ring_nodes(unsigned int ring) const;

  const std::vector<dealii::Point<3>>& reference_positions() const { return mesh_.nodes; }
  const std::vector<dealii::Point<3>>& positions() const { return positions_; }
  // Velocities at the half step t + dt/2 after advance(dt) (central difference).
  const std::vector<dealii::Tensor<1, 3>>& velocities() const { return velocities_; }
  const std::vector<double>& nodal_masses() const { return masses_; }
  // Total nodal forces of the last compute_forces (internal + pressure + external) [N].
  const std::vector<dealii::Tensor<1, 3>>& forces() const { return forces_; }
  // External forces added for the coming step (cleared by each step) [N].
  const std::vector<dealii::Tensor<1, 3>>& external_forces() const { return external_forces_; }
  // External forces that acted in the last step (those added so far before the first step) [N]:
  // what the output shows, as it is written between steps.
  const std::vector<dealii::Tensor<1, 3>>& last_step_external_forces() const {
    return have_last_step_ ? last_external_forces_ : external_forces_;
  }

  // Overwrites the state (initial conditions, or the result of a quasi-static solve).
  void set_positions(const std::vector<dealii::Point<3>>& positions);
  void set_velocities(const std::vector<dealii::Tensor<1, 3>>& velocities);

  // Hoop-tension relief of a sleeve (the reference study expanded a row of membrane balls by
  // 0.5 % when its mean bond stretch exceeded 1 %): triangles are grouped in bands of reference
  // height `band_height` by their centroid; a band whose mean hoop stretch |F e_theta| exceeds
  // 1 + threshold grows its reference circumferentially, g -> g (1 + increment). The elastic
  // deformation is then F G^-1 with G = I + (g - 1) e_theta e_theta^T in the triangle's
  // reference plane (and A0 -> g A0), so the band's hoop tension falls while its bridging over
  // the voids, a local stretch, stays. Returns the number of bands grown. Sleeves only.
  unsigned int relieve_hoop_tension(double threshold, double increment, double band_height);
  // The same relief judged by the band's hoop tension instead of its stretch: a band grows when
  // its mean hoop tension T = h e.sigma.e [N/m] (h the current thickness, sigma = F S F^T the
  // Cauchy stress, e the hoop direction in the triangle's plane; weighted by the current areas)
  // exceeds tolerance p r, r the band's mean radius and p the pressure [Pa]. T/r is what the
  // band's hoop tension adds to the radial stress it puts on the specimen (a cylinder's
  // equilibrium, p_radial = p + T/r), so the relief bounds that excess by tolerance p. The
  // band-mean stretch misses it where a band is partly slack (crumpled triangles pull the mean
  // down while the taut ones carry the ring's tension). No band grows when p <= 0.
  unsigned int relieve_hoop_tension_by_force(double tolerance, double increment, double band_height, double pressure);
  // Circumferential growth factor g of each triangle (1 until relieved).
  const std::vector<double>& hoop_growth() const { return hoop_growth_; }
  // Membrane correction of the cell pressure: every triangle of a band (as above) gets the
  // correction I/P [Pa] of its band, I the inward radial resultant of the band's internal forces
  // and P its area projected on the radial directions (for a smooth sleeve I/P = T/r, T the hoop
  // tension and r the radius), and compute_forces loads it with max(0, p - I/P) instead of the
  // cell pressure p. The grains then carry p P rather than p P + I: the sleeve's own hoop tension
  // is taken out of the loading, as a laboratory membrane correction takes it out of sigma3
  // afterwards, while the sleeve keeps its stiffness and its bridging of the voids. Returns the
  // largest correction [Pa]. Sleeves only.
  double correct_pressure_for_hoop_tension(double band_height);
  // The same correction for all the sleeve's tension on the specimen between the platen faces,
  // the nodes whose current height lies in [z_low, z_high]. Each band first gets its own hoop
  // part, as above. Over the nodes between the faces, I [N] is the inward radial resultant of all
  // the internal forces on them (every triangle and hinge that shares one), P [m^2] that of a unit
  // pressure, and H [N] what the band corrections take out there; the rest, (I - H)/P, goes on
  // every corner between the faces, and the corners outside them get none. Inside the faces a
  // triangle's forces cancel but for the hoop, so I - H is the pull of the triangles that cross
  // the faces: the sleeve's spans from the platens' edges to the specimen's corners, inward on a
  // bulged specimen, outward on one that has shrunk from its clamped rings; it includes the
  // meridional tension over a bulge. In equilibrium the grains between the faces then carry
  // exactly p P, as a laboratory membrane correction takes one value off sigma3 for the whole
  // specimen. Corrections may be negative; compute_forces keeps each corner's load within
  // [0, 2p]. Returns the largest correction in magnitude [Pa]. Sleeves only.
  double correct_pressure_for_membrane_tension(double band_height, double z_low, double z_high);
  // The pressure correction of each triangle corner, 3 t + a [Pa] (empty until the first
  // correction): the corner's node takes its share of the triangle's pressure load at p less it.
  const std::vector<double>& pressure_corrections() const { return pressure_corrections_; }
  // The pressure on triangle t at time `time` [Pa]: the cell pressure less its correction (the
  // mean over its corners).
  double triangle_pressure(unsigned int t, double time) const;

  // Unilateral support by a rigid body the membrane cannot enter (a platen): after advance(),
  // puts node `node` back at height z with vertical velocity vz; the step's position increment
  // follows, so the energy bookkeeping sees the move.
  void support_node_at_height(unsigned int node, double z, double vz);
  // The same for a platen's side, a cylinder of radius `radius` about the z axis: puts node `node`
  // back on it along its radial direction and removes the inward radial velocity.
  void support_node_at_radius(unsigned int node, double radius);

  // The running state, and its restoration (same mesh and parameters; throws
  // std::invalid_argument when the node count differs).
  MembraneRunState state() const;
  void set_state(const MembraneRunState& state);

  // Pressure difference across the membrane, outside minus inside [Pa], as a function of time:
  // positive pushes the membrane into the enclosed volume (cell pressure), negative inflates.
  void set_pressure(std::function<double(double)> pressure_of_time);
  double pressure(double time) const { return pressure_ ? pressure_(time) : 0.0; }

  // Prescribed motion: a constrained component moves with its prescribed velocity and ignores
  // forces. clamp_ring constrains all three components of a ring's nodes (an o-ring on a platen);
  // set_ring_velocity sets the prescribed velocity of the constrained components of a ring.
  void constrain(unsigned int node, unsigned int component, double velocity = 0.0);
  void clamp_ring(unsigned int ring);
  void set_ring_velocity(unsigned int ring, const dealii::Tensor<1, 3>& velocity);
  bool is_constrained(unsigned int node, unsigned int component) const { return constrained_[node][component]; }

  // External nodal forces act for the next compute_forces only: advance() clears them.
  void add_external_force(unsigned int node, const dealii::Tensor<1, 3>& force);
  void clear_external_forces();

  // Internal (membrane and bending), pressure and external nodal forces at the current positions
  // and time t. Throws
  // std::runtime_error if a triangle has collapsed (area ratio below 1e-6).
  void compute_forces(double time);
  // Central difference over dt from the forces of the last compute_forces: with mass-proportional
  // damping alpha, v+ = ((1 - alpha dt/2) v- + dt f/m) / (1 + alpha dt/2), x += dt v+.
  void advance(double dt);
  // compute_forces(time) then advance(dt).
  void step(double time, double dt);

  // Stable step of the undamped central difference, 2/omega_max, with omega_max bounded by the
  // largest element eigenvalue of K_e/m_e (Irons-Flanagan bound; K_e the element tangent at the
  // current positions of the elastic law, m_e the element's share of the lumped mass). The
  // damping term enters as alpha m (v- + v+)/2, so the modal recurrence (1 + a) z^2 - (2 - w) z +
  // (1 - a), a = alpha dt/2, w = omega^2 dt^2, is stable for w < 4 whatever alpha: damping does
  // not shorten the step. Not reduced by a safety factor.
  double stable_time_step() const;

  // Volume enclosed by the sleeve closed by flat caps on its rings, and its rate with the
  // current velocities.
  double enclosed_volume() const;
  double volume_rate() const;
  // dV/dx of enclosed_volume for each node [m^2].
  std::vector<dealii::Tensor<1, 3>> volume_gradient() const;

  const MembraneEnergy& energy() const { return energy_; }
  double elastic_energy() const;
  // Smallest ratio of current to reference triangle area in the last compute_forces.
  double min_area_ratio() const { return min_area_ratio_; }
  // Triangles whose current normal points away from those of their edge neighbours in the last
  // compute_forces (folded over: a stability guard stops the run).
  unsigned int inverted_triangles() const { return inverted_triangles_; }
  // Index of the first of them (meaningful when inverted_triangles() > 0).
  unsigned int first_inverted_triangle() const { return first_inverted_triangle_; }

  // Node positions of triangle t as the columns of a matrix.
  TriangleNodes triangle_positions(unsigned int t) const;
  TriangleNodes reference_triangle_positions(unsigned int t) const;
  // Node positions of a hinge as columns (a, b, c, d).
  HingeNodes hinge_positions(const Hinge& hinge) const;

 private:
  void check_node(unsigned int node, const char* what) const;

  MembraneParameters parameters_;
  NeoHookeanMembrane material_;
  dealii::Triangulation<2, 3> triangulation_;
  dealii::FESystem<2, 3> fe_;
  dealii::DoFHandler<2, 3> dof_handler_;
  std::vector<std::array<dealii::types::global_dof_index, 3>> node_dofs_;
  SurfaceMesh mesh_;
  std::vector<TriangleReference> references_;
  // Hoop relief: the references as built, each triangle's unit hoop direction in its reference
  // frame, and its growth factor (references_ = grown copies).
  std::vector<TriangleReference> built_references_;
  std::vector<Eigen::Vector2d> hoop_directions_;
  std::vector<double> hoop_growth_;
  void compute_hoop_directions();
  // Band index of every triangle (reference centroid height over band_height) and the band count.
  std::vector<unsigned int> hoop_bands(double band_height, unsigned int& band_count) const;
  std::vector<double> pressure_corrections_;
  // The internal forces of triangle t at positions x, and those of a unit pressure on it (on x,
  // or on the reference for a dead load): what the pressure corrections weigh.
  void internal_and_unit_pressure_forces(unsigned int t, const TriangleNodes& x, TriangleForces& internal,
                                         TriangleForces& unit_pressure) const;
  // The cell pressure p [Pa] less the correction of corner a of triangle t, within [0, 2p] (p
  // itself when none or p <= 0).
  double corrected_pressure(unsigned int t, int a, double p) const;
  // Grows the reference of every triangle of a band marked in `grow`; returns the bands grown.
  unsigned int grow_bands(const std::vector<unsigned int>& band, const std::vector<bool>& grow, double increment);
  void grow_reference(unsigned int triangle);
  // With wrinkling, per triangle the largest eigenvalue [N/m] of the elastic law's stiffness at
  // the reference shape: stable_time_step's bound for a slack triangle. It changes only when the
  // reference grows, so it is computed then (and at construction), not at every step check.
  std::vector<double> reference_stiffness_bound_;
  double reference_stiffness_bound(unsigned int triangle) const;
  std::vector<Hinge> hinges_;
  std::vector<std::array<unsigned int, 3>> triangle_neighbours_;  // across each shared edge, the first
  std::vector<unsigned char> neighbour_counts_;                    // neighbour_counts_[t] of them
  std::vector<Eigen::Vector3d> current_normals_;              // unit, from the last compute_forces
  // Per triangle, from the last compute_forces: corner forces of the elastic law and of the
  // cell pressure (loaded: the pressure is not zero on it), energy, area ratio.
  std::vector<TriangleForces> element_forces_, element_pressure_forces_;
  std::vector<double> element_energy_, element_area_ratio_;
  std::vector<char> element_loaded_;  // char, not bool: written from several threads
  // The corners 3 t + a of node n, ascending: node_corners_[node_corner_start_[n] .. [n + 1]).
  std::vector<std::size_t> node_corner_start_, node_corners_;
  std::vector<double> masses_;
  std::vector<dealii::Point<3>> positions_;
  std::vector<dealii::Tensor<1, 3>> velocities_;
  std::vector<dealii::Tensor<1, 3>> forces_;
  std::vector<dealii::Tensor<1, 3>> pressure_forces_;
  std::vector<dealii::Tensor<1, 3>> external_forces_;
  std::vector<std::array<bool, 3>> constrained_;
  std::vector<dealii::Tensor<1, 3>> prescribed_velocities_;
  std::function<double(double)> pressure_;

  // Work bookkeeping: the forces at the start of the last step and its displacement increment.
  std::vector<dealii::Tensor<1, 3>> last_pressure_forces_, last_external_forces_, last_increment_;
  bool have_last_step_ = false;
  MembraneEnergy energy_;
  double min_area_ratio_ = 1.0;
  unsigned int inverted_triangles_ = 0, first_inverted_triangle_ = 0;
};

}  // namespace demfe::membrane_fe
