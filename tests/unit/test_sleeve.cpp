// Sleeve mesh and enclosed volume (issue "FE membrane", volume acceptance).
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <cmath>

#include "membrane_fe/sleeve.h"

using namespace demfe::membrane_fe;

TEST(Sleeve, MeshHasTheRequestedResolutionAndRings) {
  SleeveGeometry g;
  g.radius = 0.019;
  g.length = 0.1;
  g.element_size = 0.002;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  const SleeveResolution res = sleeve_resolution(g);
  EXPECT_EQ(tria.n_active_cells(), 2u * res.around * res.along);
  const SurfaceMesh m = surface_mesh(tria);
  ASSERT_EQ(m.rings.size(), 2u);
  EXPECT_EQ(m.rings[0].size(), res.around);
  EXPECT_EQ(m.rings[1].size(), res.around);
  for (const auto& p : m.nodes) EXPECT_NEAR(std::hypot(p[0], p[1]), g.radius, 1e-15);
}

TEST(Sleeve, ClosedVolumeIsThePolygonalPrism) {
  SleeveGeometry g;
  g.radius = 0.025;
  g.length = 0.12;
  g.element_size = 0.002;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  const SurfaceMesh m = surface_mesh(tria);
  const unsigned n = sleeve_resolution(g).around;
  // Exact volume of the n-gon prism: (n/2) R^2 sin(2 pi/n) L.
  const double exact = 0.5 * n * g.radius * g.radius * std::sin(2.0 * M_PI / n) * g.length;
  const double v = enclosed_volume(m.nodes, m.triangles, m.rings);
  EXPECT_NEAR(v / exact, 1.0, 1e-12);
  // Against the circle: within the polygon error 1 - sin(2pi/n)/(2pi/n) ~ (2pi/n)^2/6.
  const double circle = M_PI * g.radius * g.radius * g.length;
  const double polygon_error = std::pow(2.0 * M_PI / n, 2) / 6.0;
  EXPECT_NEAR(v / circle, 1.0, 1.01 * polygon_error);
  EXPECT_LT(v, circle);
}

TEST(Sleeve, VolumeInvariantUnderRigidMotion) {
  SleeveGeometry g;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  SurfaceMesh m = surface_mesh(tria);
  const double v0 = enclosed_volume(m.nodes, m.triangles, m.rings);
  const double a = 0.7, b = -0.4;
  for (auto& p : m.nodes) {
    // Rotation about z by a, then about x by b, then a translation.
    const double x = std::cos(a) * p[0] - std::sin(a) * p[1], y = std::sin(a) * p[0] + std::cos(a) * p[1];
    const double z = p[2];
    p = dealii::Point<3>(x + 0.3, std::cos(b) * y - std::sin(b) * z - 0.2, std::sin(b) * y + std::cos(b) * z + 1.5);
  }
  EXPECT_NEAR(enclosed_volume(m.nodes, m.triangles, m.rings) / v0, 1.0, 1e-12);
}

TEST(Sleeve, RejectsBadDimensions) {
  dealii::Triangulation<2, 3> tria;
  SleeveGeometry g;
  g.element_size = 0.0;
  EXPECT_THROW(make_sleeve(tria, g), std::invalid_argument);
  g = SleeveGeometry{};
  g.radius = -1.0;
  EXPECT_THROW(make_sleeve(tria, g), std::invalid_argument);
}
