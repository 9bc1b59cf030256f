// Quasi-static implicit solve of the membrane (DESIGN §4, for verification and as an accuracy
// reference): Newton's method on the equilibrium of internal, pressure and external nodal forces,
// with the load stiffness of the follower pressure, the constrained node components held at their
// current positions. The linear systems are assembled in the numbering of the membrane's
// DoFHandler into a PETSc matrix and solved by MUMPS (LU: the follower-load stiffness makes the
// matrix non-symmetric). PETSc must be initialised (Utilities::MPI::MPI_InitFinalize).
#pragma once

#include "membrane_fe/membrane.h"

namespace demfe::membrane_fe {

struct QuasiStaticSettings {
  // Converged when the l2 norm of the free nodal forces is below tolerance * mu H sqrt(A0), the
  // force scale of the sleeve (mu H per unit stretch over the reference area A0).
  double tolerance = 1e-10;
  unsigned int max_iterations = 50;
  // Backtracking halvings of a Newton step that does not reduce the force norm.
  unsigned int max_line_search_halvings = 10;
};

struct QuasiStaticResult {
  unsigned int iterations = 0;
  double residual = 0.0;  // final l2 norm of the free nodal forces [N]
};

class QuasiStaticSolver {
 public:
  explicit QuasiStaticSolver(Membrane& membrane, const QuasiStaticSettings& settings = {});

  // Moves the free node components of the membrane to equilibrium under the pressure at `time`
  // and the external forces now applied, starting from the current positions; velocities are set
  // to zero. Throws std::runtime_error if Newton does not converge within the settings.
  QuasiStaticResult solve(double time);

 private:
  Membrane& membrane_;
  QuasiStaticSettings settings_;
};

}  // namespace demfe::membrane_fe
