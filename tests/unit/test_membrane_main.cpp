// Test driver of membrane_unit_tests: PETSc (the quasi-static solver) needs MPI initialised
// before the first test and finalised after the last.
#include <gtest/gtest.h>

#include <deal.II/base/mpi.h>

int main(int argc, char** argv) {
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
