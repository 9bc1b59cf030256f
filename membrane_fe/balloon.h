// A closed spherical membrane (a balloon) for verifying the membrane against the closed-form
// inflation of a neo-Hookean sphere, p = (2 mu H / R)(lambda^-1 - lambda^-7), whose pressure
// maximum at lambda = 7^(1/6) = 1.383 only a volume-controlled solve can pass.
#pragma once

#include <deal.II/grid/tria.h>

#include <array>
#include <vector>

namespace demfe::membrane_fe {

// Geodesic sphere: the icosahedron inscribed in the sphere of `radius` centred at the origin,
// each face split into four by its edge midpoints `levels` times, every new vertex projected onto
// the sphere; the fewest levels whose longest edge is at most `element_size` (at most 7 levels,
// 327680 triangles). Triangles oriented with (x2-x1)x(x3-x1) outward; no boundary. Throws
// std::invalid_argument for a non-positive radius or element size.
// Vertices 0-11 are the icosahedron's: (-s, gs, 0), (s, gs, 0), (-s, -gs, 0), (s, -gs, 0),
// (0, -s, gs), (0, s, gs), (0, -s, -gs), (0, s, -gs), (gs, 0, -s), (gs, 0, s), (-gs, 0, -s),
// (-gs, 0, s) with g the golden ratio and s = radius / sqrt(1 + g^2).
void make_balloon(dealii::Triangulation<2, 3>& tria, double radius, double element_size);

// Six (node, component) pairs of a balloon from make_balloon whose constraint removes the rigid
// motions and leaves the balloon free to inflate about the origin: x of the vertices 4, 5 and 6
// (on the plane x = 0), y of 8 and 9 (on y = 0) and z of 0 (on z = 0). Each constrained
// coordinate is zero and stays zero under a radial scaling.
std::vector<std::array<unsigned int, 2>> balloon_rigid_body_constraints();

}  // namespace demfe::membrane_fe
