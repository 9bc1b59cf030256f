# Benchmarks report figures (particle-steps per second, time to finish a scene); ctest does not
# run them. Build: cmake --build build --target benchmarks; run: build/bench/dem_kernel_bench,
# build/bench/membrane_bench, build/bench/scene_loop_bench
find_package(benchmark REQUIRED)
add_executable(dem_kernel_bench dem_kernel_bench.cpp)
target_link_libraries(dem_kernel_bench PRIVATE dem benchmark::benchmark)
demfe_target_options(dem_kernel_bench)
add_executable(membrane_bench membrane_bench.cpp)
target_link_libraries(membrane_bench PRIVATE membrane_fe benchmark::benchmark)
demfe_target_options(membrane_bench)
add_executable(scene_loop_bench scene_loop_bench.cpp)
target_link_libraries(scene_loop_bench PRIVATE coupling benchmark::benchmark)
demfe_target_options(scene_loop_bench)
demfe_use_dealii(scene_loop_bench)
target_compile_definitions(scene_loop_bench PRIVATE DEMFE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_custom_target(benchmarks DEPENDS dem_kernel_bench membrane_bench scene_loop_bench)
