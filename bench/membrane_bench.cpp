// Membrane element forces per step: the FE sleeve of the main job (16 mm x 38.4 mm, 1.5 mm
// elements, 1768 triangles) and of the reference specimen (50 mm x 120 mm, 1.5 mm, about 17000
// triangles), on one thread. The sleeve is bulged and squeezed so that taut, wrinkled and
// slack triangles all occur, as in a sheared specimen. Reports triangles per second.
// Run: build/bench/membrane_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "membrane_fe/membrane.h"
#include "membrane_fe/sleeve.h"

namespace {

using namespace demfe::membrane_fe;

void element_forces(benchmark::State& state) {
  SleeveGeometry g;
  g.radius = state.range(0) == 0 ? 0.008 : 0.025;
  g.length = state.range(0) == 0 ? 0.0384 : 0.12;
  g.z_bottom = 0.0;
  g.element_size = 0.0015;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  MembraneParameters prm;
  prm.young_modulus = 1.4e6;
  prm.thickness = 3e-4;
  prm.element_size = g.element_size;
  prm.wrinkling = Wrinkling::tension_field;
  Membrane membrane(tria, prm);
  membrane.set_pressure([](double) { return 1e5; });
  // Barrel (radius + 8 % at mid-height) and shorten by 10 %: hoops stretch, meridians slacken.
  std::vector<dealii::Point<3>> x = membrane.positions();
  for (auto& p : x) {
    const double s = (p[2] - g.z_bottom) / g.length;
    const double bulge = 1.0 + 0.08 * std::sin(M_PI * s) + 0.002 * std::sin(40.0 * p[2] / g.length + 7.0 * p[0] / g.radius);
    p[0] *= bulge;
    p[1] *= bulge;
    p[2] = g.z_bottom + 0.9 * (p[2] - g.z_bottom);
  }
  membrane.set_positions(x);
  for (auto _ : state) {
    membrane.compute_forces(0.0);
    benchmark::DoNotOptimize(membrane.forces().data());
  }
  state.counters["triangles"] = static_cast<double>(membrane.triangles().size());
  state.counters["triangles_per_s"] = benchmark::Counter(
      static_cast<double>(membrane.triangles().size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(element_forces)->ArgName("reference_sleeve")->Arg(0)->Arg(1)->UseRealTime();
BENCHMARK_MAIN();
