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
// membrane's end loops: they move axially with their platen and carry no pressure. None of
// them reaches past a platen's face, where it would hold grains like a ledge.
//
// Motion (our choices, each a setting; the reference study's membrane is `axial motion = free`,
// `end loops = fixed`, bond shear stiffness ratio 1, no wrinkling). With `affine_axial_motion`
// every free ball moves axially with the platens' affine field v_b + (v_t - v_b)(z - z_b)/H and
// radially and around under its forces: the membrane shortens evenly with the specimen, as a
// latex sleeve does on its sand. Free rows, pushed only by the moving end loop through the
// bonds and frictionless against the grains, crowd under the top platen instead, crumple and
// cross (on the 878-grain specimen at 1 MPa the enclosed volume then fell by 18 % between 10 and
// 20 % axial strain). With `end_loops_slide_radially` the end loops follow the specimen's ends
// radially (ParticleFlags::driven holds them in every direction otherwise, the o-rings), so the
// rows next to them are not held at the initial radius. The bonds' shear stiffness,
// `bond_shear_stiffness_ratio` k_b, holds a ball out of the surface void it is pressed into
// (without it the membrane sinks into the specimen during consolidation); at the full k_b it
// also carries hoop load in shear that the relief does not take out (sigma3 on the grains
// +4.4 % on average, +10.0 % at most, on that specimen at 100 kPa, against +0.4 / +1.9 % at 0.3).
//
// Cell pressure (after the reference study's scheme). Row j has n balls of radius r_b, a polygon
// through their centres of perimeter L_j and area A_j, and mean height z_j. The membrane's inner
// surface, which holds the specimen, is that polygon offset inwards by r_b: perimeter
// L_in = L - 2 pi r_b, area A_in = A - L r_b + pi r_b^2. On each free row
//   horizontal force of the row  F_j = sigma3 2 pi R_in,j t_j,   pi R_in,j^2 = A_in,j,
//     t_j = (z_{j+1} - z_{j-1}) / 2 (the band halfway to the neighbouring rows, within the
//     platens), shared among the balls by their projected lengths |x_{i+1} - x_{i-1}| / 2,
//     along the membrane normal at the ball, which bisects its neighbours: z x (x_{i+1} - x_{i-1});
//   vertical force per ball    f_z = sigma3 (A_in,j+1 - A_in,j-1) / (2 n),
//     the axial part of the pressure on a sloping (bulged) membrane: p d(pi r^2) over the band.
// So the pressure acts on the lateral area 2 pi R H of the cylinder of the enclosed volume, the
// area over which the grains' reaction is measured. The reference study shares sigma3 L_j t_j
// equally: the same on a round ring, but balls pressed into the specimen's surface voids make a
// ring rough, its perimeter longer than its envelope's, and the equal share then pushes more
// than the pressure on the specimen's surface (on the 878-grain specimen at 100 kPa, rows
// 1.5-3 r_b rough in radius, sigma3 on the grains read 1.1 % higher at 1 % axial strain and
// 2.1 % higher at 5 % with equal shares).
// Hoop-tension relief: every `hoop_relief_interval` steps, a free row whose mean in-row bond
// stretch F_n / k_n exceeds `hoop_relief_stretch` of its ball radius has its balls enlarged by
// `hoop_relief_expansion`; the bonds' rest lengths grow with them (BondSet::lengthen), so the
// relief takes the stretch out of the bonds, as in the reference study where gaps between
// stretched balls would let grains through. The stretch is the bond force's, not the gap
// |x_{i+1} - x_i| - r_i - r_{i+1}: in PFC the two are the same, but here a bond's force is
// integrated from the motion, and under an earlier wrinkling law that capped compression
// plastically, rings pulled while their balls still overlapped and the gaps hid their tension.
//
// Wrinkling (our addition, `wrinkling`, off in the reference study): a rubber membrane buckles
// rather than carries compression in its plane (the FE membrane's tension field). A ring of
// bonded balls shortened by the specimen's radial strain eps_r would carry about 1.15 eps_r of
// the pressure in hoop compression (at the automatic bond stiffness sigma3 R_0), which the grains
// then do not feel. With wrinkling the bonds are `compression_stiffness_ratio` times as stiff in
// compression as in tension, elastically (BondSet::compression_stiffness_factor): a shortened
// bond unloads along the same line, so a ring keeps no memory of its compression. The balls of
// a wrinkled ring overlap one another (they have no contacts among themselves).
//
// Measurements. Volume between the platens from the rows' inner areas A_in, integrated linearly
// in z between the rows. Radial
// stress: the outward radial forces of the grains on the balls over the lateral area 2 pi R H,
// R = sqrt(V/(pi H)).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "coupling/load_program.h"
#include "dem/state_archive.h"
#include "dem/system.h"

namespace demfe::coupling {

struct BondedBallMembraneSettings {
  double ball_diameter = 0.0;        // d_b [m]
  double extension = 0.2;            // membrane length beyond the specimen, fraction of H [-]
  int material = 0;                  // material index of the balls in the system
  double bond_stiffness = 3e5;       // normal stiffness of the contact bonds [N/m]
  double bond_shear_stiffness_ratio = 1.0;  // their shear stiffness, of bond_stiffness [-]
  double bond_strength = 1e9;        // normal and shear strength of the contact bonds [N]
  double hoop_relief_stretch = 0.01;     // mean bond stretch that triggers relief, of r_b [-]
  double hoop_relief_expansion = 0.005;  // growth of the balls' radii in one relief [-]
  unsigned hoop_relief_interval = 100;   // steps between relief checks (0: no relief)
  // Normal stiffness of the bonds in compression, as a fraction of bond_stiffness: 1 in the
  // reference study, below 1 for wrinkling (BondSet::compression_stiffness_factor) [-].
  double compression_stiffness_ratio = 1.0;
  // End loops held to their platen axially only, free to slide radially and around with the
  // specimen's ends (false: fixed, the reference study's o-rings).
  bool end_loops_slide_radially = false;
  // Every free ball moves axially with the platens' affine field (the membrane shortens evenly
  // with the specimen), free radially and around; false: the rows move under their forces.
  bool affine_axial_motion = false;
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
  // Total horizontal (sum of magnitudes) and vertical pressure force of the last forces() [N]
  // (for force balances).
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
  };
  // Local index of ball k (row-major), refreshed from the global id when particles moved in the store.
  std::size_t index(std::size_t k) const;
  // Fills slot_of_ from balls_ and clears the index cache (after build or load).
  void index_slots();
  RowShape row_shape(std::size_t row) const;
  void relieve_hoop_tension();
  void apply_cell_pressure();
  void hold_axially();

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
  std::unordered_map<dem::GlobalId, std::size_t> slot_of_;  // ball's global id -> its place in balls_
  std::uint64_t reliefs_ = 0;
  std::vector<RowShape> shape_;  // per row, scratch of forces()
  std::vector<dem::Vec3> inward_;  // per ball of a row, scratch of forces()
  double applied_radial_ = 0.0, applied_vertical_ = 0.0;
};

}  // namespace demfe::coupling
