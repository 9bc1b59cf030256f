#include "membrane_fe/quasi_static_solver.h"

#include <deal.II/base/index_set.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/solver_control.h>

#include <petscsys.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "membrane_fe/format_number.h"

namespace demfe::membrane_fe {

namespace {

// Free nodal forces (total force with constrained components zeroed) and their l2 norm.
double free_force_norm(const Membrane& m) {
  double sum = 0.0;
  for (unsigned int n = 0; n < m.n_nodes(); ++n)
    for (unsigned int c = 0; c < 3; ++c)
      if (!m.is_constrained(n, c)) sum += m.forces()[n][c] * m.forces()[n][c];
  return std::sqrt(sum);
}

}  // namespace

QuasiStaticSolver::QuasiStaticSolver(Membrane& membrane, const QuasiStaticSettings& settings)
    : membrane_(membrane), settings_(settings) {
  if (!(settings.tolerance > 0.0))
    throw std::invalid_argument("quasi-static tolerance must be positive, got " + format_number(settings.tolerance));
  if (settings.max_iterations == 0) throw std::invalid_argument("quasi-static max_iterations must be positive, got 0");
  PetscBool petsc_ready = PETSC_FALSE;
  PetscInitialized(&petsc_ready);
  if (!petsc_ready)
    throw std::logic_error("QuasiStaticSolver needs PETSc initialised (dealii::Utilities::MPI::MPI_InitFinalize)");
}

QuasiStaticResult QuasiStaticSolver::solve(double time) { return newton(time, 0.0); }

QuasiStaticResult QuasiStaticSolver::solve_at_volume(double volume, double pressure_guess) {
  if (!(volume > 0.0) || !std::isfinite(volume))
    throw std::invalid_argument("quasi-static target volume must be positive, got " + format_number(volume) + " m^3");
  if (!std::isfinite(pressure_guess))
    throw std::invalid_argument("quasi-static pressure guess must be finite, got " + format_number(pressure_guess));
  membrane_.set_pressure([pressure_guess](double) { return pressure_guess; });
  return newton(0.0, volume);
}

QuasiStaticResult QuasiStaticSolver::newton(double time, double target_volume) {
  Membrane& m = membrane_;
  const unsigned int n_nodes = m.n_nodes();
  const bool volume_control = target_volume > 0.0;
  // With volume control the pressure is unknown number n_dofs, after the nodal components.
  const dealii::types::global_dof_index n_dofs = m.dof_handler().n_dofs();
  const dealii::types::global_dof_index pressure_dof = n_dofs;
  const dealii::types::global_dof_index n_unknowns = n_dofs + (volume_control ? 1 : 0);
  const bool follower = m.parameters().pressure_load == PressureLoad::follower;

  // Homogeneous constraints on the Newton increment of every constrained component.
  dealii::AffineConstraints<double> constraints;
  for (unsigned int n = 0; n < n_nodes; ++n)
    for (unsigned int c = 0; c < 3; ++c)
      if (m.is_constrained(n, c)) constraints.add_line(m.dof(n, c));
  constraints.close();

  // Couplings: the nodes of each triangle, of each bending hinge (whose two opposite nodes share
  // no triangle), and the pressure with every free component.
  std::vector<dealii::types::global_dof_index> triangle_dofs(9), hinge_dofs(12);
  auto gather_dofs = [&m](const auto& nodes, std::vector<dealii::types::global_dof_index>& dofs) {
    for (unsigned int a = 0; a < nodes.size(); ++a)
      for (unsigned int i = 0; i < 3; ++i) dofs[3 * a + i] = m.dof(nodes[a], i);
  };
  dealii::DynamicSparsityPattern dsp(n_unknowns);
  for (const auto& triangle : m.triangles()) {
    gather_dofs(triangle, triangle_dofs);
    constraints.add_entries_local_to_global(triangle_dofs, dsp, false);
  }
  for (const Hinge& hinge : m.hinges()) {
    gather_dofs(hinge.nodes, hinge_dofs);
    constraints.add_entries_local_to_global(hinge_dofs, dsp, false);
  }
  if (volume_control) {
    for (dealii::types::global_dof_index j = 0; j < n_dofs; ++j)
      if (!constraints.is_constrained(j)) {
        dsp.add(j, pressure_dof);
        dsp.add(pressure_dof, j);
      }
    dsp.add(pressure_dof, pressure_dof);
  }
  const dealii::IndexSet all_unknowns = dealii::complete_index_set(n_unknowns);
  dealii::PETScWrappers::MPI::SparseMatrix matrix;
  matrix.reinit(all_unknowns, all_unknowns, dsp, MPI_COMM_SELF);
  dealii::PETScWrappers::MPI::Vector rhs(all_unknowns, MPI_COMM_SELF), increment(all_unknowns, MPI_COMM_SELF);

  double total_area = 0.0;
  for (const auto& ref : m.triangle_references()) total_area += ref.area;
  const double force_scale = m.material().shear_modulus() * m.parameters().thickness * std::sqrt(total_area);

  std::vector<dealii::Tensor<1, 3>> zero_velocity(n_nodes);
  m.set_velocities(zero_velocity);
  double p = m.pressure(time);
  auto set_pressure = [&m, volume_control](double pressure) {
    if (volume_control) m.set_pressure([pressure](double) { return pressure; });
  };
  // Convergence measures: the free force norm and the relative volume error.
  struct Residual {
    double force = 0.0, volume = 0.0;
  };
  auto residual_now = [&]() {
    return Residual{free_force_norm(m),
                    volume_control ? std::abs(m.enclosed_volume() - target_volume) / target_volume : 0.0};
  };
  auto merit = [force_scale](const Residual& r) { return r.force / force_scale + r.volume; };
  m.compute_forces(time);
  Residual residual = residual_now();
  QuasiStaticResult result;
  dealii::FullMatrix<double> triangle_matrix(9, 9), hinge_matrix(12, 12);

  while (residual.force > settings_.tolerance * force_scale || residual.volume > settings_.tolerance) {
    if (result.iterations == settings_.max_iterations)
      throw std::runtime_error("quasi-static Newton did not converge in " + std::to_string(result.iterations) +
                               " iterations at time " + format_number(time) + ": force norm " +
                               format_number(residual.force) + " N" +
                               (volume_control ? ", volume error " + format_number(residual.volume) : ""));
    ++result.iterations;
    // Tangent K = K_int + K_bending - dF_pressure/dx and right-hand side: the total free nodal
    // force (zero on the constrained components, whose increment is zero).
    matrix = 0.0;
    rhs = 0.0;
    for (unsigned int t = 0; t < m.triangles().size(); ++t) {
      const TriangleReference& ref = m.triangle_references()[t];
      const TriangleNodes x = m.triangle_positions(t);
      TriangleStiffness K = internal_stiffness(ref, x, m.material(), m.parameters().thickness);
      if (follower && p != 0.0) K -= pressure_load_stiffness(x, p);
      gather_dofs(ref.nodes, triangle_dofs);
      for (unsigned int r = 0; r < 9; ++r)
        for (unsigned int c = 0; c < 9; ++c) triangle_matrix(r, c) = K(r, c);
      // Constrained rows and columns are left out, with a positive diagonal in their place.
      constraints.distribute_local_to_global(triangle_matrix, triangle_dofs, matrix);
    }
    for (const Hinge& hinge : m.hinges()) {
      const HingeStiffness K = hinge_stiffness(hinge, m.hinge_positions(hinge));
      gather_dofs(hinge.nodes, hinge_dofs);
      for (unsigned int r = 0; r < 12; ++r)
        for (unsigned int c = 0; c < 12; ++c) hinge_matrix(r, c) = K(r, c);
      constraints.distribute_local_to_global(hinge_matrix, hinge_dofs, matrix);
    }
    for (unsigned int n = 0; n < n_nodes; ++n)
      for (unsigned int c = 0; c < 3; ++c)
        if (!m.is_constrained(n, c)) rhs[m.dof(n, c)] = m.forces()[n][c];
    if (volume_control) {
      // Border: K dx - g dp = f and dV/dx . dx = V* - V, with g the pressure force per unit
      // pressure on the current (follower) or reference (dead) surface.
      const std::vector<dealii::Tensor<1, 3>> volume_gradient = m.volume_gradient();
      std::vector<dealii::Tensor<1, 3>> g(n_nodes);
      for (unsigned int t = 0; t < m.triangles().size(); ++t) {
        const TriangleForces unit =
            pressure_forces(follower ? m.triangle_positions(t) : m.reference_triangle_positions(t), 1.0);
        for (int a = 0; a < 3; ++a)
          for (unsigned int i = 0; i < 3; ++i) g[m.triangles()[t][a]][i] += unit(i, a);
      }
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int c = 0; c < 3; ++c)
          if (!m.is_constrained(n, c)) {
            matrix.add(m.dof(n, c), pressure_dof, -g[n][c]);
            matrix.add(pressure_dof, m.dof(n, c), volume_gradient[n][c]);
          }
      rhs[pressure_dof] = target_volume - m.enclosed_volume();
    }
    matrix.compress(dealii::VectorOperation::add);
    rhs.compress(dealii::VectorOperation::insert);

    dealii::SolverControl control(1, 0.0);
    dealii::PETScWrappers::SparseDirectMUMPS direct(control, MPI_COMM_SELF);
    direct.solve(matrix, increment, rhs);
    constraints.distribute(increment);

    // Backtracking: halve the step while the merit (force norm, volume error) grows.
    const std::vector<dealii::Point<3>> start = m.positions();
    const double start_pressure = p;
    const double pressure_increment = volume_control ? increment[pressure_dof] : 0.0;
    double step = 1.0;
    for (unsigned int halving = 0;; ++halving) {
      std::vector<dealii::Point<3>> trial = start;
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int c = 0; c < 3; ++c)
          if (!m.is_constrained(n, c)) trial[n][c] += step * increment[m.dof(n, c)];
      m.set_positions(trial);
      p = start_pressure + step * pressure_increment;
      set_pressure(p);
      bool collapsed = false;
      try {
        m.compute_forces(time);
      } catch (const std::runtime_error&) {
        collapsed = true;
      }
      const Residual trial_residual =
          collapsed ? Residual{std::numeric_limits<double>::infinity(), 0.0} : residual_now();
      if (merit(trial_residual) < merit(residual) || halving == settings_.max_line_search_halvings) {
        if (collapsed)
          throw std::runtime_error("quasi-static Newton step collapses a triangle at time " + format_number(time));
        residual = trial_residual;
        break;
      }
      step *= 0.5;
    }
  }
  m.set_velocities(zero_velocity);
  result.residual = residual.force;
  result.pressure = p;
  result.volume = m.enclosed_volume();
  return result;
}

}  // namespace demfe::membrane_fe
