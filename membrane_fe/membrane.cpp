#include "membrane_fe/membrane.h"

#include <deal.II/fe/fe_simplex_p.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "membrane_fe/format_number.h"

namespace demfe::membrane_fe {

namespace {
// Below this many triangles the element forces are computed on one thread. A triangle costs
// about 65 ns (docs/performance.md, "Membrane element forces"), so 512 of them take about 33 µs,
// many times the microsecond or so of entering a parallel region; the main job's sleeve (1768
// triangles) computes its forces 1.75 times faster on two threads.
constexpr std::size_t kParallelTriangles = 512;

Eigen::Vector3d to_eigen(const dealii::Tensor<1, 3>& t) { return {t[0], t[1], t[2]}; }
dealii::Tensor<1, 3> to_tensor(const Eigen::Vector3d& v) {
  dealii::Tensor<1, 3> t;
  for (unsigned int i = 0; i < 3; ++i) t[i] = v(i);
  return t;
}

std::vector<Eigen::Vector3d> eigen_positions(const std::vector<dealii::Point<3>>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(to_eigen(p));
  return out;
}

}  // namespace

Membrane::Membrane(const dealii::Triangulation<2, 3>& reference, const MembraneParameters& parameters)
    : parameters_(parameters),
      material_(NeoHookeanMembrane::from_young_modulus(parameters.young_modulus, parameters.wrinkling)),
      fe_(dealii::FE_SimplexP<2, 3>(1), 3) {
  parameters_.validate();
  triangulation_.copy_triangulation(reference);
  dof_handler_.reinit(triangulation_);
  dof_handler_.distribute_dofs(fe_);
  mesh_ = surface_mesh(triangulation_);
  if (mesh_.rings.size() != 2 && !mesh_.rings.empty())
    throw std::invalid_argument("membrane mesh must have two end rings (a sleeve) or none (a closed surface), got " +
                                std::to_string(mesh_.rings.size()));

  const unsigned int n = static_cast<unsigned int>(mesh_.nodes.size());
  node_dofs_.assign(n, {{0, 0, 0}});
  std::vector<dealii::types::global_dof_index> cell_dofs(fe_.n_dofs_per_cell());
  for (const auto& cell : dof_handler_.active_cell_iterators()) {
    cell->get_dof_indices(cell_dofs);
    for (unsigned int i = 0; i < fe_.n_dofs_per_cell(); ++i) {
      const auto [component, vertex] = fe_.system_to_component_index(i);
      node_dofs_[cell->vertex_index(vertex)][component] = cell_dofs[i];
    }
  }

  positions_ = mesh_.nodes;
  velocities_.assign(n, dealii::Tensor<1, 3>());
  forces_.assign(n, dealii::Tensor<1, 3>());
  pressure_forces_.assign(n, dealii::Tensor<1, 3>());
  external_forces_.assign(n, dealii::Tensor<1, 3>());
  constrained_.assign(n, {{false, false, false}});
  prescribed_velocities_.assign(n, dealii::Tensor<1, 3>());
  masses_.assign(n, 0.0);
  references_.reserve(mesh_.triangles.size());
  for (unsigned int t = 0; t < mesh_.triangles.size(); ++t) {
    references_.push_back(make_triangle_reference(mesh_.triangles[t], triangle_positions(t)));
    // Lumped mass: a third of the triangle's mass rho H A0 on each node.
    for (const unsigned int a : mesh_.triangles[t])
      masses_[a] += parameters_.density * parameters_.thickness * references_.back().area / 3.0;
  }
  if (parameters_.bending == Bending::discrete_hinge)
    hinges_ = make_hinges(eigen_positions(mesh_.nodes), mesh_.triangles, parameters_.bending_stiffness());
  built_references_ = references_;
  hoop_growth_.assign(references_.size(), 1.0);
  if (material_.wrinkling() != Wrinkling::none) {
    reference_stiffness_bound_.resize(references_.size());
    for (unsigned int t = 0; t < references_.size(); ++t) reference_stiffness_bound_[t] = reference_stiffness_bound(t);
  }
  // Edge neighbours of every triangle, for the fold check in compute_forces.
  std::map<std::pair<unsigned int, unsigned int>, unsigned int> first_on_edge;
  triangle_neighbours_.assign(mesh_.triangles.size(), {{0, 0, 0}});
  neighbour_counts_.assign(mesh_.triangles.size(), 0);
  for (unsigned int t = 0; t < mesh_.triangles.size(); ++t)
    for (int e = 0; e < 3; ++e) {
      const unsigned int a = mesh_.triangles[t][e], b = mesh_.triangles[t][(e + 1) % 3];
      const auto [it, inserted] = first_on_edge.emplace(std::minmax(a, b), t);
      if (!inserted) {
        triangle_neighbours_[t][neighbour_counts_[t]++] = it->second;
        triangle_neighbours_[it->second][neighbour_counts_[it->second]++] = t;
      }
    }
  current_normals_.resize(mesh_.triangles.size());
  // Corners (3 t + a) of every node, in ascending triangle order, for the gather of the forces.
  node_corner_start_.assign(n_nodes() + 1, 0);
  for (const auto& tri : mesh_.triangles)
    for (const unsigned int node : tri) ++node_corner_start_[node + 1];
  for (unsigned int k = 0; k < n_nodes(); ++k) node_corner_start_[k + 1] += node_corner_start_[k];
  node_corners_.resize(3 * mesh_.triangles.size());
  std::vector<std::size_t> next(node_corner_start_.begin(), node_corner_start_.end() - 1);
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t)
    for (std::size_t a = 0; a < 3; ++a) node_corners_[next[mesh_.triangles[t][a]]++] = 3 * t + a;
}

void Membrane::grow_reference(unsigned int t) {
  // Grown reference edges G Dm, so Dm^-1 -> Dm^-1 G^-1 with G^-1 = I + (1/g - 1) e e^T.
  const Eigen::Vector2d& e = hoop_directions_[t];
  const double g = hoop_growth_[t];
  const Eigen::Matrix2d g_inverse = Eigen::Matrix2d::Identity() + (1.0 / g - 1.0) * e * e.transpose();
  references_[t].dm_inverse = built_references_[t].dm_inverse * g_inverse;
  references_[t].area = built_references_[t].area * g;
  if (!reference_stiffness_bound_.empty()) reference_stiffness_bound_[t] = reference_stiffness_bound(t);
}

double Membrane::reference_stiffness_bound(unsigned int t) const {
  const NeoHookeanMembrane elastic(material_.shear_modulus(), Wrinkling::none);
  Eigen::SelfAdjointEigenSolver<TriangleStiffness> eig;
  eig.compute(internal_stiffness(references_[t], reference_triangle_positions(t), elastic, parameters_.thickness),
              Eigen::EigenvaluesOnly);
  return eig.eigenvalues().maxCoeff();
}

void Membrane::compute_hoop_directions() {
  hoop_directions_.resize(references_.size());
  for (unsigned int t = 0; t < references_.size(); ++t) {
    // Frame basis Q = E Dm^-1 (3x2) maps frame coordinates to space; e_theta = (-y, x, 0)/r at
    // the centroid, expressed in the frame as Q^T e_theta.
    const TriangleNodes X = reference_triangle_positions(t);
    const Eigen::Vector3d c = X.rowwise().mean();
    Eigen::Matrix<double, 3, 2> edges;
    edges.col(0) = X.col(1) - X.col(0);
    edges.col(1) = X.col(2) - X.col(0);
    const Eigen::Matrix<double, 3, 2> q = edges * built_references_[t].dm_inverse;
    hoop_directions_[t] = (q.transpose() * Eigen::Vector3d(-c.y(), c.x(), 0.0).normalized()).normalized();
  }
}

std::vector<unsigned int> Membrane::hoop_bands(double band_height, unsigned int& band_count) const {
  if (mesh_.rings.size() != 2) throw std::logic_error("Membrane::relieve_hoop_tension: the membrane is not a sleeve");
  if (!(band_height > 0.0)) throw std::invalid_argument("Membrane::relieve_hoop_tension: band height must be positive");
  const unsigned int n = static_cast<unsigned int>(references_.size());
  double z_min = std::numeric_limits<double>::max();
  std::vector<double> z_centroid(n);
  for (unsigned int t = 0; t < n; ++t) {
    z_centroid[t] = reference_triangle_positions(t).row(2).mean();
    z_min = std::min(z_min, z_centroid[t]);
  }
  std::vector<unsigned int> band(n);
  band_count = 0;
  for (unsigned int t = 0; t < n; ++t) {
    band[t] = static_cast<unsigned int>((z_centroid[t] - z_min) / band_height);
    band_count = std::max(band_count, band[t] + 1);
  }
  return band;
}

unsigned int Membrane::grow_bands(const std::vector<unsigned int>& band, const std::vector<bool>& grow, double increment) {
  for (unsigned int t = 0; t < band.size(); ++t)
    if (grow[band[t]]) {
      hoop_growth_[t] *= 1.0 + increment;
      grow_reference(t);
    }
  return static_cast<unsigned int>(std::count(grow.begin(), grow.end(), true));
}

unsigned int Membrane::relieve_hoop_tension(double threshold, double increment, double band_height) {
  unsigned int bands = 0;
  const std::vector<unsigned int> band = hoop_bands(band_height, bands);
  if (hoop_directions_.empty()) compute_hoop_directions();
  std::vector<double> stretch_sum(bands, 0.0), count(bands, 0.0);
  for (unsigned int t = 0; t < band.size(); ++t) {
    stretch_sum[band[t]] += (deformation_gradient(references_[t], triangle_positions(t)) * hoop_directions_[t]).norm();
    count[band[t]] += 1.0;
  }
  std::vector<bool> grow(bands);
  for (unsigned int b = 0; b < bands; ++b) grow[b] = count[b] > 0.0 && stretch_sum[b] / count[b] > 1.0 + threshold;
  return grow_bands(band, grow, increment);
}

unsigned int Membrane::relieve_hoop_tension_by_force(double tolerance, double increment, double band_height,
                                                     double pressure) {
  unsigned int bands = 0;
  const std::vector<unsigned int> band = hoop_bands(band_height, bands);
  if (hoop_directions_.empty()) compute_hoop_directions();
  if (!(pressure > 0.0)) return 0;
  std::vector<double> tension_area(bands, 0.0), radius_area(bands, 0.0), area(bands, 0.0);
  for (unsigned int t = 0; t < band.size(); ++t) {
    const TriangleNodes x = triangle_positions(t);
    const Eigen::Matrix<double, 3, 2> F = deformation_gradient(references_[t], x);
    const Eigen::Matrix2d C = F.transpose() * F;
    const Eigen::Vector3d normal = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0));
    const double a = 0.5 * normal.norm();
    if (!(a > 0.0)) continue;
    const Eigen::Vector3d n = normal.normalized();
    const Eigen::Vector3d c = x.rowwise().mean();
    const double r = std::hypot(c.x(), c.y());
    Eigen::Vector3d e = Eigen::Vector3d(-c.y(), c.x(), 0.0);
    e -= e.dot(n) * n;
    if (!(e.norm() > 0.0)) continue;  // a triangle lying across the hoop direction carries no hoop force
    e.normalize();
    // Cauchy stress sigma = F S F^T (J = 1), current thickness h = H lambda_3.
    const Eigen::Matrix3d sigma = F * material_.second_piola_kirchhoff(C) * F.transpose();
    const double h = parameters_.thickness * std::sqrt(NeoHookeanMembrane::c33(C));
    tension_area[band[t]] += h * e.dot(sigma * e) * a;
    radius_area[band[t]] += r * a;
    area[band[t]] += a;
  }
  std::vector<bool> grow(bands);
  for (unsigned int b = 0; b < bands; ++b)
    grow[b] = area[b] > 0.0 && tension_area[b] > tolerance * pressure * radius_area[b];
  return grow_bands(band, grow, increment);
}

void Membrane::internal_and_unit_pressure_forces(unsigned int t, const TriangleNodes& x, TriangleForces& internal,
                                                 TriangleForces& unit_pressure) const {
  internal_forces(references_[t], x, material_, parameters_.thickness, internal);
  unit_pressure =
      pressure_forces(parameters_.pressure_load == PressureLoad::follower ? x : reference_triangle_positions(t), 1.0);
}

double Membrane::correct_pressure_for_hoop_tension(double band_height) {
  unsigned int bands = 0;
  const std::vector<unsigned int> band = hoop_bands(band_height, bands);
  // Per band, the inward radial resultant of the elements' internal forces, I = -sum f_a.e_r(x_a)
  // [N], and that of a unit pressure, P = -sum f_a(p = 1).e_r(x_a) [m^2] (the band's area
  // projected on the radial directions), each force taken along its own node's radial
  // direction, as the grains' reaction on the nodes is measured (measured_radial_stress). In
  // equilibrium the grains carry p P + I on the band; loaded with p - I/P they carry p P. A
  // triangle's forces sum to zero, so I comes only from the turn of e_r around the axis: the
  // hoop tension, projected exactly however steeply the sleeve drapes into the voids.
  std::vector<double> inward(bands, 0.0), projected(bands, 0.0);
  TriangleForces internal, unit_pressure;
  for (unsigned int t = 0; t < band.size(); ++t) {
    const TriangleNodes x = triangle_positions(t);
    internal_and_unit_pressure_forces(t, x, internal, unit_pressure);
    for (int a = 0; a < 3; ++a) {
      const double rho = std::hypot(x(0, a), x(1, a));
      if (!(rho > 0.0)) continue;
      const Eigen::Vector3d e_r(x(0, a) / rho, x(1, a) / rho, 0.0);
      inward[band[t]] -= internal.col(a).dot(e_r);
      projected[band[t]] -= unit_pressure.col(a).dot(e_r);
    }
  }
  pressure_corrections_.assign(3 * band.size(), 0.0);
  double largest = 0.0;
  for (unsigned int t = 0; t < band.size(); ++t) {
    const unsigned int b = band[t];
    const double correction = projected[b] > 0.0 ? std::max(0.0, inward[b] / projected[b]) : 0.0;
    for (int a = 0; a < 3; ++a) pressure_corrections_[3 * t + a] = correction;
    largest = std::max(largest, correction);
  }
  return largest;
}

double Membrane::correct_pressure_for_membrane_tension(double band_height, double z_low, double z_high) {
  // The local part: each band's own hoop tension, as correct_pressure_for_hoop_tension.
  correct_pressure_for_hoop_tension(band_height);
  const std::vector<double> hoop = pressure_corrections_;
  const unsigned int n = n_nodes();
  std::vector<bool> inside(n);
  std::vector<Eigen::Vector3d> e_r(n, Eigen::Vector3d::Zero());
  for (unsigned int a = 0; a < n; ++a) {
    const double rho = std::hypot(positions_[a][0], positions_[a][1]);
    inside[a] = positions_[a][2] >= z_low && positions_[a][2] <= z_high && rho > 0.0;
    if (inside[a]) e_r[a] = Eigen::Vector3d(positions_[a][0] / rho, positions_[a][1] / rho, 0.0);
  }
  // Over the nodes between the faces: the inward radial resultant of all the internal forces on
  // them, I [N]; the projected area, P [m^2]; and what the band corrections take out there, H [N].
  double inward = 0.0, projected = 0.0, hoop_load = 0.0;
  TriangleForces fe, fu;
  for (unsigned int t = 0; t < references_.size(); ++t) {
    internal_and_unit_pressure_forces(t, triangle_positions(t), fe, fu);
    for (int a = 0; a < 3; ++a) {
      const unsigned int node = references_[t].nodes[a];
      if (!inside[node]) continue;
      inward -= fe.col(a).dot(e_r[node]);
      const double share = -fu.col(a).dot(e_r[node]);
      projected += share;
      hoop_load += hoop[3 * t + a] * share;
    }
  }
  HingeForces fh;
  for (const Hinge& hinge : hinges_) {
    hinge_forces(hinge, hinge_positions(hinge), fh);
    for (int j = 0; j < 4; ++j)
      if (inside[hinge.nodes[j]]) inward -= fh.col(j).dot(e_r[hinge.nodes[j]]);
  }
  // The rest, spread evenly: (I - H)/P on every corner between the faces.
  const double uniform = projected > 0.0 ? (inward - hoop_load) / projected : 0.0;
  double largest = 0.0;
  for (unsigned int t = 0; t < references_.size(); ++t)
    for (int a = 0; a < 3; ++a) {
      double& c = pressure_corrections_[3 * t + a];
      c = inside[references_[t].nodes[a]] ? hoop[3 * t + a] + uniform : 0.0;
      largest = std::max(largest, std::abs(c));
    }
  return largest;
}

double Membrane::triangle_pressure(unsigned int t, double time) const {
  const double p = pressure(time);
  return (corrected_pressure(t, 0, p) + corrected_pressure(t, 1, p) + corrected_pressure(t, 2, p)) / 3.0;
}

double Membrane::corrected_pressure(unsigned int t, int a, double p) const {
  if (pressure_corrections_.empty() || !(p > 0.0)) return p;
  return std::clamp(p - pressure_corrections_[3 * t + a], 0.0, 2.0 * p);
}

const std::vector<unsigned int>& Membrane::ring_nodes(unsigned int ring) const {
  if (ring >= mesh_.rings.size())
    throw std::invalid_argument("ring must be 0 (bottom) or 1 (top), got " + std::to_string(ring));
  return mesh_.rings[ring];
}

void Membrane::check_node(unsigned int node, const char* what) const {
  if (node >= n_nodes())
    throw std::invalid_argument(std::string(what) + ": node " + std::to_string(node) + " out of range (" +
                                std::to_string(n_nodes()) + " nodes)");
}

void Membrane::set_positions(const std::vector<dealii::Point<3>>& positions) {
  if (positions.size() != positions_.size())
    throw std::invalid_argument("set_positions: positions has " + std::to_string(positions.size()) +
                                " entries for " + std::to_string(n_nodes()) + " nodes");
  positions_ = positions;
  have_last_step_ = false;
}

void Membrane::set_velocities(const std::vector<dealii::Tensor<1, 3>>& velocities) {
  if (velocities.size() != velocities_.size())
    throw std::invalid_argument("set_velocities: velocities has " + std::to_string(velocities.size()) +
                                " entries for " + std::to_string(n_nodes()) + " nodes");
  velocities_ = velocities;
}

void Membrane::set_pressure(std::function<double(double)> pressure_of_time) { pressure_ = std::move(pressure_of_time); }

void Membrane::constrain(unsigned int node, unsigned int component, double velocity) {
  check_node(node, "constrain");
  if (component > 2) throw std::invalid_argument("constrain: component must be 0, 1 or 2, got " + std::to_string(component));
  constrained_[node][component] = true;
  prescribed_velocities_[node][component] = velocity;
}

void Membrane::clamp_ring(unsigned int ring) {
  for (const unsigned int n : ring_nodes(ring))
    for (unsigned int c = 0; c < 3; ++c) constrain(n, c, prescribed_velocities_[n][c]);
}

void Membrane::set_ring_velocity(unsigned int ring, const dealii::Tensor<1, 3>& velocity) {
  for (const unsigned int n : ring_nodes(ring))
    for (unsigned int c = 0; c < 3; ++c)
      if (constrained_[n][c]) prescribed_velocities_[n][c] = velocity[c];
}

void Membrane::add_external_force(unsigned int node, const dealii::Tensor<1, 3>& force) {
  check_node(node, "add_external_force");
  external_forces_[node] += force;
}

void Membrane::clear_external_forces() {
  for (auto& f : external_forces_) f = dealii::Tensor<1, 3>();
}

TriangleNodes Membrane::triangle_positions(unsigned int t) const {
  TriangleNodes x;
  for (int a = 0; a < 3; ++a) x.col(a) = to_eigen(positions_[mesh_.triangles[t][a]]);
  return x;
}

HingeNodes Membrane::hinge_positions(const Hinge& hinge) const {
  HingeNodes x;
  for (int j = 0; j < 4; ++j) x.col(j) = to_eigen(positions_[hinge.nodes[j]]);
  return x;
}

TriangleNodes Membrane::reference_triangle_positions(unsigned int t) const {
  TriangleNodes x;
  for (int a = 0; a < 3; ++a) x.col(a) = to_eigen(mesh_.nodes[mesh_.triangles[t][a]]);
  return x;
}

void Membrane::compute_forces(double time) {
  const double p = pressure(time);
  const std::size_t nt = references_.size();
  element_forces_.resize(nt);
  element_pressure_forces_.resize(nt);
  element_energy_.resize(nt);
  element_area_ratio_.resize(nt);
  element_loaded_.resize(nt);
  // Each triangle's corner forces depend on its own nodes only, so the triangles run on all
  // threads; nothing in here throws (a collapsed triangle is reported below, in order).
  const auto element = [&](std::size_t t) {
    const TriangleReference& ref = references_[t];
    const TriangleNodes x = triangle_positions(static_cast<unsigned int>(t));
    const Eigen::Vector3d twice_area = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0));
    const double area_ratio = 0.5 * twice_area.norm() / ref.area;
    element_area_ratio_[t] = area_ratio;
    current_normals_[t] = twice_area.normalized();
    element_loaded_[t] = 0;
    if (!(area_ratio > 1e-6)) return;
    element_energy_[t] = internal_forces(ref, x, material_, parameters_.thickness, element_forces_[t]);
    const unsigned int tu = static_cast<unsigned int>(t);
    const std::array<double, 3> p_t = {corrected_pressure(tu, 0, p), corrected_pressure(tu, 1, p),
                                       corrected_pressure(tu, 2, p)};
    if (p_t[0] != 0.0 || p_t[1] != 0.0 || p_t[2] != 0.0) {
      // Dead load: the pressure on the reference surface, fixed in direction and magnitude.
      const TriangleNodes surface =
          parameters_.pressure_load == PressureLoad::follower ? x : reference_triangle_positions(tu);
      // Each corner takes its share of the load at its own corrected pressure.
      const bool uniform = p_t[0] == p_t[1] && p_t[1] == p_t[2];
      const TriangleForces fp = pressure_forces(surface, p_t[0]);
      for (int a = 0; a < 3; ++a)
        element_pressure_forces_[t].col(a) =
            uniform || a == 0 ? Eigen::Vector3d(fp.col(a)) : Eigen::Vector3d(pressure_forces(surface, p_t[a]).col(a));
      element_loaded_[t] = 1;
    }
  };
  const bool parallel = nt > kParallelTriangles;
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t t = 0; t < nt; ++t) element(t);

  double elastic = 0.0, min_ratio = std::numeric_limits<double>::max();
  for (std::size_t t = 0; t < nt; ++t) {
    min_ratio = std::min(min_ratio, element_area_ratio_[t]);
    if (!(element_area_ratio_[t] > 1e-6))
      throw std::runtime_error("membrane triangle " + std::to_string(t) + " has collapsed: area ratio " +
                               format_number(element_area_ratio_[t]) + " at time " + format_number(time));
    elastic += element_energy_[t];
  }
  // Each node gathers its corners in ascending triangle order, the order of a serial sweep
  // over the triangles, so the sums do not depend on the thread count.
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t n = 0; n < node_corner_start_.size() - 1; ++n) {
    dealii::Tensor<1, 3> f, fp;
    for (std::size_t e = node_corner_start_[n]; e < node_corner_start_[n + 1]; ++e) {
      const std::size_t t = node_corners_[e] / 3;
      const int a = static_cast<int>(node_corners_[e] % 3);
      f += to_tensor(element_forces_[t].col(a));
      if (element_loaded_[t]) fp += to_tensor(element_pressure_forces_[t].col(a));
    }
    forces_[n] = f;
    pressure_forces_[n] = fp;
  }
  // Inverted: the triangle faces against the surface around it, its normal pointing away from
  // the sum of its edge neighbours' normals (a node pushed through the opposite edge, or a sheet
  // folded flat onto itself). Against the reference normal instead, a sleeve lying flat on a
  // platen face (turned by 90 degrees, as next to the end rings at large strain) would count.
  unsigned int inverted = 0, first_inverted = static_cast<unsigned int>(nt);
#pragma omp parallel for schedule(static) reduction(+ : inverted) reduction(min : first_inverted) if (parallel)
  for (std::size_t t = 0; t < nt; ++t) {
    Eigen::Vector3d around = Eigen::Vector3d::Zero();
    for (unsigned int k = 0; k < neighbour_counts_[t]; ++k) around += current_normals_[triangle_neighbours_[t][k]];
    if (neighbour_counts_[t] == 0) around = references_[t].normal;
    if (current_normals_[t].dot(around) <= 0.0) {
      ++inverted;
      first_inverted = std::min(first_inverted, static_cast<unsigned int>(t));
    }
  }
  if (inverted == 0) first_inverted = 0;
  double bending = 0.0;
  HingeForces fh;
  for (const Hinge& hinge : hinges_) {
    const HingeNodes x = hinge_positions(hinge);
    bending += hinge_forces(hinge, x, fh);
    for (int j = 0; j < 4; ++j) forces_[hinge.nodes[j]] += to_tensor(fh.col(j));
  }
  for (unsigned int n = 0; n < n_nodes(); ++n) forces_[n] += pressure_forces_[n] + external_forces_[n];

  if (have_last_step_)
    for (unsigned int n = 0; n < n_nodes(); ++n) {
      energy_.pressure_work += 0.5 * (last_pressure_forces_[n] + pressure_forces_[n]) * last_increment_[n];
      energy_.external_work += 0.5 * (last_external_forces_[n] + external_forces_[n]) * last_increment_[n];
    }
  energy_.time = time;
  energy_.elastic = elastic + bending;
  energy_.bending = bending;
  min_area_ratio_ = min_ratio;
  inverted_triangles_ = inverted;
  first_inverted_triangle_ = first_inverted;
}

void Membrane::advance(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("advance: dt must be positive, got " + format_number(dt));
  const double a = 0.5 * parameters_.damping * dt;
  last_increment_.resize(n_nodes());
  double kinetic = 0.0, damping_power = 0.0;
  for (unsigned int n = 0; n < n_nodes(); ++n) {
    const dealii::Tensor<1, 3> v_old = velocities_[n];
    dealii::Tensor<1, 3>& v = velocities_[n];
    for (unsigned int c = 0; c < 3; ++c)
      v[c] = constrained_[n][c] ? prescribed_velocities_[n][c]
                                : ((1.0 - a) * v_old[c] + dt * forces_[n][c] / masses_[n]) / (1.0 + a);
    const dealii::Tensor<1, 3> v_on_step = 0.5 * (v_old + v);
    kinetic += 0.5 * masses_[n] * v_on_step.norm_square();
    for (unsigned int c = 0; c < 3; ++c)
      if (!constrained_[n][c]) damping_power -= parameters_.damping * masses_[n] * v_on_step[c] * v_on_step[c];
    last_increment_[n] = dt * v;
    positions_[n] += last_increment_[n];
  }
  energy_.kinetic = kinetic;
  energy_.damping_work += damping_power * dt;
  last_pressure_forces_ = pressure_forces_;
  last_external_forces_ = external_forces_;
  have_last_step_ = true;
  clear_external_forces();
}

void Membrane::support_node_at_height(unsigned int node, double z, double vz) {
  if (node >= n_nodes()) throw std::invalid_argument("support_node_at_height: no node " + std::to_string(node));
  if (!last_increment_.empty()) last_increment_[node][2] += z - positions_[node][2];
  positions_[node][2] = z;
  velocities_[node][2] = vz;
}

void Membrane::support_node_at_radius(unsigned int node, double radius) {
  if (node >= n_nodes()) throw std::invalid_argument("support_node_at_radius: no node " + std::to_string(node));
  dealii::Point<3>& x = positions_[node];
  const double r = std::hypot(x[0], x[1]);
  if (!(r > 0.0)) return;  // on the axis: no radial direction to push along
  const dealii::Tensor<1, 3> e_r({x[0] / r, x[1] / r, 0.0});
  const dealii::Tensor<1, 3> move = (radius - r) * e_r;
  if (!last_increment_.empty()) last_increment_[node] += move;
  x += move;
  dealii::Tensor<1, 3>& v = velocities_[node];
  const double v_r = v * e_r;
  if (v_r < 0.0) v -= v_r * e_r;
}

void Membrane::step(double time, double dt) {
  compute_forces(time);
  advance(dt);
}

double Membrane::stable_time_step() const {
  // Per triangle the larger of two stiffness bounds: the tangent of the membrane's own law in
  // the current configuration, and the elastic law's at the reference. The first follows a
  // stretched taut triangle; the second stands for a wrinkled or slack one, which carries
  // (almost) nothing now but stiffens to about its reference value when pulled taut again.
  // The elastic law at the current shape would not do for a slack triangle: crumpled to a tenth
  // of its area its C33 = (A0/A)^2 makes it a hundred times stiffer than any state it can carry
  // under tension-field theory, and the step a tenth of what it needs to be (measured in the
  // main job's shear, docs/triaxial.md).
  // The second bound is cached per triangle (reference_stiffness_bound_).
  // The triangles' bounds are independent and their maximum does not depend on the order: on
  // all threads above kParallelTriangles.
  double omega_squared_max = 0.0;
  const std::size_t nt = references_.size();
#pragma omp parallel for schedule(static) reduction(max : omega_squared_max) if (nt > kParallelTriangles)
  for (std::size_t t = 0; t < nt; ++t) {
    const TriangleReference& ref = references_[t];
    Eigen::SelfAdjointEigenSolver<TriangleStiffness> eig;
    eig.compute(internal_stiffness(ref, triangle_positions(static_cast<unsigned int>(t)), material_, parameters_.thickness),
                Eigen::EigenvaluesOnly);
    double lambda_max = eig.eigenvalues().maxCoeff();
    if (!reference_stiffness_bound_.empty()) lambda_max = std::max(lambda_max, reference_stiffness_bound_[t]);
    // The lumped masses stay those of the reference as built (hoop relief grows the reference,
    // not the material).
    const double element_node_mass = parameters_.density * parameters_.thickness * built_references_[t].area / 3.0;
    omega_squared_max = std::max(omega_squared_max, lambda_max / element_node_mass);
  }
  // The hinges add their own bound (the largest eigenvalue of a sum is at most the sum of the
  // largest eigenvalues, Weyl).
  if (!hinges_.empty()) omega_squared_max += hinge_frequency_squared_bound(hinges_, eigen_positions(positions_), masses_);
  return 2.0 / std::sqrt(omega_squared_max);
}

double Membrane::enclosed_volume() const {
  return membrane_fe::enclosed_volume(positions_, mesh_.triangles, mesh_.rings);
}

double Membrane::volume_rate() const {
  return enclosed_volume_rate(positions_, velocities_, mesh_.triangles, mesh_.rings);
}

std::vector<dealii::Tensor<1, 3>> Membrane::volume_gradient() const {
  return enclosed_volume_gradient(positions_, mesh_.triangles, mesh_.rings);
}

double Membrane::elastic_energy() const {
  double energy = 0.0;
  TriangleForces fe;
  for (unsigned int t = 0; t < references_.size(); ++t)
    energy += internal_forces(references_[t], triangle_positions(t), material_, parameters_.thickness, fe);
  HingeForces fh;
  for (const Hinge& hinge : hinges_) energy += hinge_forces(hinge, hinge_positions(hinge), fh);
  return energy;
}

MembraneRunState Membrane::state() const {
  return {positions_,       velocities_,           forces_,           pressure_forces_,
          external_forces_, prescribed_velocities_, last_pressure_forces_, last_external_forces_,
          last_increment_,  have_last_step_,        energy_,           min_area_ratio_,
          inverted_triangles_, hoop_growth_,          pressure_corrections_};
}

void Membrane::set_state(const MembraneRunState& s) {
  const std::size_t n = positions_.size();
  for (const std::size_t size : {s.positions.size(), s.velocities.size(), s.forces.size(), s.pressure_forces.size(),
                                 s.external_forces.size(), s.prescribed_velocities.size()})
    if (size != n)
      throw std::invalid_argument("Membrane::set_state: state has " + std::to_string(size) + " node values for " +
                                  std::to_string(n) + " nodes");
  positions_ = s.positions;
  velocities_ = s.velocities;
  forces_ = s.forces;
  pressure_forces_ = s.pressure_forces;
  external_forces_ = s.external_forces;
  prescribed_velocities_ = s.prescribed_velocities;
  last_pressure_forces_ = s.last_pressure_forces;
  last_external_forces_ = s.last_external_forces;
  last_increment_ = s.last_increment;
  have_last_step_ = s.have_last_step;
  energy_ = s.energy;
  min_area_ratio_ = s.min_area_ratio;
  inverted_triangles_ = s.inverted_triangles;
  if (!s.hoop_growth.empty()) {
    if (s.hoop_growth.size() != references_.size())
      throw std::invalid_argument("Membrane::set_state: state has " + std::to_string(s.hoop_growth.size()) +
                                  " hoop growth factors for " + std::to_string(references_.size()) + " triangles");
    hoop_growth_ = s.hoop_growth;
    bool grown = false;
    for (const double g : hoop_growth_) grown = grown || g != 1.0;
    if (grown) {
      compute_hoop_directions();
      for (unsigned int t = 0; t < references_.size(); ++t) grow_reference(t);
    }
  }
  if (!s.pressure_corrections.empty() && s.pressure_corrections.size() != 3 * references_.size())
    throw std::invalid_argument("Membrane::set_state: state has " + std::to_string(s.pressure_corrections.size()) +
                                " pressure corrections for " + std::to_string(references_.size()) + " triangles");
  pressure_corrections_ = s.pressure_corrections;
}

}  // namespace demfe::membrane_fe
