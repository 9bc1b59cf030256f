#include "membrane_fe/hinge_bending.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace demfe::membrane_fe {

namespace {

// Vertex-to-edge normals of the two triangles: n1 = (c-a)x(c-b), n2 = (d-b)x(d-a).
struct HingeGeometry {
  Eigen::Vector3d edge, n1, n2;
};

HingeGeometry hinge_geometry(const HingeNodes& x) {
  const Eigen::Vector3d a = x.col(0), b = x.col(1), c = x.col(2), d = x.col(3);
  return {b - a, (c - a).cross(c - b), (d - b).cross(d - a)};
}

double angle_of(const HingeGeometry& g) {
  const Eigen::Vector3d n1 = g.n1.normalized(), n2 = g.n2.normalized();
  return std::atan2(n1.cross(n2).dot(g.edge.normalized()), n1.dot(n2));
}

HingeForces gradient_of(const HingeNodes& x, const HingeGeometry& g) {
  // Bridson, Marino & Fedkiw 2003, "Simulation of clothing with folds and wrinkles", with the
  // sign of the angle above: moving the opposite vertex c along n1 by delta turns T1 about the
  // edge by delta / h_c, h_c = |n1| / |e| its height over the edge.
  const double length = g.edge.norm();
  const Eigen::Vector3d e = g.edge / length;
  const Eigen::Vector3d u1 = g.n1 / g.n1.squaredNorm(), u2 = g.n2 / g.n2.squaredNorm();
  const Eigen::Vector3d a = x.col(0), b = x.col(1), c = x.col(2), d = x.col(3);
  HingeForces grad;
  grad.col(0) = -((c - b).dot(e) * u1 + (d - b).dot(e) * u2);
  grad.col(1) = (c - a).dot(e) * u1 + (d - a).dot(e) * u2;
  grad.col(2) = -length * u1;
  grad.col(3) = -length * u2;
  return grad;
}

}  // namespace

double dihedral_angle(const HingeNodes& x) { return angle_of(hinge_geometry(x)); }

HingeForces dihedral_angle_gradient(const HingeNodes& x) { return gradient_of(x, hinge_geometry(x)); }

std::vector<Hinge> make_hinges(const std::vector<Eigen::Vector3d>& reference_nodes,
                               const std::vector<std::array<unsigned int, 3>>& triangles, double bending_stiffness) {
  if (!(bending_stiffness > 0.0))
    throw std::invalid_argument("make_hinges: bending stiffness must be positive, got " +
                                std::to_string(bending_stiffness));
  // For each undirected edge: the triangle running it a->b (first) and b->a (second).
  struct EdgeTriangles {
    int forward = -1, backward = -1;
    unsigned int forward_opposite = 0, backward_opposite = 0;
  };
  std::map<std::pair<unsigned int, unsigned int>, EdgeTriangles> edges;
  for (unsigned int t = 0; t < triangles.size(); ++t)
    for (unsigned int k = 0; k < 3; ++k) {
      const unsigned int from = triangles[t][k], to = triangles[t][(k + 1) % 3], opposite = triangles[t][(k + 2) % 3];
      EdgeTriangles& et = edges[{std::min(from, to), std::max(from, to)}];
      const bool forward = from < to;
      int& slot = forward ? et.forward : et.backward;
      if (slot >= 0)
        throw std::invalid_argument("make_hinges: triangles " + std::to_string(slot) + " and " + std::to_string(t) +
                                    " run edge " + std::to_string(from) + "-" + std::to_string(to) +
                                    " in the same direction (inconsistent orientation or a non-manifold edge)");
      slot = static_cast<int>(t);
      (forward ? et.forward_opposite : et.backward_opposite) = opposite;
    }
  std::vector<Hinge> hinges;
  for (const auto& [edge, et] : edges) {
    if (et.forward < 0 || et.backward < 0) continue;  // a boundary edge has no hinge
    Hinge h;
    h.nodes = {edge.first, edge.second, et.forward_opposite, et.backward_opposite};
    HingeNodes X;
    for (int j = 0; j < 4; ++j) X.col(j) = reference_nodes[h.nodes[j]];
    const HingeGeometry g = hinge_geometry(X);
    const double area_sum = 0.5 * (g.n1.norm() + g.n2.norm());  // A1 + A2, |n| = 2A
    h.rest_angle = dihedral_angle(X);
    h.stiffness = 0.5 * bending_stiffness * g.edge.squaredNorm() / area_sum;
    hinges.push_back(h);
  }
  return hinges;
}

double hinge_forces(const Hinge& hinge, const HingeNodes& x, HingeForces& forces) {
  const HingeGeometry g = hinge_geometry(x);
  // theta - theta0 wrapped into [-pi, pi].
  const double change = std::remainder(angle_of(g) - hinge.rest_angle, 2.0 * M_PI);
  forces = -2.0 * hinge.stiffness * change * gradient_of(x, g);
  return hinge.stiffness * change * change;
}

HingeStiffness hinge_stiffness(const Hinge& hinge, const HingeNodes& x) {
  double shortest = std::numeric_limits<double>::max();
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) shortest = std::min(shortest, (x.col(i) - x.col(j)).norm());
  const double h = 1e-6 * shortest;
  HingeStiffness K;
  HingeForces plus, minus;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 3; ++i) {
      HingeNodes xp = x, xm = x;
      xp(i, j) += h;
      xm(i, j) -= h;
      hinge_forces(hinge, xp, plus);
      hinge_forces(hinge, xm, minus);
      const HingeForces column = -(plus - minus) / (2.0 * h);
      for (int n = 0; n < 4; ++n)
        for (int c = 0; c < 3; ++c) K(3 * n + c, 3 * j + i) = column(c, n);
    }
  return 0.5 * (K + K.transpose());  // W is smooth: the exact Hessian is symmetric
}

double hinge_frequency_squared_bound(const std::vector<Hinge>& hinges, const std::vector<Eigen::Vector3d>& nodes,
                                     const std::vector<double>& masses) {
  std::vector<double> row_sum(nodes.size(), 0.0);
  for (const Hinge& hinge : hinges) {
    HingeNodes x;
    for (int j = 0; j < 4; ++j) x.col(j) = nodes[hinge.nodes[j]];
    const HingeForces g = dihedral_angle_gradient(x);
    double sum = 0.0;
    for (int j = 0; j < 4; ++j) sum += g.col(j).norm();
    for (int j = 0; j < 4; ++j) row_sum[hinge.nodes[j]] += 2.0 * hinge.stiffness * g.col(j).norm() * sum;
  }
  double bound = 0.0;
  for (std::size_t n = 0; n < nodes.size(); ++n) bound = std::max(bound, row_sum[n] / masses[n]);
  return bound;
}

}  // namespace demfe::membrane_fe
