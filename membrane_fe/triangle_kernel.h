// Per-triangle membrane kernel (DESIGN §4): reference data computed once, then nodal forces,
// stiffness and follower-pressure loads from the current node positions with small dense algebra
// only (no FEValues per step). Constant-strain triangle: F = Ds Dm^-1 with Ds = [x2-x1, x3-x1]
// (3x2) and Dm the reference edges in an orthonormal frame of the reference triangle (2x2).
#pragma once

#include <Eigen/Dense>

#include <array>

#include "membrane_fe/neo_hookean.h"

namespace demfe::membrane_fe {

// Node positions of one triangle as the columns of a 3x3 matrix.
using TriangleNodes = Eigen::Matrix3d;
// Nodal forces of one triangle, column a the force on node a [N].
using TriangleForces = Eigen::Matrix3d;
// Stiffness of one triangle, row/column 3a+i for component i of node a [N/m].
using TriangleStiffness = Eigen::Matrix<double, 9, 9>;

struct TriangleReference {
  std::array<unsigned int, 3> nodes{};
  Eigen::Matrix2d dm_inverse = Eigen::Matrix2d::Identity();  // Dm^-1
  double area = 0.0;                                          // A0 [m^2]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();          // unit reference normal N
};

// Reference data of the triangle with reference positions X (columns). Throws
// std::invalid_argument for a degenerate triangle (zero area).
TriangleReference make_triangle_reference(const std::array<unsigned int, 3>& nodes, const TriangleNodes& X);

// F = Ds Dm^-1 (3x2).
Eigen::Matrix<double, 3, 2> deformation_gradient(const TriangleReference& ref, const TriangleNodes& x);

// Internal (elastic) nodal forces of a membrane of reference thickness H: P = F S,
// [f2 f3] = -A0 H P Dm^-T, f1 = -(f2 + f3). Returns the strain energy A0 H W(C) [J].
double internal_forces(const TriangleReference& ref, const TriangleNodes& x, const NeoHookeanMembrane& law,
                       double thickness, TriangleForces& forces);

// Tangent stiffness -d(forces)/dx of internal_forces: with g_a the gradient of the shape function
// of node a in the reference frame (rows of Dm^-1 for nodes 2, 3; minus their sum for node 1),
// K_ai,bk = A0 H (g_a . S g_b delta_ik + sum F_iI g_aJ D_IJKL F_kK g_bL), D = 2 dS/dC.
TriangleStiffness internal_stiffness(const TriangleReference& ref, const TriangleNodes& x,
                                     const NeoHookeanMembrane& law, double thickness);

// Pressure p on the triangle, positive pushing against the normal (x2-x1)x(x3-x1):
// f_a = -(p/6)(x2-x1)x(x3-x1) on each node (a third of -p A n each).
TriangleForces pressure_forces(const TriangleNodes& x, double pressure);

// d(pressure_forces)/dx, the load stiffness of a follower pressure (non-symmetric per triangle):
// with n2 = (x2-x1)x(x3-x1), dn2/dx1 = [x3-x2]x, dn2/dx2 = [x1-x3]x, dn2/dx3 = [x2-x1]x
// ([a]x b = a x b), each node's force being -(p/6) n2.
TriangleStiffness pressure_load_stiffness(const TriangleNodes& x, double pressure);

}  // namespace demfe::membrane_fe
