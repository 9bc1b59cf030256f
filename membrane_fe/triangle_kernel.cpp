#include "membrane_fe/triangle_kernel.h"

#include "membrane_fe/format_number.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace demfe::membrane_fe {

namespace {

// Shape-function gradients in the reference frame, one row per node: F = sum_a x_a g_a^T.
Eigen::Matrix<double, 3, 2> shape_gradients(const TriangleReference& ref) {
  Eigen::Matrix<double, 3, 2> g;
  g.row(1) = ref.dm_inverse.row(0);
  g.row(2) = ref.dm_inverse.row(1);
  g.row(0) = -(g.row(1) + g.row(2));
  return g;
}

// Cross-product matrix: skew(a) b = a x b.
Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a(2), a(1), a(2), 0.0, -a(0), -a(1), a(0), 0.0;
  return m;
}

}  // namespace

TriangleReference make_triangle_reference(const std::array<unsigned int, 3>& nodes, const TriangleNodes& X) {
  const Eigen::Vector3d e1 = X.col(1) - X.col(0), e2 = X.col(2) - X.col(0);
  const Eigen::Vector3d normal = e1.cross(e2);
  const double twice_area = normal.norm();
  if (!(twice_area > 1e-14 * e1.squaredNorm()) || !(e1.norm() > 0.0))
    throw std::invalid_argument("membrane triangle (" + std::to_string(nodes[0]) + ", " + std::to_string(nodes[1]) +
                                ", " + std::to_string(nodes[2]) + ") is degenerate: twice its area is " +
                                format_number(twice_area));
  // Orthonormal frame of the triangle: t1 along the first edge, t2 = n x t1 in its plane.
  const Eigen::Vector3d t1 = e1.normalized();
  const Eigen::Vector3d t2 = (normal / twice_area).cross(t1);
  Eigen::Matrix2d dm;
  dm << e1.dot(t1), e2.dot(t1), 0.0, e2.dot(t2);
  TriangleReference ref;
  ref.nodes = nodes;
  ref.dm_inverse = dm.inverse();
  ref.area = 0.5 * twice_area;
  ref.normal = normal / twice_area;
  return ref;
}

Eigen::Matrix<double, 3, 2> deformation_gradient(const TriangleReference& ref, const TriangleNodes& x) {
  Eigen::Matrix<double, 3, 2> ds;
  ds.col(0) = x.col(1) - x.col(0);
  ds.col(1) = x.col(2) - x.col(0);
  return ds * ref.dm_inverse;
}

double internal_forces(const TriangleReference& ref, const TriangleNodes& x, const NeoHookeanMembrane& law,
                       double thickness, TriangleForces& forces) {
  const Eigen::Matrix<double, 3, 2> F = deformation_gradient(ref, x);
  const Eigen::Matrix2d C = F.transpose() * F;
  const NeoHookeanMembrane::Response response = law.response(C);
  const Eigen::Matrix<double, 3, 2> P = F * response.stress;
  const double volume = ref.area * thickness;
  const Eigen::Matrix<double, 3, 2> f23 = -volume * P * ref.dm_inverse.transpose();
  forces.col(1) = f23.col(0);
  forces.col(2) = f23.col(1);
  forces.col(0) = -(f23.col(0) + f23.col(1));
  return volume * response.energy_density;
}

TriangleStiffness internal_stiffness(const TriangleReference& ref, const TriangleNodes& x,
                                     const NeoHookeanMembrane& law, double thickness) {
  const Eigen::Matrix<double, 3, 2> F = deformation_gradient(ref, x);
  const Eigen::Matrix2d C = F.transpose() * F;
  const Eigen::Matrix2d S = law.second_piola_kirchhoff(C);
  const MaterialTangent D = law.tangent(C);
  const Eigen::Matrix<double, 3, 2> g = shape_gradients(ref);
  // B_a(i, 2I+J) = F_iI g_aJ, so that dC_IJ/2 = sym_IJ sum_a B_a(:, 2I+J) . dx_a.
  std::array<Eigen::Matrix<double, 3, 4>, 3> B;
  for (int a = 0; a < 3; ++a)
    for (int I = 0; I < 2; ++I)
      for (int J = 0; J < 2; ++J) B[a].col(2 * I + J) = F.col(I) * g(a, J);
  const double volume = ref.area * thickness;
  TriangleStiffness K;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double geometric = g.row(a).dot(S * g.row(b).transpose());
      K.block<3, 3>(3 * a, 3 * b) =
          volume * (geometric * Eigen::Matrix3d::Identity() + B[a] * D * B[b].transpose());
    }
  return K;
}

TriangleForces pressure_forces(const TriangleNodes& x, double pressure) {
  const Eigen::Vector3d n2 = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0));
  const Eigen::Vector3d f = -(pressure / 6.0) * n2;
  TriangleForces forces;
  forces.col(0) = forces.col(1) = forces.col(2) = f;
  return forces;
}

TriangleStiffness pressure_load_stiffness(const TriangleNodes& x, double pressure) {
  const std::array<Eigen::Matrix3d, 3> dn2 = {{skew(x.col(2) - x.col(1)), skew(x.col(0) - x.col(2)),
                                               skew(x.col(1) - x.col(0))}};
  TriangleStiffness K;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) K.block<3, 3>(3 * a, 3 * b) = -(pressure / 6.0) * dn2[b];
  return K;
}

}  // namespace demfe::membrane_fe
