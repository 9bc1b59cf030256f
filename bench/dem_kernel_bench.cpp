// Kernel throughput: particle-steps per second for a dense packing of Hertz–Mindlin spheres
// compressed between platens in a cylinder (issue "DEM kernel" benchmark scene, reduced size
// options). Reports; asserts nothing. Run: build/bench/dem_kernel_bench
#include <benchmark/benchmark.h>

#include <random>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/system.h"

using namespace demfe::dem;

namespace {

// N spheres of diameter 2 mm on a jittered cubic lattice (touching), G = 28 GPa, nu = 0.25,
// mu = 0.5, rho = 2650, in a cylinder with a top platen moving down.
System make_packing(int n) {
  Material g;
  g.shear_modulus = 28e9;
  g.poisson_ratio = 0.25;
  g.friction = 0.5;
  Material w = g;
  w.friction = 0.0;
  KernelSettings s;
  s.local_damping = 0.7;
  System sys({g, w}, HertzMindlin{}, s);
  const double d = 2e-3, sp = 0.999 * d;
  const int side = static_cast<int>(std::ceil(std::sqrt(n / 20.0)));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int made = 0;
  for (int k = 0; made < n; ++k)
    for (int i = 0; i < side && made < n; ++i)
      for (int j = 0; j < side && made < n; ++j, ++made)
        sys.add_particle(Vec3((i - side / 2) * sp, (j - side / 2) * sp, (k + 0.5) * sp) +
                             1e-6 * Vec3(u(rng), u(rng), u(rng)),
                         0.5 * d, 0);
  double top = 0.0;
  for (const auto& x : sys.particles().position) top = std::max(top, x.z() + 0.5 * d);
  PlaneWall b;
  b.material = 1;
  PlaneWall t = b;
  t.point = Vec3(0, 0, top);
  t.normal = -Vec3::UnitZ();
  t.velocity = Vec3(0, 0, -0.01);
  sys.walls().planes = {b, t};
  CylinderWall c;
  c.radius = 0.5 * side * sp * 1.5;
  c.material = 1;
  sys.walls().cylinders = {c};
  // Step fixed at 0.25 of the Rayleigh step, as in the comparison with other codes.
  sys.settings().fixed_time_step = 0.25 * sys.rayleigh_time_step();
  sys.update_time_step();
  return sys;
}

void BM_HertzPacking(benchmark::State& state) {
#ifdef _OPENMP
  omp_set_num_threads(static_cast<int>(state.range(1)));
#endif
  System sys = make_packing(static_cast<int>(state.range(0)));
  for (int k = 0; k < 50; ++k) sys.step();  // warm-up: contacts and lists formed
  for (auto _ : state) sys.step();
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sys.particles().size(), benchmark::Counter::kIsRate);
  state.counters["contacts"] = static_cast<double>(sys.contact_count());
}

}  // namespace

BENCHMARK(BM_HertzPacking)->Args({20000, 1})->Args({20000, 2})->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_MAIN();
