find_package(GTest REQUIRED)
include(GoogleTest)

# Every test carries a label (unit, app; `slow` is reserved for long validation cases) and a
# timeout (seconds). Unit tests run single-threaded: ctest runs two at once on two cores, and
# OpenMP teams of two per test would oversubscribe the machine (tests that need threads set
# their own count).
set(DEMFE_UNIT_TIMEOUT 300)
set(DEMFE_APP_TIMEOUT 600)

# --- unit tests: one GoogleTest executable per module -------------------------------------
add_executable(dem_unit_tests
  unit/test_contact_laws.cpp
  unit/test_neighbour_search.cpp
  unit/test_particle_store.cpp
  unit/test_system.cpp
  unit/test_parallel_loops.cpp
  unit/test_measurements.cpp
  unit/test_specimen.cpp
  unit/test_breakage.cpp
  unit/test_bonds.cpp
  unit/test_analysis.cpp
  unit/test_state_archive.cpp
  unit/test_guards.cpp
)
target_link_libraries(dem_unit_tests PRIVATE dem GTest::gtest_main)
demfe_target_options(dem_unit_tests)
gtest_discover_tests(dem_unit_tests PROPERTIES LABELS unit TIMEOUT ${DEMFE_UNIT_TIMEOUT} ENVIRONMENT OMP_NUM_THREADS=1
                     DISCOVERY_TIMEOUT 60)

# Hard numerical cases (fast versions), labelled `hardcase` (ctest -L hardcase).
add_executable(hard_case_tests unit/test_hard_cases.cpp)
target_link_libraries(hard_case_tests PRIVATE dem GTest::gtest_main)
demfe_target_options(hard_case_tests)
gtest_discover_tests(hard_case_tests PROPERTIES LABELS hardcase TIMEOUT ${DEMFE_UNIT_TIMEOUT}
                     ENVIRONMENT OMP_NUM_THREADS=1 DISCOVERY_TIMEOUT 60)

add_executable(hard_case_membrane_tests unit/test_hard_case_membrane.cpp)
target_link_libraries(hard_case_membrane_tests PRIVATE coupling GTest::gtest_main)
demfe_target_options(hard_case_membrane_tests)
demfe_use_dealii(hard_case_membrane_tests)
gtest_discover_tests(hard_case_membrane_tests PROPERTIES LABELS hardcase TIMEOUT ${DEMFE_UNIT_TIMEOUT}
                     ENVIRONMENT OMP_NUM_THREADS=1 DISCOVERY_TIMEOUT 60)

add_executable(membrane_unit_tests
  unit/test_membrane_main.cpp
  unit/test_membrane_balloon.cpp
  unit/test_membrane_bending.cpp
  unit/test_membrane_dynamics.cpp
  unit/test_membrane_inflation.cpp
  unit/test_membrane_material.cpp
  unit/test_membrane_output.cpp
  unit/test_membrane_shortening.cpp
  unit/test_membrane_hoop_relief.cpp
  unit/test_sleeve.cpp
)
target_link_libraries(membrane_unit_tests PRIVATE membrane_fe GTest::gtest)
target_compile_definitions(membrane_unit_tests PRIVATE DEMFE_MESHES="${PROJECT_SOURCE_DIR}/meshes")
demfe_target_options(membrane_unit_tests)
demfe_use_dealii(membrane_unit_tests)
gtest_discover_tests(membrane_unit_tests PROPERTIES LABELS unit TIMEOUT ${DEMFE_UNIT_TIMEOUT} ENVIRONMENT OMP_NUM_THREADS=1
                     DISCOVERY_TIMEOUT 60)

add_executable(cli_unit_tests unit/test_cli.cpp unit/test_run_output.cpp unit/test_vtu_output.cpp)
target_link_libraries(cli_unit_tests PRIVATE demfe_cli GTest::gtest ${VTK_LIBRARIES})
demfe_target_options(cli_unit_tests)
demfe_use_dealii(cli_unit_tests)
target_link_libraries(cli_unit_tests PRIVATE GTest::gtest_main)
target_compile_definitions(cli_unit_tests PRIVATE
  DEMFE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(cli_unit_tests PROPERTIES LABELS unit TIMEOUT ${DEMFE_UNIT_TIMEOUT} ENVIRONMENT OMP_NUM_THREADS=1
                     DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_executable(coupling_unit_tests unit/test_sphere_membrane_contact.cpp unit/test_fe_membrane_boundary.cpp
  unit/test_servo_cylinder.cpp unit/test_bonded_ball_membrane.cpp unit/test_oedometer_program.cpp)
target_link_libraries(coupling_unit_tests PRIVATE coupling GTest::gtest_main)
demfe_target_options(coupling_unit_tests)
demfe_use_dealii(coupling_unit_tests)
gtest_discover_tests(coupling_unit_tests PROPERTIES LABELS unit TIMEOUT ${DEMFE_UNIT_TIMEOUT} ENVIRONMENT OMP_NUM_THREADS=1
                     DISCOVERY_TIMEOUT 60)

# --- tools -------------------------------------------------------------------------------
add_executable(compare_csv tools/compare_csv.cpp)
demfe_target_options(compare_csv)

# --- app regression tests: run a short scene, compare history.csv with the expected file ----
# demfe_app_test(NAME scene.prm expected.csv "column=rel_tol,abs_tol;...")
# demfe_app_test(NAME scene.prm history.expected.csv "tolerances"
#                [stages.expected.csv "stage tolerances"])
function(demfe_app_test name scene expected tolerances)
  set(stages "")
  if(ARGC GREATER 4)
    set(stages -DEXPECTED_STAGES=${ARGV4} -DSTAGE_TOLERANCES=${ARGV5})
  endif()
  add_test(NAME app.${name}
    COMMAND ${CMAKE_COMMAND}
      -DDEMFE=$<TARGET_FILE:demfe> -DCOMPARE=$<TARGET_FILE:compare_csv>
      -DSCENE=${scene} -DEXPECTED=${expected} -DTOLERANCES=${tolerances} ${stages}
      -DRUN_DIR=${CMAKE_CURRENT_BINARY_DIR}/app_runs/${name}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_and_compare.cmake)
  set_tests_properties(app.${name} PROPERTIES LABELS app TIMEOUT ${DEMFE_APP_TIMEOUT})
endfunction()

# Process-level check of the exit code and message for a bad scene.
# demfe_cli_error_test(NAME scene.prm "regex" [extra args...])
function(demfe_cli_error_test name scene regex)
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -DDEMFE=$<TARGET_FILE:demfe> -DSCENE=${scene}
      "-DREGEX=${regex}" "-DEXTRA=${ARGN}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/app/expect_input_error.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS app TIMEOUT 60)
endfunction()

include(app/tests.cmake)

# --- fuzzing the inputs: a bounded run in the suite (longer by hand: fuzz_inputs --seconds 3600 ...)
add_executable(fuzz_inputs fuzz/fuzz_inputs.cpp)
target_link_libraries(fuzz_inputs PRIVATE demfe_cli)
demfe_target_options(fuzz_inputs)
demfe_use_dealii(fuzz_inputs)
file(GLOB DEMFE_FUZZ_SEEDS ${PROJECT_SOURCE_DIR}/apps/scenes/*.prm ${CMAKE_CURRENT_SOURCE_DIR}/app/*.prm
     ${CMAKE_CURRENT_SOURCE_DIR}/data/*.prm ${CMAKE_CURRENT_SOURCE_DIR}/data/packing.csv
     ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_packing.csv ${CMAKE_CURRENT_SOURCE_DIR}/data/sizes.csv)
add_test(NAME fuzz.inputs
  COMMAND fuzz_inputs --seconds 60 --seed 1 --work ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work ${DEMFE_FUZZ_SEEDS})
set_tests_properties(fuzz.inputs PROPERTIES LABELS "fuzz;robustness" TIMEOUT 300)
