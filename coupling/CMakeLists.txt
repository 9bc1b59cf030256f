# Where the DEM and the membrane meet: scene builder, load programs, run output.
add_library(coupling
  scene_parameters.cpp
  scene.cpp
  load_program.cpp
  run_output.cpp
  run_analysis.cpp
  fe_membrane_boundary.cpp
  servo_cylinder.cpp
  bonded_ball_membrane.cpp
  sphere_membrane_contact.cpp
)
target_include_directories(coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coupling PUBLIC dem dem_io membrane_fe)
demfe_target_options(coupling)
target_compile_definitions(coupling PRIVATE DEMFE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_run.py")
demfe_use_dealii(coupling)
