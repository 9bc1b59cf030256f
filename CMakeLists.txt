cmake_minimum_required(VERSION 3.16)
project(demfe VERSION 0.1.0 LANGUAGES CXX)

# Release by default; the Debug preset (CMakePresets.json) turns on assertions.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# -march=native makes binaries that may not run on another CPU (and FMA changes the last bits
# of results); it is opt-in for local production builds only.
option(DEMFE_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
option(DEMFE_BUILD_TESTS "Build the test suite" ON)
option(DEMFE_BUILD_BENCHMARKS "Build the benchmarks (not run by ctest)" ON)

set(DEMFE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unknown-pragmas)
# -fno-math-errno: std::sqrt becomes the bare instruction, without the branch that sets errno for
# negative arguments (nothing here reads errno after maths calls; results are unchanged).
set(DEMFE_OPT $<$<CONFIG:Release>:-O3> -fno-math-errno)
if(DEMFE_NATIVE)
  list(APPEND DEMFE_OPT -march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})

# Applies the project's warning and optimisation flags to a target.
function(demfe_target_options target)
  target_compile_options(${target} PRIVATE ${DEMFE_WARNINGS} ${DEMFE_OPT})
endfunction()

# Makes a target use deal.II: its include paths, definitions and library, with the flags of
# deal.II's own build minus -g and -O2 (ours apply). Keyword form of target_link_libraries, so
# it composes with the rest of the project (deal_ii_setup_target uses the plain form).
include(${DEAL_II_TARGET_CONFIG})
if(CMAKE_BUILD_TYPE STREQUAL "Debug" AND DEAL_II_BUILD_TYPE MATCHES "Debug")
  set(DEMFE_DEALII_BUILD DEBUG)
else()
  set(DEMFE_DEALII_BUILD RELEASE)
endif()
set(_dealii_flags "${DEAL_II_CXX_FLAGS} ${DEAL_II_CXX_FLAGS_${DEMFE_DEALII_BUILD}}")
separate_arguments(_dealii_flags)
list(REMOVE_ITEM _dealii_flags -g -O2 -pedantic)
# deal.II builds with -Wmissing-braces, which flags legal brace elision of std::array.
set(DEMFE_DEALII_FLAGS ${_dealii_flags} -Wno-missing-braces)
function(demfe_use_dealii target)
  target_include_directories(${target} SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
  target_compile_options(${target} PUBLIC $<$<COMPILE_LANGUAGE:CXX>:${DEMFE_DEALII_FLAGS}>)
  target_compile_definitions(${target} PUBLIC ${DEAL_II_USER_DEFINITIONS}
                             ${DEAL_II_USER_DEFINITIONS_${DEMFE_DEALII_BUILD}})
  target_link_libraries(${target} PUBLIC ${DEAL_II_TARGET_${DEMFE_DEALII_BUILD}})
endfunction()

add_subdirectory(dem)
add_subdirectory(membrane_fe)
add_subdirectory(coupling)
add_subdirectory(apps)

if(DEMFE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMFE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
