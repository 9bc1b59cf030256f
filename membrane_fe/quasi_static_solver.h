// Quasi-static implicit solve of the membrane (DESIGN §4, for verification and as an accuracy
// reference): Newton's method on the equilibrium of internal (membrane and bending), pressure and
// external nodal forces, with the load stiffness of the follower pressure, the constrained node
// components held at their current positions. Either the pressure is given (solve) or the
// enclosed volume, the pressure then being one more unknown (solve_at_volume: the bordered
// system [K -g; dV/dx^T 0], g the pressure force per unit pressure, which passes pressure
// maxima such as the limit point of an inflated balloon). The linear systems are assembled in the
// numbering of the membrane's DoFHandler (the pressure after the last DoF) into a PETSc matrix
// and solved by MUMPS (LU: the follower-load stiffness and the border make the matrix
// non-symmetric). PETSc must be initialised (Utilities::MPI::MPI_InitFinalize).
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
  double pressure = 0.0;  // pressure difference of the solution, outside minus inside [Pa]
  double volume = 0.0;    // enclosed volume of the solution [m^3]
};

class QuasiStaticSolver {
 public:
  explicit QuasiStaticSolver(Membrane& membrane, const QuasiStaticSettings& settings = {});

  // Moves the free node components of the membrane to equilibrium under the pressure at `time`
  // and the external forces now applied, starting from the current positions; velocities are set
  // to zero. Throws std::runtime_error if Newton does not converge within the settings.
  QuasiStaticResult solve(double time);

  // Moves the free node components to equilibrium at the enclosed volume `volume` [m^3] under
  // a uniform pressure found with it, starting from the current positions and from
  // `pressure_guess` [Pa]; the membrane's pressure is then the constant found (result.pressure),
  // velocities are set to zero. Converged when also |V - volume| < tolerance * volume. Throws
  // std::invalid_argument for a non-positive volume, std::runtime_error if Newton does not
  // converge.
  QuasiStaticResult solve_at_volume(double volume, double pressure_guess);

 private:
  // Newton's method; with a target volume (> 0) the pressure is an unknown.
  QuasiStaticResult newton(double time, double target_volume);

  Membrane& membrane_;
  QuasiStaticSettings settings_;
};

}  // namespace demfe::membrane_fe
