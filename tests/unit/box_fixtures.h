// Shared builders of the kernel tests: grains on a jittered cubic lattice inside a box of six
// plane walls, and a Weibull parallel-bond recipe.
#pragma once

#include <random>

#include "dem/bonds.h"
#include "dem/system.h"

namespace demfe::dem::fixtures {

// n^3 grains of radius r (1 +- radius_spread) at spacing sp, each displaced by up to `jitter`
// [m] per axis, seeded; material 0.
inline void add_jittered_lattice(System& sys, int n, double sp, double r, double jitter, double radius_spread,
                                 unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        sys.add_particle(Vec3((i + 0.5) * sp, (j + 0.5) * sp, (k + 0.5) * sp) + jitter * Vec3(u(rng), u(rng), u(rng)),
                         r * (1.0 + radius_spread * u(rng)), 0);
}

// One material, no local damping and a fixed time step dt [s]: the hand-placed scenes of a few
// grains in the kernel tests.
inline System undamped_system(double dt, const Material& material = Material{}) {
  KernelSettings s;
  s.local_damping = 0.0;
  s.fixed_time_step = dt;
  return System({material}, LinearSpring{}, s);
}

// Six plane walls of material `material` around [0, L]^3 (bottom, top, x0, x1, y0, y1); the top
// wall (planes[1]) moves down at top_speed [m/s].
inline void add_box_walls(System& sys, double L, double top_speed, int material) {
  const char* names[] = {"bottom", "top", "x0", "x1", "y0", "y1"};
  const Vec3 points[] = {Vec3::Zero(), Vec3(0, 0, L), Vec3::Zero(), Vec3(L, 0, 0), Vec3::Zero(), Vec3(0, L, 0)};
  const Vec3 normals[] = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY()};
  for (int w = 0; w < 6; ++w) {
    PlaneWall pw;
    pw.name = names[w];
    pw.point = points[w];
    pw.normal = normals[w];
    pw.material = material;
    sys.walls().planes.push_back(pw);
  }
  sys.walls().planes[1].velocity = Vec3(0, 0, -top_speed);
}

// Parallel bonds of half the smaller radius, 1e13 Pa/m, Weibull (m = 1) strengths of mean
// `strength` [Pa] in tension and shear.
inline BondRecipe weibull_parallel_bonds(double strength) {
  BondRecipe recipe;
  recipe.kind = BondKind::parallel;
  recipe.radius_multiplier = 0.5;
  recipe.normal_stiffness = recipe.shear_stiffness = 1e13;
  recipe.normal_strength = recipe.shear_strength = strength;
  recipe.distribution.kind = StrengthDistributionKind::weibull;
  recipe.distribution.weibull_modulus = 1.0;
  return recipe;
}

}  // namespace demfe::dem::fixtures
