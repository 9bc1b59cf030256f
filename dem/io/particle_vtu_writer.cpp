#include "dem/io/particle_vtu_writer.h"

#include "dem/io/vtk_arrays.h"

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedIntArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace demfe::dem::io {

void write_particles_vtu(const std::string& path, const ParticleStore& p,
                         const std::vector<ScalarField>& extra) {
  const auto n = static_cast<vtkIdType>(p.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i) {
    const Vec3& x = p.position[static_cast<std::size_t>(i)];
    points->SetPoint(i, x.x(), x.y(), x.z());
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(n);
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(n + 1);
  for (vtkIdType i = 0; i < n; ++i) {
    conn->SetValue(i, i);
    offsets->SetValue(i, i);
  }
  offsets->SetValue(n, n);
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, conn);
  grid->SetCells(VTK_VERTEX, cells);

  vtkPointData* pd = grid->GetPointData();
  pd->AddArray(scalar_array("radius", p.radius));
  pd->AddArray(vector_array("velocity", p.velocity));
  pd->AddArray(vector_array("angular_velocity", p.angular_velocity));
  pd->AddArray(vector_array("force", p.force));
  if (p.has_cumulative_rotation()) pd->AddArray(vector_array("cumulative_rotation", p.cumulative_rotation));
  if (p.has_breakage_arrays()) {
    // An unbreakable grain (at the comminution limit) shows strength -1.
    std::vector<double> strength(p.size()), generation(p.size()), fragment(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      strength[i] = std::isfinite(p.strength[i]) ? p.strength[i] : -1.0;
      generation[i] = p.generation[i];
      fragment[i] = p.generation[i] > 0 ? 1.0 : 0.0;
    }
    pd->AddArray(scalar_array("octahedral_stress", p.octahedral_stress));
    pd->AddArray(scalar_array("strength", strength));
    pd->AddArray(scalar_array("generation", generation));
    pd->AddArray(scalar_array("fragment", fragment));
  }
  vtkNew<vtkUnsignedIntArray> ids;
  ids->SetName("global_id");
  ids->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i) ids->SetValue(i, p.global_id[static_cast<std::size_t>(i)]);
  pd->AddArray(ids);
  for (const auto& f : extra) {
    if (f.values.size() != p.size())
      throw std::invalid_argument("write_particles_vtu: field '" + f.name + "' has " +
                                  std::to_string(f.values.size()) + " values for " +
                                  std::to_string(p.size()) + " particles");
    pd->AddArray(scalar_array(f.name.c_str(), f.values));
  }
  pd->SetActiveScalars("radius");

  write_grid_atomically(grid, path, "particle");
}

}  // namespace demfe::dem::io
