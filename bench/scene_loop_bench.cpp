// What the scene's step loop costs over the bare DEM kernel (docs/performance.md, "Cost of
// effects"). It reports, it asserts nothing, except that the two runs it compares took the same path.
//   BM_SceneLoopOverBareKernel/SCENE/history_interval/particle_interval/guard_interval (in steps,
//   0 for the scene's own), one thread, the scene loaded from one packing file (made once by a
//   run of the scene itself), plots off (they are drawn after the run):
//     oedometer_short:   tests/app/oedometer_short.prm, 155 rigid Hertz–Mindlin grains of 2 mm,
//                        1 MPa stages to 3 MPa and back to 1 MPa;
//     compression_small: apps/scenes/compression_small.prm, 600 linear-spring grains, platen
//                        compression to 15 % axial strain.
//   Each iteration runs the scene twice, in alternating order:
//       - scene: Scene::run, with its phase timers, the guards, history rows, stage records, log,
//         summary and the particle VTU series (and at both ends);
//       - bare:  the same System calls in the same order (time step, neighbours, forces,
//         integration, load program, walls) in a plain loop, nothing else.
//       Both end with the same step count and platen position (checked: a mismatch is reported as
//       an error), so the difference is what the scene's loop adds to the kernel.
//       Time: the scene run. Counters: steps, scene_us_per_step, bare_us_per_step and
//       overhead_pct = 100 (sum of scene times / sum of bare times - 1) over the iterations.
// Run: build/bench/scene_loop_bench --benchmark_repetitions=3 [--benchmark_enable_random_interleaving=true].
// The runs write into <temp>/demfe_scene_loop_bench.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include <deal.II/base/parameter_handler.h>

#include "coupling/scene.h"
#include "coupling/scene_parameters.h"

namespace {

namespace fs = std::filesystem;
using demfe::coupling::Scene;
using demfe::coupling::SceneParameters;

fs::path work_directory() { return fs::temp_directory_path() / "demfe_scene_loop_bench"; }

// The scene file with `overrides` (parameter-file text) read over it, on one thread.
SceneParameters scene_parameters(const std::string& scene_file, const std::string& overrides) {
  dealii::ParameterHandler prm;
  SceneParameters::declare(prm);
  prm.parse_input(scene_file, "", /*skip_undefined=*/false, /*assert_mandatory=*/false);
  prm.parse_input_from_string("subsection Scene\n set threads = 1\nend\n");
  prm.parse_input_from_string(overrides);
  SceneParameters p;
  p.parse(prm);
  return p;
}

double run_scene(Scene& scene, const std::string& scene_file, const fs::path& dir) {
  fs::remove_all(dir);
  demfe::coupling::RunOptions options;
  options.output_directory = dir.string();
  options.scene_file = scene_file;
  const auto t0 = std::chrono::steady_clock::now();
  scene.run(options);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The steps Scene::run takes for a scene without breakage, bonds or membrane, with nothing around them.
double run_bare(Scene& scene) {
  auto& sys = scene.system();
  auto& program = scene.program();
  const auto t0 = std::chrono::steady_clock::now();
  sys.update_time_step();
  sys.compute_forces();
  while (!program.finished()) {
    sys.update_time_step_if_due();
    sys.update_neighbours();
    sys.compute_forces();
    sys.integrate();
    program.apply(sys);
    sys.move_walls();
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The scene's specimen, generated once by a run of the scene and written as a packing file.
fs::path packing_file(const std::string& scene_file) {
  static std::map<std::string, fs::path> files;
  auto found = files.find(scene_file);
  if (found != files.end()) return found->second;
  const fs::path dir = work_directory() / ("generation_" + fs::path(scene_file).stem().string());
  Scene scene(scene_parameters(scene_file, "subsection Output\n set plots = false\nend\n"),
              fs::path(scene_file).parent_path());
  run_scene(scene, scene_file, dir);
  return files[scene_file] = dir / "packing_initial.csv";
}

void BM_SceneLoopOverBareKernel(benchmark::State& state, const std::string& scene_path) {
  const std::string scene_file = std::string(DEMFE_SOURCE_DIR) + "/" + scene_path;
  std::ostringstream overrides;
  overrides << "subsection Specimen\n set generation = file\n set packing file = " << packing_file(scene_file).string()
            << "\nend\nsubsection Output\n set plots = false\n set history interval = " << state.range(0) << "\n";
  if (state.range(1) > 0) overrides << " set particle interval = " << state.range(1) << "\n";
  overrides << "end\n";
  if (state.range(2) > 0) overrides << "subsection Numerics\n set guard interval = " << state.range(2) << "\nend\n";
  const SceneParameters parameters = scene_parameters(scene_file, overrides.str());
  const std::string scene_directory = fs::path(scene_file).parent_path();
  double scene_seconds = 0.0, bare_seconds = 0.0;
  std::uint64_t steps = 0, iteration = 0;
  for (auto _ : state) {
    Scene with_loop(parameters, scene_directory), bare(parameters, scene_directory);
    double t_scene = 0.0, t_bare = 0.0;
    if (iteration++ % 2 == 0) {
      t_scene = run_scene(with_loop, scene_file, work_directory() / "scene");
      t_bare = run_bare(bare);
    } else {
      t_bare = run_bare(bare);
      t_scene = run_scene(with_loop, scene_file, work_directory() / "scene");
    }
    const auto& a = with_loop.system();
    const auto& b = bare.system();
    if (a.step_count() != b.step_count() || a.walls().planes[1].point != b.walls().planes[1].point) {
      state.SkipWithError("the scene and the bare loop took different paths");
      break;
    }
    state.SetIterationTime(t_scene);
    scene_seconds += t_scene;
    bare_seconds += t_bare;
    steps = a.step_count();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["scene_us_per_step"] = 1e6 * scene_seconds / (n * static_cast<double>(steps));
  state.counters["bare_us_per_step"] = 1e6 * bare_seconds / (n * static_cast<double>(steps));
  state.counters["overhead_pct"] = 100.0 * (scene_seconds / bare_seconds - 1.0);
}

// Args: history interval, particle (VTU) interval and guard interval in steps, 0 for the scene's
// own; two iterations per repetition, each timed by its scene run.
void scene_loop_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"history_interval", "particle_interval", "guard_interval"})
      ->Iterations(2)
      ->UseManualTime()
      ->Unit(benchmark::kSecond);
}

}  // namespace

BENCHMARK_CAPTURE(BM_SceneLoopOverBareKernel, oedometer_short, std::string("tests/app/oedometer_short.prm"))
    ->Args({100, 0, 0})
    ->Args({20000, 0, 0})
    ->Apply(scene_loop_arguments);
BENCHMARK_CAPTURE(BM_SceneLoopOverBareKernel, compression_small, std::string("apps/scenes/compression_small.prm"))
    ->Args({500, 0, 0})
    ->Args({1000000000, 1000000000, 0})
    ->Args({1000000000, 1000000000, 100})
    ->Apply(scene_loop_arguments);

BENCHMARK_MAIN();
