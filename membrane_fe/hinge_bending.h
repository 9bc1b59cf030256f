// Rotation-free bending of the membrane (DESIGN §4, optional): a discrete hinge on every interior
// edge, the bending energy of a thin shell lumped onto the dihedral angles between neighbouring
// triangles (Grinspun et al. 2003, "Discrete shells"; Bridson et al. 2003 for the angle gradient).
//
// Hinge on the edge a-b shared by triangle T1 = (a, b, c) and T2 = (b, a, d) (both oriented as
// the mesh, so T1 runs the edge a->b and T2 b->a). With n1 = (c-a)x(c-b), n2 = (d-b)x(d-a) and
// e = (b-a)/|b-a| the signed dihedral angle is theta = atan2((n1^ x n2^).e, n1^.n2^), zero for a
// flat pair. Energy per hinge
//   W = k (theta - theta0)^2,  k = (D/2) |e0|^2 / (A1 + A2),
// theta0, |e0|, A1, A2 of the reference configuration and D the plate bending stiffness
// E H^3 / (12 (1 - nu^2)) = E H^3 / 9 for the incompressible membrane (nu = 1/2). The factor
// D/2 makes a mesh rolled onto a cylinder of radius R store (D/2) A / R^2, the continuum energy
// (D/2) kappa^2 per unit area: for a strip of rectangles a x b each axial hinge turns by a/R,
// and k (a/R)^2 = (D/2)(b^2/ab)(a/R)^2 = (D/2) a b / R^2 (the same constant follows from
// Seung & Nelson 1988 for the equilateral lattice).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <vector>

namespace demfe::membrane_fe {

// Node positions of one hinge as columns (a, b, c, d), and the nodal forces in the same order.
using HingeNodes = Eigen::Matrix<double, 3, 4>;
using HingeForces = Eigen::Matrix<double, 3, 4>;
// Stiffness of one hinge, row/column 3j+i for component i of hinge node j [N/m].
using HingeStiffness = Eigen::Matrix<double, 12, 12>;

struct Hinge {
  std::array<unsigned int, 4> nodes{};  // a, b (the shared edge), c (opposite in T1), d (in T2)
  double rest_angle = 0.0;              // theta0 [rad]
  double stiffness = 0.0;               // k [J/rad^2]
};

// Signed dihedral angle theta of the hinge at positions x (see the file comment) [rad].
double dihedral_angle(const HingeNodes& x);

// d theta / dx for each node (columns a, b, c, d) [1/m].
HingeForces dihedral_angle_gradient(const HingeNodes& x);

// Hinges of every interior edge of the triangles (node indices, oriented consistently) at the
// reference positions, with bending stiffness D [N m]. Throws std::invalid_argument when an edge
// has more than two triangles or two triangles run it in the same direction (inconsistent
// orientation).
std::vector<Hinge> make_hinges(const std::vector<Eigen::Vector3d>& reference_nodes,
                               const std::vector<std::array<unsigned int, 3>>& triangles, double bending_stiffness);

// Bending forces -dW/dx of one hinge at positions x; returns its energy W [J]. The angle change
// theta - theta0 is wrapped into [-pi, pi].
double hinge_forces(const Hinge& hinge, const HingeNodes& x, HingeForces& forces);

// Tangent stiffness -d(forces)/dx of one hinge, by central differences of hinge_forces (step
// 1e-6 of the shortest hinge distance; for the implicit verification solver, not the explicit
// loop).
HingeStiffness hinge_stiffness(const Hinge& hinge, const HingeNodes& x);

// Upper bound of the largest eigenvalue of M^-1 K_b for the hinges' Gauss-Newton stiffness
// 2 k g g^T (g = d theta/dx): the block row sum max_n (1/m_n) sum_h 2 k_h |g_hn| sum_j |g_hj|,
// which bounds the spectral radius [1/s^2]. `masses` are the lumped nodal masses [kg].
double hinge_frequency_squared_bound(const std::vector<Hinge>& hinges, const std::vector<Eigen::Vector3d>& nodes,
                                     const std::vector<double>& masses);

}  // namespace demfe::membrane_fe
