# The finite-element membrane on deal.II (Triangulation<2,3>); knows nothing of spheres.
add_library(membrane_fe sleeve.cpp)
target_include_directories(membrane_fe PUBLIC ${PROJECT_SOURCE_DIR})
demfe_target_options(membrane_fe)
demfe_use_dealii(membrane_fe)
