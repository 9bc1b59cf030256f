// Sleeve mesh and enclosed volume (issue "FE membrane", volume acceptance).
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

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

namespace {

// The shipped sleeve for the default triaxial specimen (16 mm x 32 mm), written by
// scripts/sleeve_mesh.py --radius 0.008 --length 0.032 --segments 34.
SleeveGeometry shipped_sleeve() {
  SleeveGeometry g;
  g.radius = 0.008;
  g.length = 0.032;
  g.z_bottom = 0.0;
  return g;
}

const std::string shipped_mesh = std::string(DEMFE_MESHES) + "/sleeve_d16_h32.msh";

// Writes `text` to a fresh file in the temporary directory and returns its path.
std::string write_temporary(const std::string& name, const std::string& text) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("demfe_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

// The shipped file's text with one triangle dropped (a hole) or the radius scaled.
std::string shipped_text() {
  std::ifstream in(shipped_mesh);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Sleeve, ReadsAGmshSleeveAndOrientsItOutward) {
  dealii::Triangulation<2, 3> tria;
  read_sleeve(tria, shipped_mesh, shipped_sleeve());
  const SurfaceMesh m = surface_mesh(tria);
  EXPECT_EQ(m.nodes.size(), 34u * 23u);  // 23 rings of 34
  EXPECT_EQ(m.triangles.size(), 2u * 34u * 22u);
  ASSERT_EQ(m.rings.size(), 2u);
  EXPECT_EQ(m.rings[0].size(), 34u);
  EXPECT_EQ(m.rings[1].size(), 34u);
  for (const unsigned int n : m.rings[0]) EXPECT_EQ(m.nodes[n][2], 0.0);
  for (const unsigned int n : m.rings[1]) EXPECT_NEAR(m.nodes[n][2], 0.032, 1e-15);
  for (const auto& t : m.triangles) {
    const dealii::Tensor<1, 3> n = dealii::cross_product_3d(m.nodes[t[1]] - m.nodes[t[0]], m.nodes[t[2]] - m.nodes[t[0]]);
    const dealii::Point<3> c = (m.nodes[t[0]] + m.nodes[t[1]] + m.nodes[t[2]]) / 3.0;
    EXPECT_GT(n[0] * c[0] + n[1] * c[1], 0.0);
  }
  // The closed polyhedron holds less than the cylinder, by the polygon error (h/R)^2/6 ~ 0.6 %.
  const double cylinder = M_PI * 0.008 * 0.008 * 0.032;
  const double volume = enclosed_volume(m.nodes, m.triangles, m.rings);
  EXPECT_LT(volume, cylinder);
  EXPECT_GT(volume, 0.99 * cylinder);

  // Triangles given inward in the file come out outward as well: swap two nodes of every element.
  std::string text = shipped_text();
  std::stringstream in(text), flipped;
  std::string line;
  bool elements = false;
  while (std::getline(in, line)) {
    if (line == "$Elements") elements = true;
    std::istringstream fields(line);
    std::vector<std::string> f{std::istream_iterator<std::string>(fields), {}};
    if (elements && f.size() == 8) std::swap(f[6], f[7]);
    for (std::size_t k = 0; k < f.size(); ++k) flipped << (k ? " " : "") << f[k];
    flipped << '\n';
  }
  dealii::Triangulation<2, 3> again;
  read_sleeve(again, write_temporary("flipped.msh", flipped.str()), shipped_sleeve());
  const SurfaceMesh mf = surface_mesh(again);
  EXPECT_NEAR(enclosed_volume(mf.nodes, mf.triangles, mf.rings) / volume, 1.0, 1e-12);
}

TEST(Sleeve, RefusesAMeshThatDoesNotFitTheSpecimen) {
  dealii::Triangulation<2, 3> tria;
  auto message = [&](const std::string& path, const SleeveGeometry& g) {
    try {
      read_sleeve(tria, path, g);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("/nonexistent/sleeve.msh", shipped_sleeve()).find("cannot be opened"), std::string::npos);
  EXPECT_NE(message(write_temporary("garbage.msh", "not a mesh\n"), shipped_sleeve()).find("not a Gmsh mesh"),
            std::string::npos);
  SleeveGeometry wider = shipped_sleeve();
  wider.radius = 0.01;
  EXPECT_NE(message(shipped_mesh, wider).find("the specimen needs 0.01 m"), std::string::npos);
  SleeveGeometry taller = shipped_sleeve();
  taller.length = 0.04;
  EXPECT_NE(message(shipped_mesh, taller).find("is on neither ring"), std::string::npos);
  SleeveGeometry shorter = shipped_sleeve();
  shorter.length = 0.03;
  EXPECT_NE(message(shipped_mesh, shorter).find("outside the platens"), std::string::npos);
  // A hole: the last element dropped (its count line left as is, so first fix the count).
  std::string text = shipped_text();
  const std::size_t end = text.rfind("$EndElements");
  const std::size_t last = text.rfind('\n', end - 2);
  std::string holed = text.substr(0, last + 1) + "$EndElements\n";
  const std::size_t count_at = holed.find("$Elements\n") + 10;
  const std::size_t count_end = holed.find('\n', count_at);
  holed.replace(count_at, count_end - count_at, std::to_string(std::stoul(holed.substr(count_at)) - 1));
  EXPECT_NE(message(write_temporary("holed.msh", holed), shipped_sleeve()).find("is on neither ring"),
            std::string::npos);
}
