// Stress inside each particle from the forces at its contacts (DESIGN §3 "Particle breakage"):
//   sigma_ij = -(1/V) sum_c sym((x_c - x_p)_i F_j^c),  V = 4/3 pi r^3,
// compression positive (F^c is the force acting on the particle at contact point x_c), with
// principal stresses by Eigen's symmetric eigensolver and the octahedral shear stress
//   q = (1/3) sqrt((s1 - s2)^2 + (s2 - s3)^2 + (s1 - s3)^2).
// For a sphere loaded diametrically between two platens by F this gives q = 0.9 F/d^2
// (s1 = 6F/(pi d^2), s2 = s3 = 0). Only breakage needs it, so only breakage computes it.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dem/system.h"

namespace demfe::dem {

using Mat3 = Eigen::Matrix3d;

// A force on a grain from a boundary outside the DEM kernel (the FE membrane), recorded by that
// boundary in the step's force computation.
struct BoundaryContact {
  GlobalId particle = 0;
  Vec3 arm = Vec3::Zero();    // contact point minus the particle's centre [m]
  Vec3 force = Vec3::Zero();  // force on the particle [N]
};

// Stress tensors [Pa] of all particles (store order) from the sphere–sphere and sphere–wall
// contacts of the last System::compute_forces(), the intact bonds of the last
// System::compute_bond_forces() and the given boundary contacts of the same step. Throws
// std::invalid_argument if a boundary contact names a particle that is not in the store.
void particle_stresses(const System& system, std::vector<Mat3>& stress,
                       const std::vector<BoundaryContact>& boundary_contacts = {});

// Adds the contribution of one contact force [N] acting on a particle of radius r [m] at
// arm = contact point minus particle centre [m].
void add_contact_stress(Mat3& stress, const Vec3& arm, const Vec3& force, double radius);

// Adds the stress that contact c of the system's pair list (last force computation) gives
// `particle`, one of its two grains: the force acts at the middle of the overlap lens.
void add_pair_contact_stress(const System& system, std::size_t c, std::size_t particle, Mat3& stress);

struct PrincipalStresses {
  Vec3 values;       // [Pa], descending: major (most compressive) first, minor last
  Mat3 directions;   // unit eigenvectors as columns, in the order of the values
};
PrincipalStresses principal_stresses(const Mat3& stress);

// Octahedral shear stress q [Pa] from the principal values.
double octahedral_shear_stress(const Vec3& principal_values);

}  // namespace demfe::dem
