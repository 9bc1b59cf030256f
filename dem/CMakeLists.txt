# The DEM kernel: Eigen only (never deal.II), so it stays fast to compile and portable.
add_library(dem
  particle_store.cpp
  neighbour_search.cpp
  system.cpp
  step_loop.cpp
  measurements.cpp
  specimen.cpp
  strength.cpp
  particle_stress.cpp
  breakage.cpp
  bonds.cpp
  analysis.cpp
  state_archive.cpp
  guards.cpp
)
target_include_directories(dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
demfe_target_options(dem)

# Particle output in VTK's XML formats, behind its own small target so the kernel stays free of VTK.
add_library(dem_io io/vtk_arrays.cpp io/particle_vtu_writer.cpp io/bond_vtu_writer.cpp)
target_link_libraries(dem_io PUBLIC dem PRIVATE ${VTK_LIBRARIES})
demfe_target_options(dem_io)
