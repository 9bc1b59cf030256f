#include "membrane_fe/quasi_static_solver.h"

#include <deal.II/base/index_set.h>
#include <deal.II/dofs/dof_tools.h>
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

QuasiStaticResult QuasiStaticSolver::solve(double time) {
  Membrane& m = membrane_;
  const dealii::DoFHandler<2, 3>& dof_handler = m.dof_handler();
  const unsigned int n_nodes = m.n_nodes();

  // Homogeneous constraints on the Newton increment of every constrained component.
  dealii::AffineConstraints<double> constraints;
  for (unsigned int n = 0; n < n_nodes; ++n)
    for (unsigned int c = 0; c < 3; ++c)
      if (m.is_constrained(n, c)) constraints.add_line(m.dof(n, c));
  constraints.close();

  const dealii::IndexSet all_dofs = dof_handler.locally_owned_dofs();
  dealii::DynamicSparsityPattern dsp(dof_handler.n_dofs());
  dealii::DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  dealii::PETScWrappers::MPI::SparseMatrix matrix;
  matrix.reinit(all_dofs, all_dofs, dsp, MPI_COMM_SELF);
  dealii::PETScWrappers::MPI::Vector rhs(all_dofs, MPI_COMM_SELF), increment(all_dofs, MPI_COMM_SELF);

  double total_area = 0.0;
  for (const auto& ref : m.triangle_references()) total_area += ref.area;
  const double force_scale = m.material().shear_modulus() * m.parameters().thickness * std::sqrt(total_area);
  const bool follower = m.parameters().pressure_load == PressureLoad::follower;

  std::vector<dealii::Tensor<1, 3>> zero_velocity(n_nodes);
  m.set_velocities(zero_velocity);
  m.compute_forces(time);
  double residual = free_force_norm(m);
  QuasiStaticResult result;
  const double p = m.pressure(time);
  std::vector<dealii::types::global_dof_index> dofs(9);
  dealii::FullMatrix<double> cell_matrix(9, 9);

  while (residual > settings_.tolerance * force_scale) {
    if (result.iterations == settings_.max_iterations)
      throw std::runtime_error("quasi-static Newton did not converge in " + std::to_string(result.iterations) +
                               " iterations at time " + format_number(time) + ": force norm " +
                               format_number(residual) + " N");
    ++result.iterations;
    // Tangent K_int - dF_pressure/dx and right-hand side: the total free nodal force (zero on
    // the constrained components, whose increment is zero).
    matrix = 0.0;
    rhs = 0.0;
    for (unsigned int t = 0; t < m.triangles().size(); ++t) {
      const TriangleReference& ref = m.triangle_references()[t];
      const TriangleNodes x = m.triangle_positions(t);
      TriangleStiffness K = internal_stiffness(ref, x, m.material(), m.parameters().thickness);
      if (follower && p != 0.0) K -= pressure_load_stiffness(x, p);
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int i = 0; i < 3; ++i) dofs[3 * a + i] = m.dof(ref.nodes[a], i);
      for (unsigned int r = 0; r < 9; ++r)
        for (unsigned int s = 0; s < 9; ++s) cell_matrix(r, s) = K(r, s);
      // Constrained rows and columns are left out, with a positive diagonal in their place.
      constraints.distribute_local_to_global(cell_matrix, dofs, matrix);
    }
    for (unsigned int n = 0; n < n_nodes; ++n)
      for (unsigned int c = 0; c < 3; ++c)
        if (!m.is_constrained(n, c)) rhs[m.dof(n, c)] = m.forces()[n][c];
    matrix.compress(dealii::VectorOperation::add);
    rhs.compress(dealii::VectorOperation::insert);

    dealii::SolverControl control(1, 0.0);
    dealii::PETScWrappers::SparseDirectMUMPS direct(control, MPI_COMM_SELF);
    direct.solve(matrix, increment, rhs);
    constraints.distribute(increment);

    // Backtracking: halve the step while the force norm grows.
    const std::vector<dealii::Point<3>> start = m.positions();
    double step = 1.0;
    for (unsigned int halving = 0;; ++halving) {
      std::vector<dealii::Point<3>> trial = start;
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int c = 0; c < 3; ++c)
          if (!m.is_constrained(n, c)) trial[n][c] += step * increment[m.dof(n, c)];
      m.set_positions(trial);
      bool collapsed = false;
      try {
        m.compute_forces(time);
      } catch (const std::runtime_error&) {
        collapsed = true;
      }
      const double trial_residual = collapsed ? std::numeric_limits<double>::infinity() : free_force_norm(m);
      if (trial_residual < residual || halving == settings_.max_line_search_halvings) {
        if (collapsed)
          throw std::runtime_error("quasi-static Newton step collapses a triangle at time " + format_number(time));
        residual = trial_residual;
        break;
      }
      step *= 0.5;
    }
  }
  m.set_velocities(zero_velocity);
  result.residual = residual;
  return result;
}

}  // namespace demfe::membrane_fe
