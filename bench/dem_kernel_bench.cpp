// DEM kernel benchmarks (issue "DEM kernel"). They report, they assert nothing.
//   BM_DenseHertzCylinder/threads/sort
//                                   full steps of a dense packing of 20000 Hertz–Mindlin spheres
//                                   (d = 2 mm, G = 28 GPa, nu = 0.25, mu = 0.5, rho = 2650) made
//                                   by radius expansion in a cylinder and compressed by the top
//                                   platen; step 0.25 of the Rayleigh step; neighbour rebuilds,
//                                   damping and walls included; sort = spatial sort interval
//                                   (0: particles stay in the random order of the generation).
//   BM_NeighbourSearch/ratio/levels broad phase of a frozen 20000-sphere packing with a
//                                   fractal-like grading (fractal_diameters) of size ratio 1..1000;
//                                   levels = 64 the hierarchical grid, 1 a single uniform grid.
//   BM_ContactForces/ratio          force evaluation on the same frozen packings.
//   BM_DenseFractalCylinder/ratio   full steps of 20000 spheres of the same gradings, packed
//                                   geometrically (relaxed_fractal_packing) in a cylinder and
//                                   loaded by the top platen to 1 MPa; density scaling to the step
//                                   of BM_DenseHertzCylinder, re-evaluated every step.
//   BM_ParticleCount/particles/threads
//                                   full steps of 1000 to 100000 equal spheres of 2 mm packed
//                                   and loaded the same way, timed as BM_DenseHertzCylinder.
//   BM_SmallLoop/omp_region         a sum over 155 items on one thread: omp_region = 1 in an
//                                   OpenMP parallel-for region (what the kernel's loops were),
//                                   0 through reduce_indices (dem/parallel_loops.h), which skips
//                                   OpenMP for loops too small to share.
// Run: build/bench/dem_kernel_bench [--benchmark_filter=...]. The dense packing is generated once
// and cached as dense_hertz_20000.csv in the working directory, the fractal ones as
// relaxed_fractal_<ratio>_<count>.csv and, loaded, loaded_fractal_<ratio>_<count>.csv and
// .region (about 3 minutes for the four gradings).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/neighbour_search.h"
#include "dem/parallel_loops.h"
#include "dem/specimen.h"
#include "dem/system.h"

using namespace demfe::dem;

namespace {

Material quartz() {
  Material g;
  g.shear_modulus = 28e9;
  g.poisson_ratio = 0.25;
  g.friction = 0.5;
  g.density = 2650.0;
  return g;
}

// Cylinder D = H holding 20000 spheres of 2 mm at e = 0.62 (dense for a monodisperse packing
// with wall effects).
constexpr int kParticles = 20000;
constexpr double kDiameter = 2e-3;

CylinderRegion dense_region() {
  const double vs = kParticles * M_PI / 6.0 * kDiameter * kDiameter * kDiameter;
  const double v = vs * 1.62;
  const double d = std::cbrt(4.0 * v / M_PI);
  return {0.5 * d, 0.0, d};
}

void add_container(System& sys, const CylinderRegion& region) {
  make_cylinder_container(sys.walls(), region.z_min, region.z_max, region.radius, 1);
}

// The timed benchmarks' system: quartz grains (material 0) in a frictionless cylinder with
// platens (material 1).
System cylinder_system(const CylinderRegion& region, const KernelSettings& settings) {
  Material g = quartz(), w = quartz();
  w.friction = 0.0;
  System sys({g, w}, HertzMindlin{}, settings);
  add_container(sys, region);
  return sys;
}

// 200 steps to engage the platen and load the contacts, then the timed steps; reports
// particle-steps per second, contacts per particle and the list rebuilds of the timed steps.
void time_steps(benchmark::State& state, System& sys) {
  for (int k = 0; k < 200; ++k) sys.step();
  const std::size_t rebuilds_before = sys.neighbour_rebuilds();
  for (auto _ : state) sys.step();
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sys.particles().size(), benchmark::Counter::kIsRate);
  state.counters["contacts_per_particle"] =
      2.0 * static_cast<double>(sys.contact_count()) / static_cast<double>(sys.particles().size());
  state.counters["rebuilds"] = static_cast<double>(sys.neighbour_rebuilds() - rebuilds_before);
}

std::vector<PackedSphere> dense_packing() {
  const std::string cache = "dense_hertz_20000.csv";
  if (std::filesystem::exists(cache)) return read_packing(cache);
  Material g = quartz();
  g.friction = 0.0;
  Material w = g;
  System sys({g, w}, HertzMindlin{}, KernelSettings{});
  const CylinderRegion region = dense_region();
  add_container(sys, region);
  std::mt19937_64 rng(1);
  RadiusExpansionSettings rs;
  rs.max_relaxation_steps = 5000;
  expand_radii(sys, monodisperse_diameters(kDiameter, region.volume(), 0.62), region, 0, rs, rng);
  write_packing(cache, sys.particles());
  return read_packing(cache);
}

void BM_DenseHertzCylinder(benchmark::State& state) {
#ifdef _OPENMP
  omp_set_num_threads(static_cast<int>(state.range(0)));
#endif
  const auto packing = dense_packing();
  KernelSettings ks;
  ks.spatial_sort_interval = static_cast<int>(state.range(1));
  System sys = cylinder_system(dense_region(), ks);
  for (const auto& s : packing) sys.add_particle(s.position, s.radius, 0);
  double top = 0.0;
  for (const auto& s : packing) top = std::max(top, s.position.z() + s.radius);
  sys.walls().planes[1].point.z() = top;
  sys.walls().planes[1].velocity = Vec3(0, 0, -0.05);
  sys.settings().fixed_time_step = 0.25 * sys.rayleigh_time_step();
  sys.update_time_step();
  time_steps(state, sys);
}

// Diameters of 20000 spheres with N(>d) ~ d^-D between d_max/ratio and d_max = 2 mm, drawn from
// rng, largest first. D = 2.5, the fractal dimension of crushed sand, cannot span a large ratio with
// 20000 particles: the expected largest of N draws is d_min N^(1/D), 52 d_min, so a nominal
// ratio of 100 or 1000 would realize about 50. Where it must, D is lowered to
// ln(N/10)/ln(ratio), which leaves about 10 (2^D - 1) particles in the top octave
// (d_max/2..d_max): D = 2.5 at ratio 10, 1.65 at 100, 1.10 at 1000.
std::vector<double> fractal_diameters(double ratio, std::mt19937_64& rng, int count = kParticles) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double d_max = 2e-3, d_min = d_max / ratio;
  const double D = ratio > 1.0 ? std::min(2.5, std::log(count / 10.0) / std::log(ratio)) : 0.0;
  std::vector<double> d(static_cast<std::size_t>(count));
  for (auto& x : d) {
    // Inverse CDF of the truncated power law N(>d) ~ d^-D.
    const double a = std::pow(d_max, -D), b = std::pow(d_min, -D);
    x = ratio == 1.0 ? d_max : std::pow(a + u(rng) * (b - a), -1.0 / D);
  }
  std::sort(d.begin(), d.end(), std::greater<>());
  return d;
}

// Frozen loose packing of fractal_diameters(ratio): random sequential insertion of
// non-overlapping spheres, largest first, in a box sized for solid fraction 0.35, then all radii
// inflated by 2 % to create contacts.
ParticleStore fractal_packing(double ratio) {
  static std::map<double, ParticleStore> cache;
  const auto it = cache.find(ratio);
  if (it != cache.end()) return it->second;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<double> d = fractal_diameters(ratio, rng);  // then the positions, same stream
  double vs = 0.0;
  for (const double x : d) vs += M_PI / 6.0 * x * x * x;
  const double L = std::cbrt(vs / 0.35);
  ParticleStore p;
  HierarchicalGrid grid;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  // Insert in batches, rejecting candidates that overlap anything placed before.
  for (const double x : d) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Vec3 c(u(rng) * L, u(rng) * L, u(rng) * L);
      bool free = true;
      for (std::size_t q = 0; q < p.size() && free; ++q) {
        const double cut = 0.5 * x + p.radius[q];
        if ((p.position[q] - c).squaredNorm() < cut * cut) free = false;
      }
      if (free) {
        p.add(c, 0.5 * x, 2650.0, 0);
        break;
      }
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) p.set_radius(i, 1.02 * p.radius[i], 2650.0);
  cache.emplace(ratio, p);
  return p;
}

void BM_NeighbourSearch(benchmark::State& state) {
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  const double ratio = static_cast<double>(state.range(0));
  const ParticleStore p = fractal_packing(ratio);
  HierarchicalGrid grid(static_cast<int>(state.range(1)));
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (auto _ : state) grid.find_pairs(p, 0.1 * p.min_radius(), pairs);
  state.counters["particles_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * p.size(), benchmark::Counter::kIsRate);
  state.counters["pairs_per_particle"] = static_cast<double>(pairs.size()) / p.size();
  state.counters["levels"] = static_cast<double>(grid.level_count());
}

void BM_ContactForces(benchmark::State& state) {
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  const ParticleStore p = fractal_packing(static_cast<double>(state.range(0)));
  System sys({quartz()}, HertzMindlin{}, KernelSettings{});
  for (std::size_t i = 0; i < p.size(); ++i) sys.add_particle(p.position[i], p.radius[i], 0);
  sys.set_time_step(1e-9);
  sys.update_neighbours();
  for (auto _ : state) sys.compute_forces();
  state.counters["particles_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * p.size(), benchmark::Counter::kIsRate);
  state.counters["contacts_per_particle"] = 2.0 * static_cast<double>(sys.contact_count()) / p.size();
}


// Packing of fractal_diameters(ratio) in a cylinder D = H, made geometrically. Radius expansion
// cannot make it: every increment grows each radius by the same factor, so a coarse grain grows
// `ratio` times a fine neighbour's growth, buries it and the step throws it out
// (docs/performance.md). Here there is no inertia and no step. The spheres start at random
// positions in a cylinder sized for solid fraction 0.8; Gauss-Seidel sweeps move every
// overlapping pair apart along its normal, each sphere by the other's share of the pair's volume
// (r_j^3/(r_i^3 + r_j^3): the pair's centre of volume stays and a fine grain gives way to a coarse
// one), and push spheres back inside the walls. While 100 sweeps cannot bring every overlap below
// 1e-3 of the smaller radius, the cylinder swells affinely by 0.5 % in solid fraction. The
// packing returned is the first that relaxed: about as dense as the grading packs (0.63 for
// equal spheres), its grains close but hardly touching; loaded_fractal_packing loads it.
struct FractalPacking {
  std::vector<PackedSphere> spheres;
  CylinderRegion region;
};

FractalPacking relaxed_fractal_packing(double ratio, int count) {
  const std::string cache =
      "relaxed_fractal_" + std::to_string(static_cast<int>(ratio)) + "_" + std::to_string(count) + ".csv";
  const auto done = [&cache]() {
    FractalPacking out;
    out.spheres = read_packing(cache);
    for (const auto& s : out.spheres) {  // the bounding cylinder: axis on z, base at z = 0
      out.region.radius = std::max(out.region.radius, std::hypot(s.position.x(), s.position.y()) + s.radius);
      out.region.z_max = std::max(out.region.z_max, s.position.z() + s.radius);
    }
    return out;
  };
  if (std::filesystem::exists(cache)) return done();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<double> d = fractal_diameters(ratio, rng, count);  // then the positions
  double vs = 0.0;
  for (const double x : d) vs += M_PI / 6.0 * x * x * x;
  const auto height_for = [vs](double fraction) { return std::cbrt(4.0 * vs / fraction / M_PI); };
  double H = height_for(0.8), R = 0.5 * H;
  ParticleStore p;
  for (const double x : d) {
    const double r = 0.5 * x, rho = (R - r) * std::sqrt(u(rng)), t = 2.0 * M_PI * u(rng);
    p.add(Vec3(rho * std::cos(t), rho * std::sin(t), r + (H - 2.0 * r) * u(rng)), r, 2650.0, 0);
  }
  // Candidate pairs within the sum of margins 0.25 r; rebuilt when a sphere has moved more than
  // its margin since the last build, so no overlapping pair is missed.
  std::vector<double> margin(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) margin[i] = 0.25 * p.radius[i];
  HierarchicalGrid grid;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  std::vector<Vec3> built_at;
  const auto needs_rebuild = [&]() {
    for (std::size_t i = 0; i < built_at.size(); ++i)
      if ((p.position[i] - built_at[i]).squaredNorm() > margin[i] * margin[i]) return true;
    return built_at.empty();
  };
  const auto relaxes = [&]() {
    for (int sweep = 0; sweep < 100; ++sweep) {
      if (needs_rebuild()) {
        grid.find_pairs(p, margin, pairs);
        built_at = p.position;
      }
      double worst = 0.0;  // largest overlap met in this sweep, over the smaller radius
      for (const auto& [i, j] : pairs) {
        const Vec3 b = p.position[j] - p.position[i];
        const double dist = b.norm(), ri = p.radius[i], rj = p.radius[j], overlap = ri + rj - dist;
        if (overlap <= 0.0 || dist == 0.0) continue;
        worst = std::max(worst, overlap / std::min(ri, rj));
        const double vi = ri * ri * ri, vj = rj * rj * rj;
        const Vec3 n = b / dist;
        p.position[i] -= (overlap * vj / (vi + vj)) * n;
        p.position[j] += (overlap * vi / (vi + vj)) * n;
      }
      for (std::size_t i = 0; i < p.size(); ++i) {
        Vec3& x = p.position[i];
        const double r = p.radius[i], rho = std::hypot(x.x(), x.y());
        if (rho + r > R) {
          worst = std::max(worst, (rho + r - R) / r);
          x.x() *= (R - r) / rho;
          x.y() *= (R - r) / rho;
        }
        worst = std::max(worst, std::max(r - x.z(), x.z() + r - H) / r);
        x.z() = std::clamp(x.z(), r, H - r);
      }
      if (worst < 1e-3) return true;
    }
    return false;
  };
  for (double phi = 0.8; !relaxes();) {
    phi /= 1.005;
    const double s = height_for(phi) / H;
    H *= s;
    R *= s;
    for (auto& x : p.position) x = Vec3(s * x.x(), s * x.y(), s * x.z());
  }
  write_packing(cache, p);
  return done();
}

// Settings of BM_DenseFractalCylinder: density scaling to 0.25 of the Rayleigh step of a 2 mm
// grain, pi r sqrt(rho/G)/(0.1631 nu + 0.8766), the step of BM_DenseHertzCylinder, re-evaluated
// at every step as the crushing scenes do (real masses would give the fines a step `ratio` times
// smaller, so they would hardly move in a timed step).
System fractal_system(const CylinderRegion& region) {
  const Material g = quartz();
  KernelSettings ks;
  ks.spatial_sort_interval = 10;
  ks.density_scaling_step =
      0.25 * M_PI * 1e-3 * std::sqrt(g.density / g.shear_modulus) / (0.1631 * g.poisson_ratio + 0.8766);
  ks.time_step_update_interval = 1;
  return cylinder_system(region, ks);
}

// relaxed_fractal_packing(ratio, count) loaded by the top platen, moving down at 0.25 m/s, until
// it carries 1 MPa; cached as loaded_fractal_<ratio>_<count>.csv with the platen height and the
// cylinder radius in loaded_fractal_<ratio>_<count>.region.
FractalPacking loaded_fractal_packing(double ratio, int count = kParticles) {
  const std::string stem =
      "loaded_fractal_" + std::to_string(static_cast<int>(ratio)) + "_" + std::to_string(count);
  FractalPacking out;
  if (!std::filesystem::exists(stem + ".region")) {
    const FractalPacking relaxed = relaxed_fractal_packing(ratio, count);
    System sys = fractal_system(relaxed.region);
    for (const auto& s : relaxed.spheres) sys.add_particle(s.position, s.radius, 0);
    PlaneWall& platen = sys.walls().planes[1];
    platen.velocity = Vec3(0, 0, -0.25);
    const double load = 1e6 * relaxed.region.volume() / relaxed.region.z_max;
    for (int k = 0; platen.force.z() < load; ++k) {
      if (k == 500000) throw std::runtime_error(stem + ": the platen did not reach 1 MPa in 500000 steps");
      sys.step();
    }
    write_packing(stem + ".csv", sys.particles());
    std::ofstream(stem + ".region") << std::setprecision(17) << platen.point.z() << ' ' << relaxed.region.radius << '\n';
  }
  out.spheres = read_packing(stem + ".csv");
  std::ifstream(stem + ".region") >> out.region.z_max >> out.region.radius;
  return out;
}

void BM_DenseFractalCylinder(benchmark::State& state) {
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  const FractalPacking packing = loaded_fractal_packing(static_cast<double>(state.range(0)));
  System sys = fractal_system(packing.region);
  for (const auto& s : packing.spheres) sys.add_particle(s.position, s.radius, 0);
  PlaneWall& platen = sys.walls().planes[1];
  platen.velocity = Vec3(0, 0, -0.05);
  time_steps(state, sys);
  state.counters["steps_per_rebuild"] =
      static_cast<double>(state.iterations()) / std::max(1.0, static_cast<double>(state.counters["rebuilds"]));
  double vs = 0.0;
  for (const auto& s : packing.spheres) vs += 4.0 / 3.0 * M_PI * s.radius * s.radius * s.radius;
  state.counters["solid_fraction"] = vs / packing.region.volume();
  state.counters["platen_stress_Pa"] = platen.force.z() / (M_PI * packing.region.radius * packing.region.radius);
}

// The loaded equal-sphere packing of `count` grains, timed with the settings of
// BM_DenseHertzCylinder: real masses, step 0.25 of the Rayleigh step, re-evaluated every 50 steps.
void BM_ParticleCount(benchmark::State& state) {
#ifdef _OPENMP
  omp_set_num_threads(static_cast<int>(state.range(1)));
#endif
  const FractalPacking packing = loaded_fractal_packing(1.0, static_cast<int>(state.range(0)));
  KernelSettings ks;
  ks.spatial_sort_interval = 10;
  System sys = cylinder_system(packing.region, ks);
  for (const auto& s : packing.spheres) sys.add_particle(s.position, s.radius, 0);
  sys.walls().planes[1].velocity = Vec3(0, 0, -0.05);
  sys.settings().fixed_time_step = 0.25 * sys.rayleigh_time_step();
  sys.update_time_step();
  time_steps(state, sys);
}

void BM_SmallLoop(benchmark::State& state) {
#ifdef _OPENMP
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  const std::vector<double> v(155, 1.0);  // one value per grain of tests/app/oedometer_short.prm
  const bool omp_region = state.range(0) != 0;
  for (auto _ : state) {
    double sum = 0.0;
    if (omp_region) {
#pragma omp parallel for reduction(+ : sum) schedule(static) if (v.size() > kParallelThreshold)
      for (std::size_t i = 0; i < v.size(); ++i) sum += v[i];
    } else {
      sum = reduce_indices(v.size(), 0.0, [&](std::size_t i) { return v[i]; }, std::plus<double>());
    }
    benchmark::DoNotOptimize(sum);
  }
#ifdef _OPENMP
  omp_set_num_threads(threads_before);
#endif
}

}  // namespace

BENCHMARK(BM_DenseHertzCylinder)
    ->ArgsProduct({{1, 2}, {0, 10}})
    ->ArgNames({"threads", "sort"})
    ->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_NeighbourSearch)
    ->ArgsProduct({{1, 10, 100, 1000}, {64, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK(BM_ContactForces)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_DenseFractalCylinder)
    ->Arg(1)->Arg(10)->Arg(100)->Arg(1000)
    ->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_ParticleCount)
    ->ArgsProduct({{1000, 3000, 10000, 30000, 100000}, {1, 2}})
    ->ArgNames({"particles", "threads"})
    ->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_SmallLoop)->Arg(1)->Arg(0)->ArgName("omp_region")->Unit(benchmark::kNanosecond)->UseRealTime();
BENCHMARK_MAIN();
