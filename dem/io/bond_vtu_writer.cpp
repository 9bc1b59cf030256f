#include "dem/io/bond_vtu_writer.h"

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkCellData.h>
#include <vtkIdTypeArray.h>
#include <vtkPoints.h>

#include "dem/io/vtk_arrays.h"

namespace demfe::dem::io {

void write_bonds_vtu(const std::string& path, const ParticleStore& p, const BondSet& bonds) {
  const std::size_t intact = bonds.size(), total = intact + bonds.broken().size();
  std::vector<double> fn(total), fs(total), mn(total), ms(total), smax(total), tmax(total), sc(total), tc(total),
      radius(total), flag(total), failure(total), when(total);
  std::vector<Vec3> force(total);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(2 * total));
  auto fill = [&](std::size_t k, const Bond& b, const Vec3& xa, const Vec3& xb, const Vec3& f) {
    points->SetPoint(static_cast<vtkIdType>(2 * k), xa.x(), xa.y(), xa.z());
    points->SetPoint(static_cast<vtkIdType>(2 * k + 1), xb.x(), xb.y(), xb.z());
    fn[k] = b.normal_force;
    fs[k] = b.shear_force.norm();
    mn[k] = std::abs(b.twist_moment);
    ms[k] = b.bending_moment.norm();
    smax[k] = b.sigma_max;
    tmax[k] = b.tau_max;
    sc[k] = b.properties.normal_strength;
    tc[k] = b.properties.shear_strength;
    radius[k] = b.properties.radius;
    force[k] = f;
  };
  for (std::size_t k = 0; k < intact; ++k) {
    const Bond& b = bonds.bonds()[k];
    std::size_t ia, ib;
    const bool present = BondSet::grain_indices(p, b, ia, ib);
    const Vec3 xa = present ? p.position[ia] : Vec3::Zero();
    const Vec3 xb = present ? p.position[ib] : Vec3::Zero();
    fill(k, b, xa, xb, bonds.force_on_b(k));
    flag[k] = 1.0;
    failure[k] = 0.0;
    when[k] = -1.0;
  }
  for (std::size_t j = 0; j < bonds.broken().size(); ++j) {
    const BrokenBond& bb = bonds.broken()[j];
    const std::size_t k = intact + j;
    fill(k, bb.bond, bb.xa, bb.xb, Vec3::Zero());
    flag[k] = 0.0;
    failure[k] = static_cast<double>(bb.failure);
    when[k] = bb.time;
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  const auto n = static_cast<vtkIdType>(total);
  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(2 * n);
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(n + 1);
  for (vtkIdType k = 0; k < n; ++k) {
    conn->SetValue(2 * k, 2 * k);
    conn->SetValue(2 * k + 1, 2 * k + 1);
    offsets->SetValue(k, 2 * k);
  }
  offsets->SetValue(n, 2 * n);
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, conn);
  grid->SetCells(VTK_LINE, cells);
  vtkCellData* cd = grid->GetCellData();
  cd->AddArray(scalar_array("normal_force", fn));
  cd->AddArray(scalar_array("shear_force", fs));
  cd->AddArray(scalar_array("twist_moment", mn));
  cd->AddArray(scalar_array("bending_moment", ms));
  cd->AddArray(vector_array("force", force));
  cd->AddArray(scalar_array("sigma_max", smax));
  cd->AddArray(scalar_array("tau_max", tmax));
  cd->AddArray(scalar_array("normal_strength", sc));
  cd->AddArray(scalar_array("shear_strength", tc));
  cd->AddArray(scalar_array("radius", radius));
  cd->AddArray(scalar_array("intact", flag));
  cd->AddArray(scalar_array("failure", failure));
  cd->AddArray(scalar_array("failure_time", when));
  cd->SetActiveScalars("intact");
  write_grid_atomically(grid, path, "bond");
}

}  // namespace demfe::dem::io
