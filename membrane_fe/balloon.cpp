#include "membrane_fe/balloon.h"

#include <deal.II/grid/tria_description.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "membrane_fe/format_number.h"

namespace demfe::membrane_fe {

namespace {

using Face = std::array<unsigned int, 3>;

// Longest edge of the faces.
double longest_edge(const std::vector<dealii::Point<3>>& v, const std::vector<Face>& faces) {
  double longest = 0.0;
  for (const Face& f : faces)
    for (unsigned int k = 0; k < 3; ++k) longest = std::max(longest, v[f[k]].distance(v[f[(k + 1) % 3]]));
  return longest;
}

// One midpoint subdivision: each face (a, b, c) becomes (a, ab, ca), (ab, b, bc), (ca, bc, c),
// (ab, bc, ca), keeping the orientation; midpoints are shared between neighbouring faces.
std::vector<Face> subdivide(std::vector<dealii::Point<3>>& v, const std::vector<Face>& faces, double radius) {
  std::map<std::pair<unsigned int, unsigned int>, unsigned int> midpoints;
  auto midpoint = [&](unsigned int a, unsigned int b) {
    const auto key = std::minmax(a, b);
    const auto found = midpoints.find(key);
    if (found != midpoints.end()) return found->second;
    const dealii::Point<3> m = 0.5 * (v[a] + v[b]);
    v.push_back(dealii::Point<3>() + (radius / m.norm()) * dealii::Tensor<1, 3>(m));
    const unsigned int id = static_cast<unsigned int>(v.size() - 1);
    midpoints.emplace(key, id);
    return id;
  };
  std::vector<Face> finer;
  finer.reserve(4 * faces.size());
  for (const Face& f : faces) {
    const unsigned int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
    finer.push_back({f[0], ab, ca});
    finer.push_back({ab, f[1], bc});
    finer.push_back({ca, bc, f[2]});
    finer.push_back({ab, bc, ca});
  }
  return finer;
}

}  // namespace

void make_balloon(dealii::Triangulation<2, 3>& tria, double radius, double element_size) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("balloon radius must be positive, got " + format_number(radius));
  if (!(element_size > 0.0) || !std::isfinite(element_size))
    throw std::invalid_argument("balloon element size must be positive, got " + format_number(element_size));
  // Icosahedron: vertices (0, +-1, +-g), (+-1, +-g, 0), (+-g, 0, +-1), g the golden ratio.
  const double g = 0.5 * (1.0 + std::sqrt(5.0));
  const double s = radius / std::sqrt(1.0 + g * g);
  std::vector<dealii::Point<3>> v = {
      {-s, g * s, 0.0}, {s, g * s, 0.0}, {-s, -g * s, 0.0}, {s, -g * s, 0.0},
      {0.0, -s, g * s}, {0.0, s, g * s}, {0.0, -s, -g * s}, {0.0, s, -g * s},
      {g * s, 0.0, -s}, {g * s, 0.0, s}, {-g * s, 0.0, -s}, {-g * s, 0.0, s}};
  std::vector<Face> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                             {3, 8, 9},   {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  constexpr unsigned int max_levels = 7;
  for (unsigned int level = 0; longest_edge(v, faces) > element_size; ++level) {
    if (level == max_levels)
      throw std::invalid_argument("balloon element size " + format_number(element_size) + " m needs more than " +
                                  std::to_string(max_levels) + " subdivisions of a sphere of radius " +
                                  format_number(radius) + " m");
    faces = subdivide(v, faces, radius);
  }
  std::vector<dealii::CellData<2>> cells;
  cells.reserve(faces.size());
  for (const Face& f : faces) {
    dealii::CellData<2> cell(3);
    cell.vertices = {f[0], f[1], f[2]};
    cells.push_back(cell);
  }
  tria.clear();
  tria.create_triangulation(v, cells, dealii::SubCellData());
}

std::vector<std::array<unsigned int, 2>> balloon_rigid_body_constraints() {
  // A rigid velocity T + w x r on these six components: x of 4 and 6 gives w_y = 0 and
  // T_x = -w_z s, y of 8 and 9 gives w_x = 0 and T_y = -w_z g s, z of 0 gives T_z = 0, and x of 5
  // then gives w_z = 0.
  return {{{4, 0}}, {{5, 0}}, {{6, 0}}, {{8, 1}}, {{9, 1}}, {{0, 2}}};
}

}  // namespace demfe::membrane_fe
