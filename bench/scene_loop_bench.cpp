// What the scene's step loop costs over the bare DEM kernel (docs/performance.md, "Cost of
// effects"). It reports, it asserts nothing, except that the two runs it compares took the same path.
//   BM_SceneLoopOverBareKernel/history_interval
//       tests/app/oedometer_short.prm (155 rigid Hertz–Mindlin grains of 2 mm, 1 MPa stages to
//       3 MPa and back to 1 MPa, one thread), loaded from one packing file; plots off (they are
//       drawn after the run). Each iteration runs the scene twice, in alternating order:
//       - scene: Scene::run, with its phase timers, guards, history rows every history_interval
//         steps (100 is the default, 20000 the regression scene's), stage records, log, summary
//         and the particle VTU at the start and the end;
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
#include <sstream>
#include <string>

#include <deal.II/base/parameter_handler.h>

#include "coupling/scene.h"
#include "coupling/scene_parameters.h"

namespace {

namespace fs = std::filesystem;
using demfe::coupling::Scene;
using demfe::coupling::SceneParameters;

const std::string kScene = std::string(DEMFE_SOURCE_DIR) + "/tests/app/oedometer_short.prm";

fs::path work_directory() { return fs::temp_directory_path() / "demfe_scene_loop_bench"; }

// The scene file with `overrides` (parameter-file text) read over it.
SceneParameters scene_parameters(const std::string& overrides) {
  dealii::ParameterHandler prm;
  SceneParameters::declare(prm);
  prm.parse_input(kScene, "", /*skip_undefined=*/false, /*assert_mandatory=*/false);
  prm.parse_input_from_string(overrides);
  SceneParameters p;
  p.parse(prm);
  return p;
}

double run_scene(Scene& scene, const fs::path& dir) {
  fs::remove_all(dir);
  demfe::coupling::RunOptions options;
  options.output_directory = dir.string();
  options.scene_file = kScene;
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

// The radius-expansion specimen of the scene, generated once and written as a packing file.
const fs::path& packing_file() {
  static const fs::path file = [] {
    const fs::path dir = work_directory() / "generation";
    Scene scene(scene_parameters("subsection Output\n set plots = false\nend\n"), fs::path(kScene).parent_path());
    run_scene(scene, dir);
    return dir / "packing_initial.csv";
  }();
  return file;
}

void BM_SceneLoopOverBareKernel(benchmark::State& state) {
  std::ostringstream overrides;
  overrides << "subsection Specimen\n set generation = file\n set packing file = " << packing_file().string()
            << "\nend\nsubsection Output\n set plots = false\n set history interval = " << state.range(0)
            << "\nend\n";
  const SceneParameters parameters = scene_parameters(overrides.str());
  const std::string scene_directory = fs::path(kScene).parent_path();
  double scene_seconds = 0.0, bare_seconds = 0.0;
  std::uint64_t steps = 0, iteration = 0;
  for (auto _ : state) {
    Scene with_loop(parameters, scene_directory), bare(parameters, scene_directory);
    double t_scene = 0.0, t_bare = 0.0;
    if (iteration++ % 2 == 0) {
      t_scene = run_scene(with_loop, work_directory() / "scene");
      t_bare = run_bare(bare);
    } else {
      t_bare = run_bare(bare);
      t_scene = run_scene(with_loop, work_directory() / "scene");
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

}  // namespace

BENCHMARK(BM_SceneLoopOverBareKernel)
    ->Arg(100)
    ->Arg(20000)
    ->ArgName("history_interval")
    ->Iterations(2)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
