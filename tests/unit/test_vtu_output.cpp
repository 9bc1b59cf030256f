// The bond VTU file read back with VTK's own reader (what ParaView uses): one line per bond,
// intact bonds at the current grain positions, failed ones where they failed, with their data.
#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>

#include "dem/bonds.h"
#include "dem/io/bond_vtu_writer.h"

using namespace demfe::dem;

TEST(BondVtu, ReadsBackWithOneLinePerBondAndItsData) {
  ParticleStore p;
  for (int k = 0; k < 3; ++k) p.add(Vec3(2e-3 * k, 0, 0), 1e-3, 2650.0, 0);
  BondProperties b;
  b.radius = 1e-3;
  b.normal_stiffness = b.shear_stiffness = 15e12;
  b.normal_strength = 1e6;
  b.shear_strength = 2e6;
  BondSet bonds;
  bonds.add(p, 0, 1, b);
  bonds.add(p, 1, 2, b);
  p.velocity[2] = Vec3(1.0, 0, 0);  // pulls bond 1-2 apart: it fails in tension
  for (int k = 0; k < 100 && bonds.size() == 2; ++k) {
    bonds.compute(p, 1e-8, 1e-8 * k);
    p.position[2] += 1e-8 * p.velocity[2];
  }
  ASSERT_EQ(bonds.size(), 1u);
  ASSERT_EQ(bonds.broken().size(), 1u);
  p.position[0] = Vec3(-1e-4, 0, 0);  // the intact bond is drawn at the current positions

  const auto path = (std::filesystem::temp_directory_path() / "demfe_bonds_test.vtu").string();
  io::write_bonds_vtu(path, p, bonds);
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  ASSERT_EQ(grid->GetNumberOfCells(), 2);
  EXPECT_EQ(grid->GetCellType(0), VTK_LINE);
  double x[3];
  grid->GetPoint(0, x);
  EXPECT_DOUBLE_EQ(x[0], -1e-4);
  grid->GetPoint(3, x);  // second point of the failed bond: grain 2 when it failed
  EXPECT_DOUBLE_EQ(x[0], bonds.broken()[0].xb.x());
  vtkCellData* cd = grid->GetCellData();
  ASSERT_NE(cd->GetArray("intact"), nullptr);
  EXPECT_EQ(cd->GetArray("intact")->GetTuple1(0), 1.0);
  EXPECT_EQ(cd->GetArray("intact")->GetTuple1(1), 0.0);
  EXPECT_EQ(cd->GetArray("failure")->GetTuple1(1), static_cast<double>(BondFailure::tension));
  EXPECT_DOUBLE_EQ(cd->GetArray("normal_force")->GetTuple1(1), bonds.broken()[0].bond.normal_force);
  EXPECT_DOUBLE_EQ(cd->GetArray("normal_strength")->GetTuple1(0), 1e6);
  EXPECT_DOUBLE_EQ(cd->GetArray("failure_time")->GetTuple1(1), bonds.broken()[0].time);
  for (const char* name : {"shear_force", "twist_moment", "bending_moment", "force", "sigma_max", "tau_max",
                           "shear_strength", "radius"})
    EXPECT_NE(cd->GetArray(name), nullptr) << name;
  std::filesystem::remove(path);
}
