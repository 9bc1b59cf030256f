// The bonded-ball membrane of the reference study (THESIS_REFERENCE §A): the second lateral
// boundary of the triaxial test (Container/lateral boundary = bonded-ball membrane).
//
// Geometry. Rings ("rows") of n balls of diameter d_b (2/3 of the smallest grain diameter by
// default) around the specimen, in a hexagonal arrangement: the balls of a row touch on a
// circle of radius R_c = d_b / (2 sin(pi/n)), n the smallest count with R_c >= R_0 + d_b/2 (the
// balls clear the grains made in the cylinder of radius R_0); successive rows are turned by
// pi/n and about d_b sqrt(3)/2 apart: exactly (H + d_b)/m for the nearest whole m, so that the
// last clamped row at each end touches the platen's face from outside. The rows span the
// specimen height H plus `extension` H, half below the bottom platen and half above the top
// one. Each ball is joined by contact bonds (dem/bonds.h) to its two neighbours in its row and
// to the two nearest balls of each adjacent row.
//
// Balls are DEM particles flagged ParticleFlags::boundary: they touch grains (frictionless
// by default, the reference study's membrane) but no wall and no other membrane ball, never
// break and stay out of every specimen measurement. The rows beyond the platen faces are the
// membrane's end loops, clamped to their platen (the o-rings): they move with it
// (ParticleFlags::driven) and carry no pressure. None of them reaches past a platen's face,
// where it would hold grains like a ledge.
//
// Cell pressure (the reference study's scheme). Row j has n balls of radius r_b, a polygon
// through their centres of perimeter L_j and area A_j, and mean height z_j. The membrane's inner
// surface, which holds the specimen, is that polygon offset inwards by r_b: perimeter
// L_in = L - 2 pi r_b, area A_in = A - L r_b + pi r_b^2. On each free row
//   horizontal force per ball  f_h = sigma3 L_in,j t_j / n,   t_j = (z_{j+1} - z_{j-1}) / 2
//     (the band halfway to the neighbouring rows, within the platens),
//     along the membrane normal at the ball, which bisects its neighbours: z x (x_{i+1} - x_{i-1});
//   vertical force per ball    f_z = sigma3 (A_in,j+1 - A_in,j-1) / (2 n),
//     the axial part of the pressure on a sloping (bulged) membrane: p d(pi r^2) over the band.
// So the pressure acts on the specimen's lateral area, sum L_in t = 2 pi R_in H for a cylinder.
// Hoop-tension relief: every `hoop_relief_interval` steps, a free row whose mean in-row bond
// stretch |x_{i+1} - x_i| - r_i - r_{i+1} exceeds `hoop_relief_stretch` of its ball radius has
// its balls enlarged by `hoop_relief_expansion`; the bonds' rest lengths grow with them
// (BondSet::lengthen), so the relief takes the stretch out of the bonds, as in the reference
// study where gaps between stretched balls would let grains through.
//
// Wrinkling (our addition, `wrinkling`, off in the reference study): a rubber membrane buckles
// rather than carries compression in its plane (the FE membrane's tension field). A ring of
// bonded balls shortened by the specimen's radial strain eps_r would carry about 1.15 eps_r of
// the pressure in hoop compression (at the automatic bond stiffness sigma3 R_0), which the grains
// then do not feel. With wrinkling each bond carries at most the compression of a shortening of
// hoop_relief_stretch r_b, the mirror of the tension the relief allows; the balls of a wrinkled
// ring overlap one another (they have no contacts among themselves).
//
// Measurements. Volume between the platens from the rows' inner areas A_in, integrated linearly
// in z between the rows. Radial
// stress: the outward radial forces of the grains on the balls over the lateral area 2 pi R H,
// R = sqrt(V/(pi H)).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "coupling/load_program.h"
#include "dem/state_archive.h"
#include "dem/system.h"

namespace demfe::coupling {

struct BondedBallMembraneSettings {
  double ball_diameter = 0.0;        // d_b [m]
  double extension = 0.2;            // membrane length beyond the specimen, fraction of H [-]
  int material = 0;                  // material index of the balls in the system
  double bond_stiffness = 3e5;       // normal and shear stiffness of the contact bonds [N/m]
  double bond_strength = 1e9;        // normal and shear strength of the contact bonds [N]
  double hoop_relief_stretch = 0.01;     // mean bond stretch that triggers relief, of r_b [-]
  double hoop_relief_expansion = 0.005;  // growth of the balls' radii in one relief [-]
  unsigned hoop_relief_interval = 100;   // steps between relief checks (0: no relief)
  // Wrinkling: a bond carries at most the compression of a shortening hoop_relief_stretch r_b.
  bool wrinkling = true;
  // Throws std::invalid_argument naming the bad value.
  void validate() const;
};

class BondedBallMembrane : public LateralBoundary {
 public:
  // The membrane around the specimen of radius `specimen_radius` [m] with axis (axis_x, axis_y),
  // between plane walls `bottom_wall` and `top_wall` of `system`. Its balls are made by build().
  BondedBallMembrane(dem::System& system, std::size_t bottom_wall, std::size_t top_wall, double specimen_radius,
                     double axis_x, double axis_y, const BondedBallMembraneSettings& settings);

  // Adds the balls and bonds at the platens' current positions (once, after the specimen is made).
  void build();
  bool built() const { return !balls_.empty(); }

  void set_cell_pressure(std::function<double(double)> pressure_of_time) override;
  // The end loops take their platen's velocity.
  void follow_platens(double bottom_velocity_z, double top_velocity_z) override;
  double volume() const override;
  double measured_radial_stress(double height) const override;

  // Per step, after the contact forces: the membrane's bonds, the cell pressure on the free
  // rows and (at its interval) the hoop-tension relief.
  void forces();

  std::size_t ball_count() const { return balls_.size(); }
  std::size_t row_count() const { return clamp_.size(); }
  std::size_t balls_per_row() const { return per_row_; }
  std::size_t free_row_count() const;
  std::size_t bond_count() const { return system_.boundary_bonds().size(); }
  double ring_radius() const { return ring_radius_; }  // R_c of the ball centres as built [m]
  // Grain–ball contacts carrying force (last step).
  std::size_t contact_count() const;
  // Rows enlarged by the hoop-tension relief so far (a row counts each time).
  std::uint64_t hoop_reliefs() const { return reliefs_; }
  // Total radial and vertical pressure force of the last forces() [N] (for force balances).
  double applied_radial_force() const { return applied_radial_; }
  double applied_vertical_force() const { return applied_vertical_; }

  // Checkpoint of the rows (balls by global id), clamps and counters; the balls and bonds
  // themselves are in the system's checkpoint.
  void save(dem::StateWriter& out) const;
  void load(dem::StateReader& in);

 private:
  struct RowShape {
    double z = 0.0;          // mean height of the centres [m]
    double perimeter = 0.0;  // L [m]
    double area = 0.0;       // A [m^2]
    double inner_area = 0.0; // A_in [m^2]
    double inner_perimeter = 0.0;  // L_in [m]
  };
  // Local index of ball k (row-major), refreshed from the global id when particles moved in the store.
  std::size_t index(std::size_t k) const;
  RowShape row_shape(std::size_t row) const;
  void relieve_hoop_tension();

  dem::System& system_;
  std::size_t bottom_, top_;
  double specimen_radius_, axis_x_, axis_y_;
  BondedBallMembraneSettings settings_;
  std::function<double(double)> pressure_of_time_;

  std::size_t per_row_ = 0;
  double ring_radius_ = 0.0;
  std::vector<dem::GlobalId> balls_;              // row-major, rows bottom to top, each counter-clockwise
  std::vector<int> clamp_;                        // per row: -1 bottom platen, +1 top, 0 free
  mutable std::vector<std::size_t> index_cache_;  // local index per ball (row-major)
  std::uint64_t reliefs_ = 0;
  double applied_radial_ = 0.0, applied_vertical_ = 0.0;
};

}  // namespace demfe::coupling
