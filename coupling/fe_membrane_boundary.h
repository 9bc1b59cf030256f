// The finite-element membrane as the lateral boundary of a DEM specimen (DESIGN §5): owns the
// deal.II membrane (membrane_fe::Membrane) and the sphere–membrane contact, and exchanges
// positions, velocities and forces between them every step.
//
// Per step, in the scene's phases:
//   membrane_contact      contact(particles, dt): node state -> contact; forces on grains and
//                         nodal reactions -> membrane external forces
//   membrane_forces       forces(t): internal forces and the follower cell pressure
//   membrane_integration  advance(dt): central difference; the end rings follow the platens
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "coupling/load_program.h"
#include "coupling/sphere_membrane_contact.h"
#include "dem/particle_store.h"
#include "membrane_fe/membrane.h"
#include "membrane_fe/output.h"
#include "membrane_fe/parameters.h"

namespace demfe::coupling {

class FeMembraneBoundary : public LateralBoundary {
 public:
  // A sleeve of the given radius about a specimen between the platen faces at z_bottom and z_top
  // [m]. With FE membrane/extra length > 0 the sleeve reaches `overlap` = extra length (z_top -
  // z_bottom)/2 beyond each face, along the platen's side; its rings are clamped there (o-rings)
  // and move with the platens.
  FeMembraneBoundary(const membrane_fe::MembraneParameters& membrane, const SphereMembraneSettings& contact,
                     double radius, double z_bottom, double z_top);

  void set_cell_pressure(std::function<double(double)> pressure_of_time) override;
  void contact(dem::ParticleStore& particles, double dt);
  void forces(double time);
  void advance(double dt);
  // Ring velocities: bottom ring with the bottom platen, top ring with the top platen [m/s]. With
  // FE membrane/axial motion = affine, once shear has begun, every other node's axial velocity
  // follows the platens' affine field at its height, v_b + (v_t - v_b) s,
  // s = (z - z_b)/(z_t - z_b) clamped to [0, 1] (the sleeve along a platen's side moves with
  // that platen).
  void follow_platens(double bottom_velocity_z, double top_velocity_z) override;
  // With axial motion = affine: constrains the free nodes' axial motion from now on. In
  // consolidation the sleeve stays free to settle into the surface voids and along the platen
  // edges (held to the platens' field from the start, it keeps the draping's axial tension and
  // carries part of the pressure to the platens: sigma3 on the grains -2.6 % in the 1 MPa short
  // case).
  void begin_shear() override;

  // Hoop-tension relief when the scene asks for it and `step` is a multiple of the relief
  // interval, in bands one element high, judged by the hoop stretch (FE membrane/hoop relief
  // stretch > 0, Membrane::relieve_hoop_tension) or by the hoop tension against the cell pressure
  // at `time` (hoop relief tension > 0, Membrane::relieve_hoop_tension_by_force); then, with
  // FE membrane/pressure correction = hoop tension, each band's pressure correction I/P
  // (Membrane::correct_pressure_for_hoop_tension). Returns the number of bands grown.
  unsigned int relieve_hoop_tension(std::uint64_t step, double time);
  // Largest circumferential growth factor of the sleeve's reference [-].
  double max_hoop_growth() const;

  // Stable step of the membrane (no safety factor) and of a node pressed by one contact spring
  // sqrt(m_node/k) (PFC-style bound for the penalty contact) [s].
  double stable_time_step() const;
  double contact_time_step() const;

  // Volume of the specimen [m^3]: the volume the sleeve encloses between its rings less the two
  // platen ends within it (the ring polygon's area times the overlap, as the sleeve lies on the
  // platens' sides there).
  double volume() const override;
  // Radial stress the grains exert on the membrane: radial components of the contact reactions
  // on the nodes over the current lateral area 2 pi r_mean l, r_mean = sqrt(V/(pi l)) [Pa].
  double measured_radial_stress(double height) const override;
  std::size_t contact_count() const { return contact_.contact_count(); }
  // The last step's contacts as forces on the grains (with SphereMembraneSettings::record_contacts).
  const std::vector<dem::BoundaryContact>& grain_contacts() const { return contact_.grain_contacts(); }
  double min_area_ratio() const { return membrane_->min_area_ratio(); }
  unsigned int inverted_triangles() const { return membrane_->inverted_triangles(); }
  // Centroid of the first inverted triangle [m] (where the guard reports the fold).
  Vec3 inverted_triangle_centroid() const;
  unsigned int node_count() const { return membrane_->n_nodes(); }
  const std::vector<dealii::Point<3>>& node_positions() const { return membrane_->positions(); }
  std::size_t triangle_count() const { return membrane_->triangles().size(); }

  // Writes the next file of the membrane series (membrane.pvd in `directory`).
  void write_output(const std::string& directory, double time);

  // Checkpoint of the membrane's running state, the contact histories and the output series.
  void save(dem::StateWriter& out) const;
  void load(dem::StateReader& in);

 private:
  std::unique_ptr<membrane_fe::Membrane> membrane_;
  SphereMembraneContact contact_;
  double contact_stiffness_;
  double radius_;                    // specimen (and platen) radius [m]
  double overlap_ = 0.0;             // length of sleeve along each platen's side [m]
  // Current heights of the bottom and top platen faces, from the clamped rings [m].
  std::pair<double, double> face_heights() const;
  bool affine_axial_motion_ = false;  // the scene asks for it
  bool axial_motion_prescribed_ = false;  // and shear has begun
  std::array<double, 2> ring_area_{};  // area of the bottom and top ring polygons [m^2]
  double relief_band_height_ = 0.0;  // [m]
  std::vector<Vec3> positions_, velocities_, nodal_forces_;
  std::vector<double> masses_;
  std::vector<std::array<unsigned, 3>> triangles_;
  std::unique_ptr<membrane_fe::MembraneOutput> output_;
  std::string output_directory_;
  std::vector<std::pair<double, std::string>> resumed_records_;  // series of a resumed run
};

}  // namespace demfe::coupling
