// Output of the deformed sleeve through deal.II DataOut: one VTU file per call, with a PVD index
// rewritten after each file so that a viewer can open a partial series.
// Node fields: displacement [m], velocity [m/s], external force [N], contact pressure [Pa]
// (normal component of the external nodal force over the node's share of the current area,
// positive pushing outward). Triangle fields: principal in-plane stretches and the thickness
// stretch, principal Cauchy membrane stresses [Pa], current thickness [m], tension-field state
// (0 taut, 1 wrinkled, 2 slack) and the applied pressure (outside minus inside) [Pa].
#pragma once

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/tria.h>

#include <string>
#include <utility>
#include <vector>

#include "membrane_fe/membrane.h"

namespace demfe::membrane_fe {

// Principal values of the state of one triangle, for output and inspection.
struct TriangleState {
  double stretch_1 = 1.0, stretch_2 = 1.0;  // in-plane principal stretches, stretch_1 >= stretch_2
  double thickness_stretch = 1.0;           // lambda_3 = 1/(lambda_1 lambda_2)
  double stress_1 = 0.0, stress_2 = 0.0;    // principal Cauchy stresses of F S F^T [Pa]
  MembraneState state = MembraneState::taut;
};
TriangleState triangle_state(const Membrane& membrane, unsigned int triangle);

class MembraneOutput {
 public:
  // Files go to `directory` (which must exist) as <base_name>_NNNNN.vtu, indexed by <base_name>.pvd.
  MembraneOutput(const Membrane& membrane, std::string directory, std::string base_name = "membrane");

  // Writes the current state as the next file of the series, labelled with `time`; returns the
  // path of the VTU file. Throws std::runtime_error if a file cannot be written.
  std::string write(double time);

  // The files written so far (simulated time, file name), for checkpoints: a resumed run sets
  // them back and the series continues with the next index.
  const std::vector<std::pair<double, std::string>>& records() const { return records_; }
  void set_records(std::vector<std::pair<double, std::string>> records) { records_ = std::move(records); }

 private:
  const Membrane& membrane_;
  std::string directory_, base_name_;
  dealii::Triangulation<2, 3> deformed_;  // the membrane's mesh, vertices at the current positions
  dealii::FE_SimplexP<2, 3> scalar_fe_;
  dealii::FESystem<2, 3> vector_fe_;
  dealii::DoFHandler<2, 3> scalar_dofs_, vector_dofs_;
  std::vector<std::pair<double, std::string>> records_;
};

}  // namespace demfe::membrane_fe
