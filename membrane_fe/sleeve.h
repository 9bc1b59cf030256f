// The membrane sleeve geometry (DESIGN §4): a cylinder of linear triangles as a deal.II
// Triangulation<2,3>, with the two end rings marked by boundary ids, and the enclosed volume
// of the sleeve closed by flat end caps. Knows nothing of spheres.
#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/base/types.h>
#include <deal.II/grid/tria.h>

#include <array>
#include <string>
#include <vector>

namespace demfe::membrane_fe {

// Boundary ids of the end rings.
constexpr dealii::types::boundary_id bottom_ring_id = 1;
constexpr dealii::types::boundary_id top_ring_id = 2;

struct SleeveGeometry {
  double radius = 0.025;       // [m]
  double length = 0.12;        // [m]
  double z_bottom = -0.01;     // height of the bottom ring [m]
  double element_size = 0.0025;  // target edge length [m]; an accuracy knob
};

// Segments around the circumference and along the axis for a target element size.
struct SleeveResolution {
  unsigned int around = 0;
  unsigned int along = 0;
};
SleeveResolution sleeve_resolution(const SleeveGeometry& g);

// Builds the sleeve: vertices on the cylinder x^2 + y^2 = R^2, each quad of the structured
// (around x along) grid split into two triangles along alternating diagonals. Throws
// std::invalid_argument naming the bad dimension.
void make_sleeve(dealii::Triangulation<2, 3>& tria, const SleeveGeometry& g);

// Reads a sleeve of triangles from a Gmsh file (format 2 or 4, ASCII; deal.II GridIn::read_msh)
// and checks it against the geometry `g` the specimen needs: every node on the cylinder of radius
// g.radius (to 1e-6 R), no node outside the rings' heights, exactly two boundary loops, at
// z_bottom and z_bottom + length (to 1e-6 L), which get the boundary ids bottom_ring_id and
// top_ring_id. Triangles are re-oriented outward where needed; physical tags in the file are not
// used. g.element_size is ignored. Throws std::invalid_argument naming the file and the first
// mismatch.
void read_sleeve(dealii::Triangulation<2, 3>& tria, const std::string& path, const SleeveGeometry& g);

// Volume enclosed by a closed surface of triangles oriented outward: V = (1/6) sum x1.(x2 x x3)
// (divergence theorem). `caps` lists the open boundary loops of the surface, each closed by a fan
// of triangles (centroid, loop[k], loop[k+1]) -- a flat end cap; a loop must be ordered so that
// its fan faces outward.
double enclosed_volume(const std::vector<dealii::Point<3>>& nodes,
                       const std::vector<std::array<unsigned int, 3>>& triangles,
                       const std::vector<std::vector<unsigned int>>& caps);

// Gradient dV/dx_n of enclosed_volume for each node: (1/6) sum over the triangles at n of the
// cross product of the other two corners (in cyclic order), a cap centre's share spread equally
// over its loop.
std::vector<dealii::Tensor<1, 3>> enclosed_volume_gradient(const std::vector<dealii::Point<3>>& nodes,
                                                           const std::vector<std::array<unsigned int, 3>>& triangles,
                                                           const std::vector<std::vector<unsigned int>>& caps);

// Rate of enclosed_volume for node velocities `velocities`: dV/dt = sum_n dV/dx_n . v_n (a cap
// centre moving with the mean velocity of its loop).
double enclosed_volume_rate(const std::vector<dealii::Point<3>>& nodes,
                            const std::vector<dealii::Tensor<1, 3>>& velocities,
                            const std::vector<std::array<unsigned int, 3>>& triangles,
                            const std::vector<std::vector<unsigned int>>& caps);

// Nodes and triangles of a Triangulation<2,3> (vertex indices), and its two end rings ordered for
// enclosed_volume: rings[0] the bottom ring (clockwise seen from +z, its cap faces -z),
// rings[1] the top ring (counter-clockwise, its cap faces +z).
struct SurfaceMesh {
  std::vector<dealii::Point<3>> nodes;
  std::vector<std::array<unsigned int, 3>> triangles;
  std::vector<std::vector<unsigned int>> rings;
};
SurfaceMesh surface_mesh(const dealii::Triangulation<2, 3>& tria);

}  // namespace demfe::membrane_fe
