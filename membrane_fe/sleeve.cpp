#include "membrane_fe/sleeve.h"

#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/tria_description.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include "membrane_fe/format_number.h"

namespace demfe::membrane_fe {

SleeveResolution sleeve_resolution(const SleeveGeometry& g) {
  if (!(g.radius > 0.0)) throw std::invalid_argument("sleeve radius must be positive, got " + std::to_string(g.radius));
  if (!(g.length > 0.0)) throw std::invalid_argument("sleeve length must be positive, got " + std::to_string(g.length));
  if (!(g.element_size > 0.0) || g.element_size > g.length)
    throw std::invalid_argument("membrane element size must be in (0, length], got " +
                                std::to_string(g.element_size));
  SleeveResolution r;
  r.around = std::max(8u, static_cast<unsigned int>(std::ceil(2.0 * M_PI * g.radius / g.element_size)));
  r.along = std::max(1u, static_cast<unsigned int>(std::ceil(g.length / g.element_size)));
  return r;
}

void make_sleeve(dealii::Triangulation<2, 3>& tria, const SleeveGeometry& g) {
  const SleeveResolution res = sleeve_resolution(g);
  const unsigned int na = res.around, nz = res.along;
  std::vector<dealii::Point<3>> vertices;
  vertices.reserve(static_cast<std::size_t>(na) * (nz + 1));
  for (unsigned int k = 0; k <= nz; ++k)
    for (unsigned int i = 0; i < na; ++i) {
      const double phi = 2.0 * M_PI * i / na;
      vertices.emplace_back(g.radius * std::cos(phi), g.radius * std::sin(phi),
                            g.z_bottom + g.length * k / nz);
    }
  auto id = [na](unsigned int i, unsigned int k) { return k * na + (i % na); };
  std::vector<dealii::CellData<2>> cells;
  for (unsigned int k = 0; k < nz; ++k)
    for (unsigned int i = 0; i < na; ++i) {
      // Counter-clockwise seen from outside: normal (x2-x1)x(x3-x1) points outward.
      const unsigned int a = id(i, k), b = id(i + 1, k), c = id(i + 1, k + 1), d = id(i, k + 1);
      dealii::CellData<2> t1(3), t2(3);
      if ((i + k) % 2 == 0) {
        t1.vertices = {a, b, c};
        t2.vertices = {a, c, d};
      } else {
        t1.vertices = {a, b, d};
        t2.vertices = {b, c, d};
      }
      cells.push_back(t1);
      cells.push_back(t2);
    }
  tria.clear();
  tria.create_triangulation(vertices, cells, dealii::SubCellData());
  for (const auto& cell : tria.active_cell_iterators())
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary()) {
        const double z = cell->face(f)->center()[2];
        cell->face(f)->set_boundary_id(z < g.z_bottom + 0.5 * g.length ? bottom_ring_id : top_ring_id);
      }
}

void read_sleeve(dealii::Triangulation<2, 3>& tria, const std::string& path, const SleeveGeometry& g) {
  if (!(g.radius > 0.0) || !(g.length > 0.0))
    throw std::invalid_argument("read_sleeve: the sleeve radius and length must be positive, got " +
                                format_number(g.radius) + " and " + format_number(g.length) + " m");
  const std::string where = "mesh file '" + path + "'";
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(where + " cannot be opened");
  dealii::Triangulation<2, 3> raw;
  try {
    dealii::GridIn<2, 3> grid_in;
    grid_in.attach_triangulation(raw);
    grid_in.read_msh(in);
  } catch (const std::exception& e) {
    std::string reason = e.what();
    // deal.II's messages span many lines; the one naming the problem is enough here.
    const auto line = reason.find("The violated condition was:");
    if (line != std::string::npos) reason = reason.substr(line);
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    throw std::invalid_argument(where + " is not a Gmsh mesh deal.II can read: " + reason.substr(0, 300));
  }
  if (!raw.all_reference_cells_are_simplex())
    throw std::invalid_argument(where + " has quadrilaterals; the membrane needs triangles");

  const std::vector<dealii::Point<3>>& vertices = raw.get_vertices();
  const double z_top = g.z_bottom + g.length;
  const double radial_tolerance = 1e-6 * g.radius, axial_tolerance = 1e-6 * g.length;
  std::vector<bool> used(vertices.size(), false);
  std::vector<dealii::CellData<2>> cells;
  for (const auto& cell : raw.active_cell_iterators()) {
    dealii::CellData<2> c(3);
    for (unsigned int v = 0; v < 3; ++v) {
      c.vertices[v] = cell->vertex_index(v);
      used[c.vertices[v]] = true;
    }
    // Outward: (x2-x1)x(x3-x1) along the radial direction of the triangle's centre.
    const dealii::Point<3>& x1 = vertices[c.vertices[0]];
    const dealii::Tensor<1, 3> n = dealii::cross_product_3d(vertices[c.vertices[1]] - x1, vertices[c.vertices[2]] - x1);
    const dealii::Point<3> centre = cell->center();
    if (n[0] * centre[0] + n[1] * centre[1] < 0.0) std::swap(c.vertices[1], c.vertices[2]);
    cells.push_back(c);
  }
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    if (!used[v]) continue;
    const dealii::Point<3>& x = vertices[v];
    const double r = std::hypot(x[0], x[1]);
    if (std::abs(r - g.radius) > radial_tolerance)
      throw std::invalid_argument(where + ": node " + std::to_string(v) + " lies at radius " + format_number(r) +
                                  " m, the specimen needs " + format_number(g.radius) + " m");
    if (x[2] < g.z_bottom - axial_tolerance || x[2] > z_top + axial_tolerance)
      throw std::invalid_argument(where + ": node " + std::to_string(v) + " at z = " + format_number(x[2]) +
                                  " m lies outside the platens at z = " + format_number(g.z_bottom) + " and " +
                                  format_number(z_top) + " m");
  }
  tria.clear();
  tria.create_triangulation(vertices, cells, dealii::SubCellData());
  unsigned int bottom_edges = 0, top_edges = 0;
  for (const auto& cell : tria.active_cell_iterators())
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary()) {
        const double z0 = cell->face(f)->vertex(0)[2], z1 = cell->face(f)->vertex(1)[2];
        const bool bottom = std::abs(z0 - g.z_bottom) <= axial_tolerance && std::abs(z1 - g.z_bottom) <= axial_tolerance;
        const bool top = std::abs(z0 - z_top) <= axial_tolerance && std::abs(z1 - z_top) <= axial_tolerance;
        if (!bottom && !top)
          throw std::invalid_argument(where + ": boundary edge from z = " + format_number(z0) + " to " +
                                      format_number(z1) + " m is on neither ring (a hole, or rings not at z = " +
                                      format_number(g.z_bottom) + " and " + format_number(z_top) + " m)");
        cell->face(f)->set_boundary_id(bottom ? bottom_ring_id : top_ring_id);
        ++(bottom ? bottom_edges : top_edges);
      }
  if (bottom_edges < 3 || top_edges < 3)
    throw std::invalid_argument(where + " has " + std::to_string(bottom_edges) + " edges on the bottom ring and " +
                                std::to_string(top_edges) + " on the top ring; a sleeve needs a closed loop at each");
}

double enclosed_volume(const std::vector<dealii::Point<3>>& nodes,
                       const std::vector<std::array<unsigned int, 3>>& triangles,
                       const std::vector<std::vector<unsigned int>>& caps) {
  auto triple = [](const dealii::Point<3>& a, const dealii::Point<3>& b, const dealii::Point<3>& c) {
    return dealii::scalar_product(dealii::Tensor<1, 3>(a), dealii::cross_product_3d(b, c));
  };
  double six_v = 0.0;
  for (const auto& t : triangles) six_v += triple(nodes[t[0]], nodes[t[1]], nodes[t[2]]);
  for (const auto& loop : caps) {
    if (loop.size() < 3) throw std::invalid_argument("enclosed_volume: a cap loop needs 3 nodes");
    dealii::Point<3> centre;
    for (const unsigned int n : loop) centre += nodes[n];
    centre /= static_cast<double>(loop.size());
    for (std::size_t k = 0; k < loop.size(); ++k)
      six_v += triple(centre, nodes[loop[k]], nodes[loop[(k + 1) % loop.size()]]);
  }
  return six_v / 6.0;
}

std::vector<dealii::Tensor<1, 3>> enclosed_volume_gradient(const std::vector<dealii::Point<3>>& nodes,
                                                           const std::vector<std::array<unsigned int, 3>>& triangles,
                                                           const std::vector<std::vector<unsigned int>>& caps) {
  std::vector<dealii::Tensor<1, 3>> gradient(nodes.size());
  auto add_triangle = [&](const dealii::Tensor<1, 3>& x1, const dealii::Tensor<1, 3>& x2, const dealii::Tensor<1, 3>& x3,
                          auto&& add_to_node) {
    add_to_node(0, dealii::cross_product_3d(x2, x3) / 6.0);
    add_to_node(1, dealii::cross_product_3d(x3, x1) / 6.0);
    add_to_node(2, dealii::cross_product_3d(x1, x2) / 6.0);
  };
  for (const auto& t : triangles)
    add_triangle(nodes[t[0]], nodes[t[1]], nodes[t[2]],
                 [&](unsigned int a, const dealii::Tensor<1, 3>& g) { gradient[t[a]] += g; });
  for (const auto& loop : caps) {
    if (loop.size() < 3) throw std::invalid_argument("enclosed_volume_gradient: a cap loop needs 3 nodes");
    dealii::Tensor<1, 3> centre;
    for (const unsigned int n : loop) centre += nodes[n];
    centre /= static_cast<double>(loop.size());
    const double share = 1.0 / static_cast<double>(loop.size());  // the centre is the loop's mean
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const unsigned int a = loop[k], b = loop[(k + 1) % loop.size()];
      add_triangle(centre, nodes[a], nodes[b], [&](unsigned int corner, const dealii::Tensor<1, 3>& g) {
        if (corner == 0)
          for (const unsigned int n : loop) gradient[n] += share * g;
        else
          gradient[corner == 1 ? a : b] += g;
      });
    }
  }
  return gradient;
}

double enclosed_volume_rate(const std::vector<dealii::Point<3>>& nodes,
                            const std::vector<dealii::Tensor<1, 3>>& velocities,
                            const std::vector<std::array<unsigned int, 3>>& triangles,
                            const std::vector<std::vector<unsigned int>>& caps) {
  if (velocities.size() != nodes.size())
    throw std::invalid_argument("enclosed_volume_rate: velocities has " + std::to_string(velocities.size()) +
                                " entries for " + std::to_string(nodes.size()) + " nodes");
  const std::vector<dealii::Tensor<1, 3>> gradient = enclosed_volume_gradient(nodes, triangles, caps);
  double rate = 0.0;
  for (std::size_t n = 0; n < nodes.size(); ++n) rate += gradient[n] * velocities[n];
  return rate;
}

SurfaceMesh surface_mesh(const dealii::Triangulation<2, 3>& tria) {
  SurfaceMesh m;
  m.nodes = tria.get_vertices();
  std::map<dealii::types::boundary_id, std::vector<unsigned int>> ring_nodes;
  for (const auto& cell : tria.active_cell_iterators()) {
    m.triangles.push_back({{cell->vertex_index(0), cell->vertex_index(1), cell->vertex_index(2)}});
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary())
        for (unsigned int v = 0; v < 2; ++v)
          ring_nodes[cell->face(f)->boundary_id()].push_back(cell->face(f)->vertex_index(v));
  }
  for (auto& [bid, ids] : ring_nodes) {
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::sort(ids.begin(), ids.end(), [&](unsigned int a, unsigned int b) {
      return std::atan2(m.nodes[a][1], m.nodes[a][0]) < std::atan2(m.nodes[b][1], m.nodes[b][0]);
    });
    if (bid == bottom_ring_id) std::reverse(ids.begin(), ids.end());
    m.rings.push_back(ids);
  }
  return m;
}

}  // namespace demfe::membrane_fe
