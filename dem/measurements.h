// Specimen-level measurements (DESIGN §6 "Quantities"), as library functions of the DEM state.
// Stresses are compression positive. They measure the specimen: boundary balls
// (ParticleFlags::boundary, the bonded-ball membrane) are left out, and a grain's contact with
// one counts like a wall contact.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dem/system.h"

namespace demfe::dem {

using Mat3 = Eigen::Matrix3d;

// Sum of sphere volumes [m^3] (overlaps counted twice).
double solid_volume(const ParticleStore& p);

// Sum of sphere surface areas 4 pi r^2 [m^2].
double total_surface_area(const ParticleStore& p);

// Number mean of the grain diameters 2 r [m]; 0 without grains.
double mean_grain_diameter(const ParticleStore& p);

// Density the dynamics sees [kg/m^3]: the grains' inertial masses (density scaling included)
// over their volume; the real density when no mass is scaled. 0 without grains.
double inertial_density(const ParticleStore& p);

// Inertial number I = strain_rate d sqrt(rho / p) [-] (GDR MiDi 2004; DESIGN §3): the ratio of
// the time a grain needs to fall into a void under the pressure p to the time the shear takes
// to open it. Below about 1e-3 a shear is quasi-static. strain_rate [1/s], d [m], rho [kg/m^3],
// p [Pa] > 0.
double inertial_number(double strain_rate, double d, double rho, double p);

// Region of a cylinder with axis z: x^2 + y^2 <= R^2 (about the axis through the origin),
// z_min <= z <= z_max.
struct CylinderRegion {
  double radius = 0.0;
  double z_min = 0.0;
  double z_max = 0.0;
  double volume() const;
};

struct VoxelCount {
  double cell = 0.0;               // cell edge [m]
  double region_volume = 0.0;      // exact volume of the region [m^3]
  std::size_t solid_cells = 0;     // cells of the region whose centre lies in a sphere
  double solid_volume() const { return solid_cells * cell * cell * cell; }
  // e = V_region / V_solid - 1 with the exact region volume: counting the region in cells too
  // would add a whole layer of cells (a jump of cell/H in e) each time a platen crosses a cell
  // centre, while the sphere surfaces' discretisation errors average out.
  double voids_ratio() const { return solid_cells ? region_volume / solid_volume() - 1.0 : 0.0; }
};

// Voxel count with cubic cells of edge `cell` (the reference study used d_min/12): a cell is
// solid when its centre lies in any sphere, so overlapping volume is counted once.
VoxelCount voxel_count(const ParticleStore& p, const CylinderRegion& region, double cell);

// Average stress tensor of everything in volume V: sigma = (1/V) sum_c f_c (x) l_c over
// grain–grain contacts (f on j, l = x_j - x_i), intact bonds (f on grain b, l = x_b - x_a) and
// grain–wall contacts (f on the particle, l from the contact point to the centre); symmetrised.
Mat3 average_stress(const System& s, double volume);

// Stress in a measurement sphere S from the solid it holds: each particle's stress
// sigma_p = -(1/V_p) sum_c (x_c - x_p) (x) F_c, weighted by the part of its volume inside S,
// sigma = (1/V_S) sum_p |p n S| sigma_p (exact lens volumes; voids carry no stress). Needs no
// porosity and changes smoothly as particles cross the sphere's surface; over a region holding
// the whole sample it is the average stress tensor. Symmetrised.
Mat3 measurement_sphere_stress(const System& s, const Vec3& centre, double radius);

// Envelope volume of the specimen between z_min and z_max [m^3]: the volume under the surface a
// ball of radius `ball` sweeps when rolled over the outside of the grains. In slices of height
// about `cell` and sectors of arc about `cell`, each grain is dilated by the ball, the farthest
// point of the dilated grains along the ray from the z axis is found, and the ball radius is
// taken off again (exact where the surface is normal to the ray, as on a sleeve);
// V = sum 1/2 r_env^2 dtheta dz. With ball = 0 it is the outermost grain surface along each ray
// (rays can slip between grains); with a ball of the largest grain diameter the surface lies on
// the grains' tops, as an unloaded membrane does. A loaded membrane encloses less by its
// penetration into the surface voids, (V_envelope - V_membrane)/A_lateral.
double envelope_volume(const ParticleStore& p, double z_min, double z_max, double cell, double ball);

// Mean number of grain–grain contacts per particle, 2 N_c / N_p.
double coordination_number(const System& s);

// Grading: (diameter [m], fraction passing) at every particle size, sorted by diameter, by
// mass (fraction of total solid volume) or by number (fraction of the count).
struct GradingPoint {
  double diameter;
  double fraction_passing;
};
std::vector<GradingPoint> grading_by_mass(const ParticleStore& p);
std::vector<GradingPoint> grading_by_number(const ParticleStore& p);

}  // namespace demfe::dem
