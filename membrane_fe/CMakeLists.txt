# The finite-element membrane on deal.II (Triangulation<2,3>); knows nothing of spheres.
add_library(membrane_fe
  sleeve.cpp
  balloon.cpp
  neo_hookean.cpp
  triangle_kernel.cpp
  hinge_bending.cpp
  membrane.cpp
  quasi_static_solver.cpp
  parameters.cpp
  output.cpp
)
target_include_directories(membrane_fe PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(membrane_fe PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
demfe_target_options(membrane_fe)
demfe_use_dealii(membrane_fe)
