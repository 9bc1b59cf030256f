#include "membrane_fe/output.h"

#include <deal.II/base/data_out_base.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_component_interpretation.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace demfe::membrane_fe {

namespace {

// Eigenvalues (larger first) of a 2x2 matrix with real eigenvalues.
std::pair<double, double> eigenvalues_2x2(const Eigen::Matrix2d& A) {
  const double half_trace = 0.5 * A.trace();
  const double root = std::sqrt(std::max(0.0, half_trace * half_trace - A.determinant()));
  return {half_trace + root, half_trace - root};
}

}  // namespace

TriangleState triangle_state(const Membrane& membrane, unsigned int triangle) {
  const TriangleReference& ref = membrane.triangle_references().at(triangle);
  const Eigen::Matrix<double, 3, 2> F = deformation_gradient(ref, membrane.triangle_positions(triangle));
  const Eigen::Matrix2d C = F.transpose() * F;
  TriangleState s;
  const auto [c1, c2] = eigenvalues_2x2(C);
  s.stretch_1 = std::sqrt(c1);
  s.stretch_2 = std::sqrt(c2);
  s.thickness_stretch = std::sqrt(NeoHookeanMembrane::c33(C));
  // The non-zero eigenvalues of sigma = F S F^T (J = 1) are those of S C.
  const auto [sigma1, sigma2] = eigenvalues_2x2(membrane.material().second_piola_kirchhoff(C) * C);
  s.stress_1 = sigma1;
  s.stress_2 = sigma2;
  s.state = membrane.material().state(C);
  return s;
}

MembraneOutput::MembraneOutput(const Membrane& membrane, std::string directory, std::string base_name)
    : membrane_(membrane),
      directory_(std::move(directory)),
      base_name_(std::move(base_name)),
      scalar_fe_(1),
      vector_fe_(dealii::FE_SimplexP<2, 3>(1), 3) {
  deformed_.copy_triangulation(membrane.triangulation());
  scalar_dofs_.reinit(deformed_);
  scalar_dofs_.distribute_dofs(scalar_fe_);
  vector_dofs_.reinit(deformed_);
  vector_dofs_.distribute_dofs(vector_fe_);
}

std::string MembraneOutput::write(double time) {
  const Membrane& m = membrane_;
  const unsigned int n_nodes = m.n_nodes();
  for (const auto& cell : deformed_.active_cell_iterators())
    for (const unsigned int v : cell->vertex_indices()) cell->vertex(v) = m.positions()[cell->vertex_index(v)];

  // Node numbering of the output DoFHandlers: DoF of (node, component).
  std::vector<unsigned int> scalar_dof(n_nodes);
  std::vector<std::array<unsigned int, 3>> vector_dof(n_nodes);
  {
    std::vector<dealii::types::global_dof_index> dofs(vector_fe_.n_dofs_per_cell());
    for (const auto& cell : vector_dofs_.active_cell_iterators()) {
      cell->get_dof_indices(dofs);
      for (unsigned int i = 0; i < dofs.size(); ++i) {
        const auto [component, vertex] = vector_fe_.system_to_component_index(i);
        vector_dof[cell->vertex_index(vertex)][component] = static_cast<unsigned int>(dofs[i]);
      }
    }
    std::vector<dealii::types::global_dof_index> sdofs(scalar_fe_.n_dofs_per_cell());
    for (const auto& cell : scalar_dofs_.active_cell_iterators()) {
      cell->get_dof_indices(sdofs);
      for (const unsigned int v : cell->vertex_indices()) scalar_dof[cell->vertex_index(v)] = static_cast<unsigned int>(sdofs[v]);
    }
  }

  // Outward area vector and current area share of each node: a third of each triangle's.
  std::vector<dealii::Tensor<1, 3>> area_vector(n_nodes);
  std::vector<double> area_share(n_nodes, 0.0);
  for (unsigned int t = 0; t < m.triangles().size(); ++t) {
    const auto& tri = m.triangles()[t];
    const dealii::Tensor<1, 3> n2 = dealii::cross_product_3d(m.positions()[tri[1]] - m.positions()[tri[0]],
                                                             m.positions()[tri[2]] - m.positions()[tri[0]]);
    for (const unsigned int a : tri) {
      area_vector[a] += n2;
      area_share[a] += n2.norm() / 6.0;
    }
  }

  dealii::Vector<double> displacement(vector_dofs_.n_dofs()), velocity(vector_dofs_.n_dofs()),
      external_force(vector_dofs_.n_dofs()), contact_pressure(scalar_dofs_.n_dofs());
  for (unsigned int n = 0; n < n_nodes; ++n) {
    for (unsigned int c = 0; c < 3; ++c) {
      displacement[vector_dof[n][c]] = m.positions()[n][c] - m.reference_positions()[n][c];
      velocity[vector_dof[n][c]] = m.velocities()[n][c];
      external_force[vector_dof[n][c]] = m.last_step_external_forces()[n][c];
    }
    const double norm = area_vector[n].norm();
    contact_pressure[scalar_dof[n]] =
        norm > 0.0 ? m.last_step_external_forces()[n] * (area_vector[n] / norm) / area_share[n] : 0.0;
  }

  const unsigned int n_cells = deformed_.n_active_cells();
  dealii::Vector<double> stretch_1(n_cells), stretch_2(n_cells), stretch_3(n_cells), stress_1(n_cells),
      stress_2(n_cells), thickness(n_cells), state(n_cells), pressure(n_cells);
  for (unsigned int t = 0; t < n_cells; ++t) {
    const TriangleState s = triangle_state(m, t);
    stretch_1[t] = s.stretch_1;
    stretch_2[t] = s.stretch_2;
    stretch_3[t] = s.thickness_stretch;
    stress_1[t] = s.stress_1;
    stress_2[t] = s.stress_2;
    thickness[t] = m.parameters().thickness * s.thickness_stretch;
    state[t] = static_cast<double>(static_cast<int>(s.state));
    pressure[t] = m.triangle_pressure(t, time);
  }

  dealii::DataOut<2, 3> out;
  out.attach_triangulation(deformed_);
  const std::vector<dealii::DataComponentInterpretation::DataComponentInterpretation> vector_kind(
      3, dealii::DataComponentInterpretation::component_is_part_of_vector);
  out.add_data_vector(vector_dofs_, displacement, std::vector<std::string>(3, "displacement"), vector_kind);
  out.add_data_vector(vector_dofs_, velocity, std::vector<std::string>(3, "velocity"), vector_kind);
  out.add_data_vector(vector_dofs_, external_force, std::vector<std::string>(3, "external_force"), vector_kind);
  out.add_data_vector(scalar_dofs_, contact_pressure, "contact_pressure");
  using Kind = dealii::DataOut<2, 3>::DataVectorType;
  out.add_data_vector(stretch_1, "stretch_1", Kind::type_cell_data);
  out.add_data_vector(stretch_2, "stretch_2", Kind::type_cell_data);
  out.add_data_vector(stretch_3, "thickness_stretch", Kind::type_cell_data);
  out.add_data_vector(stress_1, "stress_1", Kind::type_cell_data);
  out.add_data_vector(stress_2, "stress_2", Kind::type_cell_data);
  out.add_data_vector(thickness, "thickness", Kind::type_cell_data);
  out.add_data_vector(state, "tension_state", Kind::type_cell_data);
  out.add_data_vector(pressure, "applied_pressure", Kind::type_cell_data);
  out.build_patches();
  dealii::DataOutBase::VtkFlags flags;
  flags.time = time;
  // No date in the file: the same state gives the same bytes (a resumed run rewrites the files
  // of the interrupted one identically).
  flags.print_date_and_time = false;
  out.set_flags(flags);

  char index[16];
  std::snprintf(index, sizeof index, "_%05zu", records_.size());
  const std::string name = base_name_ + index + ".vtu";
  const std::string path = directory_ + "/" + name;
  std::ofstream vtu(path);
  if (!vtu) throw std::runtime_error("membrane output: cannot write " + path);
  out.write_vtu(vtu);
  records_.emplace_back(time, name);
  const std::string pvd_path = directory_ + "/" + base_name_ + ".pvd";
  std::ofstream pvd(pvd_path);
  if (!pvd) throw std::runtime_error("membrane output: cannot write " + pvd_path);
  dealii::DataOutBase::write_pvd_record(pvd, records_);
  return path;
}

}  // namespace demfe::membrane_fe
