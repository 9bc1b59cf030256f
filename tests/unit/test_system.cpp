// Whole-system invariants: energy balance under wall compression, thread independence,
// a resting column carries exactly its weight.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <random>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/servo.h"
#include "dem/specimen.h"
#include "dem/system.h"
#include "tests/unit/box_fixtures.h"

using namespace demfe::dem;

namespace {

// n^3 grains of 1 mm (+-2 %) on a lattice of 2.05 mm jittered by 0.02 mm, seeded, in a box of
// walls of material 1 whose top moves down at top_speed [m/s].
void add_lattice_in_box(System& sys, int n, double top_speed) {
  const double sp = 2.05e-3;
  fixtures::add_jittered_lattice(sys, n, sp, 1e-3, 0.02e-3, 0.02, 3);
  fixtures::add_box_walls(sys, n * sp, top_speed, 1);
}

// Particles on a jittered cubic lattice in a box of six plane walls; the top wall moves down.
System compressed_box(double alpha, double viscous) {
  Material g;
  g.friction = 0.5;
  Material w = g;
  w.friction = 0.3;
  KernelSettings s;
  s.local_damping = alpha;
  s.viscous_damping = viscous;
  s.track_energy = true;
  System sys({g, w}, LinearSpring{}, s);
  add_lattice_in_box(sys, 6, 0.2);
  return sys;
}

}  // namespace

class EnergyBalance : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(EnergyBalance, ClosesWithinOnePercentOfWallWork) {
  System sys = compressed_box(GetParam().first, GetParam().second);
  sys.update_time_step();
  sys.compute_forces();
  const double e0 = sys.energy().balance();
  for (int k = 0; k < 30000; ++k) sys.step();
  const EnergyTally& e = sys.energy();
  ASSERT_GT(e.wall_work, 0.0);
  ASSERT_GT(sys.contact_count(), 100u);
  // Balance: kinetic + strain + slip + damping + viscous - wall work = initial. The leapfrog's
  // half-step kinetic energy and the explicit wall work are first-order in dt per event, so the
  // 1 % bound of the issue (relative to the work put in) is the tolerance.
  EXPECT_NEAR(e.balance() - e0, 0.0, 0.01 * e.wall_work)
      << "kinetic " << e.kinetic << " strain " << e.strain << " slip " << e.slip_dissipated
      << " damping " << e.damping_dissipated << " viscous " << e.viscous_dissipated << " work "
      << e.wall_work;
}

INSTANTIATE_TEST_SUITE_P(DampingOnOff, EnergyBalance,
                         ::testing::Values(std::make_pair(0.0, 0.0), std::make_pair(0.7, 0.0),
                                           std::make_pair(0.0, 0.2)));

// 13^3 grains on a jittered lattice, compressed for 2000 steps: about 7000 pairs, above the
// size from which the force loop runs in parallel chunks (System::compute_pair_forces).
System compressed_lattice(int sort_interval) {
  Material g;
  g.friction = 0.5;
  KernelSettings s;
  s.spatial_sort_interval = sort_interval;
  System sys({g, g}, LinearSpring{}, s);
  add_lattice_in_box(sys, 13, 2.0);
  sys.update_time_step();
  for (int k = 0; k < 2000; ++k) sys.step();
  return sys;
}

std::map<GlobalId, Vec3> forces_by_id(const System& sys) {
  std::map<GlobalId, Vec3> out;
  for (std::size_t i = 0; i < sys.particles().size(); ++i) out[sys.particles().global_id[i]] = sys.particles().force[i];
  return out;
}

// Largest contact force [N]: a particle's net force is a small remainder of forces this large,
// so round-off in the net force is measured against it.
double max_contact_force(const System& sys) {
  double m = 0.0;
  for (std::size_t c = 0; c < sys.pair_list().size(); ++c) m = std::max(m, sys.pair_force(c).norm());
  return m;
}

// The same state stepped with one and with two threads: the forces differ by round-off only
// (two threads add the shares of contacts crossing between their chunks in another order), and
// two runs with two threads are identical to the bit.
TEST(System, ThreadsChangeRoundOffOnlyAndRunsRepeatBitForBit) {
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  const System start = compressed_lattice(5);
  ASSERT_GT(start.pair_list().size(), 4096u);
  ASSERT_GT(start.contact_count(), 3000u);
  std::map<GlobalId, Vec3> f[2];
  double scale = 0.0;
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    System sys = start;
    sys.step();
    f[t] = forces_by_id(sys);
    scale = max_contact_force(sys);
  }
  omp_set_num_threads(2);
  const System again = compressed_lattice(5);
  omp_set_num_threads(saved);
  ASSERT_EQ(again.particles().size(), start.particles().size());
  for (std::size_t i = 0; i < start.particles().size(); ++i) {
    EXPECT_EQ(again.particles().position[i], start.particles().position[i]) << i;
    EXPECT_EQ(again.particles().force[i], start.particles().force[i]) << i;
  }
  // A particle's force is a sum of at most ~12 contact forces: reordering it changes the last
  // bits, a few 1e-16 of the largest contact force; 1e-14 leaves a margin.
  ASSERT_GT(scale, 0.0);
  for (const auto& [id, v] : f[0]) EXPECT_LE((v - f[1].at(id)).norm(), 1e-14 * scale) << "particle " << id;
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

// The critical step's per-particle sums are gathered in the force loop, chunk by chunk, with
// the shares of contacts crossing between chunks added after. On one and on two threads every
// particle's step must come from all its contacts: an interior grain (no wall within reach)
// with n touching neighbours has k_tran = n max(k_n, k_s) and k_rot = n k_s r^2 (linear
// springs, one material), so dt_i = min(sqrt(m_i/k_tran), sqrt(I_i/k_rot)) in closed form.
// With k_s = k_n the rotational term binds (I = 0.4 m r^2), with k_s = 0.1 k_n the
// translational one, so both sums are checked.
TEST(System, CriticalStepsSumEveryContactOnAnyThreadCount) {
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  const System start = compressed_lattice(0);
  ASSERT_GT(start.pair_list().size(), 4096u);  // the force loop runs in two chunks
  for (const double shear_ratio : {1.0, 0.1}) {
    std::vector<double> dt[2];
    for (int t = 0; t < 2; ++t) {
      omp_set_num_threads(t + 1);
      System sys = start;
      sys.set_stiffness(0, 1e7, shear_ratio * 1e7);
      sys.compute_forces();
      dt[t] = sys.particle_critical_steps();
      const ParticleStore& p = sys.particles();
      const auto k = LinearSpring::pair(sys.materials()[0], sys.materials()[0]);
      std::vector<int> neighbours(p.size(), 0);
      for (const auto& c : sys.pair_list())
        if ((p.position[c.j] - p.position[c.i]).norm() < p.radius[c.i] + p.radius[c.j]) ++neighbours[c.i], ++neighbours[c.j];
      std::size_t interior = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        bool near_wall = false;
        for (const auto& w : sys.walls().planes) near_wall |= w.distance(p.position[i]) < 2.0 * p.radius[i];
        if (near_wall || neighbours[i] == 0) continue;
        ++interior;
        const double n = neighbours[i], r = p.radius[i];
        const double expected = std::min(std::sqrt(1.0 / (p.inv_inertial_mass[i] * n * std::max(k.kn, k.ks))),
                                         std::sqrt(1.0 / (p.inv_inertial_inertia[i] * n * k.ks * r * r)));
        // Sums of n equal terms against n times the term: round-off of a few 1e-16.
        EXPECT_NEAR(dt[t][i], expected, 1e-13 * expected)
            << "particle " << i << ", " << t + 1 << " thread(s), k_s/k_n " << shear_ratio;
      }
      EXPECT_GT(interior, 1000u);
    }
    // Every particle, walls included, gets the same step on both thread counts up to the
    // round-off of summing its contacts in another order.
    ASSERT_EQ(dt[0].size(), dt[1].size());
    for (std::size_t i = 0; i < dt[0].size(); ++i) EXPECT_NEAR(dt[0][i], dt[1][i], 1e-13 * dt[0][i]) << i;
  }
  omp_set_num_threads(saved);
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

// The force loop gathers the critical step's sums only when the step is evaluated before the
// next loop; any other evaluation takes them from the pairs' geometry. Both must give the same
// steps, for pressing contacts and for overlaps being released (Hertz counts a released contact
// at its full geometric overlap, a linear spring only while it presses). One thread: both add
// each particle's shares in pair order, so the steps agree to the bit.
TEST(System, StepSumsFromTheGeometryEqualThoseOfTheForceLoop) {
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  Material g;
  g.shear_modulus = 28e9;
  g.poisson_ratio = 0.25;
  g.friction = 0.5;
  g.density = 2650.0;
  for (const bool hertz : {true, false}) {
    KernelSettings s;
    System sys({g, g}, hertz ? ContactLaw{HertzMindlin{}} : ContactLaw{LinearSpring{}}, s);
    add_lattice_in_box(sys, 6, 0.5);
    sys.update_time_step();
    for (int k = 0; k < 3000; ++k) sys.step();
    // Two touching pairs released: one by half its overlap (pressing), one by twice (not yet).
    System plain = sys;
    plain.compute_forces();
    const std::vector<double> plain_steps = plain.particle_critical_steps();
    const ParticleStore& p = sys.particles();
    int released = 0;
    for (std::size_t k = 0; k < sys.pair_list().size(); ++k) {
      const auto& c = sys.pair_list()[k];
      const double overlap = p.radius[c.i] + p.radius[c.j] - (p.position[c.j] - p.position[c.i]).norm();
      if (overlap <= 0.0) continue;
      const auto [gid_i, gid_j] = sys.pair_global_ids(k);
      sys.release_overlap(gid_i, gid_j, (released == 0 ? 0.5 : 2.0) * overlap, 1000);
      if (++released == 2) break;
    }
    ASSERT_EQ(released, 2);
    sys.update_neighbours();
    System gathered = sys, from_geometry = sys;
    gathered.settings().time_step_update_interval = 1;  // evaluated at the next step: gathered
    from_geometry.settings().time_step_update_interval = 1000000;
    gathered.compute_forces();
    from_geometry.compute_forces();
    const std::vector<double> expected = gathered.particle_critical_steps();
    const std::vector<double> actual = from_geometry.particle_critical_steps();
    ASSERT_EQ(expected.size(), actual.size());
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_EQ(actual[i], expected[i]) << "particle " << i << (hertz ? ", Hertz" : ", linear");
    // A linear contact released beyond its overlap no longer counts: the comparison covers it.
    if (!hertz) {
      EXPECT_NE(expected, plain_steps);
    }
  }
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
}

// The spatial sort only renumbers particles: a sorted copy of a state continues with the same
// forces up to round-off, keeps every contact history, and puts particles that are close in
// space close in memory.
TEST(System, SpatialSortChangesTheOrderNotThePhysics) {
  const double sp = 2.05e-3;  // lattice spacing [m]
  // Sites shuffled, so that consecutive indices start far apart in space.
  Material g;
  g.friction = 0.5;
  System plain({g, g}, LinearSpring{}, KernelSettings{});
  const int n = 8;
  std::vector<Vec3> sites;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) sites.emplace_back((i + 0.5) * sp, (j + 0.5) * sp, (k + 0.5) * sp);
  std::mt19937_64 rng(11);
  std::shuffle(sites.begin(), sites.end(), rng);
  for (const Vec3& x : sites) plain.add_particle(x, 1.03e-3, 0);  // lattice neighbours overlap
  fixtures::add_box_walls(plain, n * sp, 2.0, 1);
  plain.update_time_step();
  for (int k = 0; k < 3000; ++k) plain.step();
  ASSERT_GT(plain.contact_count(), 1000u);
  auto mean_gap = [](const System& s) {
    double sum = 0.0;
    for (std::size_t i = 1; i < s.particles().size(); ++i)
      sum += (s.particles().position[i] - s.particles().position[i - 1]).norm();
    return sum / static_cast<double>(s.particles().size() - 1);
  };
  System sorted = plain;
  sorted.settings().spatial_sort_interval = 1;
  sorted.particles_changed();  // next step rebuilds the lists, and sorts
  sorted.step();
  plain.particles_changed();
  plain.step();
  // Shuffled lattice: consecutive particles about 5 spacings apart (mean distance of two random
  // points in a cube is 0.66 of its edge); Z-order: close to one spacing.
  EXPECT_GT(mean_gap(plain), 3.0 * sp);
  EXPECT_LT(mean_gap(sorted), 1.6 * sp);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < plain.particles().size(); ++i)
    moved += plain.particles().global_id[i] != sorted.particles().global_id[i];
  EXPECT_GT(moved, plain.particles().size() / 2);
  const auto fp = forces_by_id(plain), fs = forces_by_id(sorted);
  const double scale = max_contact_force(plain);  // round-off as in the thread test above
  ASSERT_GT(scale, 0.0);
  for (const auto& [id, v] : fp) EXPECT_LE((v - fs.at(id)).norm(), 1e-14 * scale) << "particle " << id;
  // Every history carried over (keyed by global ids), to round-off.
  std::size_t sliding_or_sheared = 0;
  for (std::size_t k = 0; k < plain.pair_list().size(); ++k) {
    const auto [gid_i, gid_j] = plain.pair_global_ids(k);
    const Vec3 h = plain.pair_list()[k].shear_force, hs = sorted.shear_history(gid_i, gid_j);
    sliding_or_sheared += h.squaredNorm() > 0.0;
    EXPECT_LE((h - hs).norm(), 1e-14 * scale);
  }
  EXPECT_GT(sliding_or_sheared, 500u);
}

TEST(System, RestingColumnCarriesItsWeight) {
  Material g;
  Material w = g;
  w.normal_stiffness = 1e8;
  KernelSettings s;
  s.gravity = Vec3(0, 0, -9.81);
  System sys({g, w}, LinearSpring{}, s);
  const double r = 1e-3;
  for (int k = 0; k < 5; ++k) sys.add_particle(Vec3(0, 0, r * (1.1 + 2.2 * k)), r, 0);
  PlaneWall bottom;
  bottom.material = 1;
  sys.walls().planes.push_back(bottom);
  for (int k = 0; k < 200000; ++k) sys.step();
  const double weight = 5 * sys.particles().mass[0] * 9.81;
  // At rest the platen force equals the weight; 1e-6 allows the residual oscillation left by
  // local damping after 200000 steps.
  EXPECT_NEAR(-sys.walls().planes[0].force.z() / weight, 1.0, 1e-6);
  EXPECT_LT(sys.unbalanced_force_ratio(), 1e-6);
}

TEST(System, CylinderCarriesRadialLoad) {
  // One sphere pressed against the inside of a cylinder records the normal force as radial load.
  const Material g;
  System sys = fixtures::undamped_system(1e-8, g);
  CylinderWall c;
  c.radius = 0.01;
  sys.walls().cylinders.push_back(c);
  const double r = 1e-3, overlap = 1e-5;
  sys.add_particle(Vec3(c.radius - r + overlap, 0, 0), r, 0);
  sys.compute_forces();
  const double kn = LinearSpring::pair(g, g).kn;
  EXPECT_NEAR(sys.walls().cylinders[0].radial_force, kn * overlap, 1e-9 * kn * overlap);
  EXPECT_NEAR(sys.particles().force[0].x(), -kn * overlap, 1e-9 * kn * overlap);
}

TEST(System, SkiddingSphereSlidesAtTheCoulombLimitThenRolls) {
  // A sphere thrown along a plane without spin (gravity, equilibrium overlap, no damping)
  // skids with |F_s| = mu F_n exactly, decelerating at mu g while friction spins it up, until
  // it rolls at v = (5/7) v_0 (solid sphere: I = 2/5 m r^2).
  Material g;
  g.friction = 0.3;
  KernelSettings s;
  s.local_damping = 0.0;
  s.gravity = Vec3(0, 0, -9.81);
  s.fixed_time_step = 1e-7;
  s.track_energy = true;
  System sys({g}, LinearSpring{}, s);
  const double r = 1e-3, v0 = 0.01;
  const double m = g.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double kn = LinearSpring::pair(g, g).kn;
  sys.add_particle(Vec3(0, 0, r - m * 9.81 / kn), r, 0);
  sys.particles().velocity[0] = Vec3(v0, 0, 0);
  sys.walls().planes.push_back(PlaneWall{});
  int sliding_steps = 0;
  for (int k = 0; k < 20000; ++k) {
    sys.step();
    const Vec3 f = sys.particles().force[0];
    const double fn = f.z(), fs = std::hypot(f.x(), f.y());
    ASSERT_GT(fn, 0.0);
    EXPECT_LE(fs, 0.3 * fn * (1.0 + 1e-12));  // never above the Coulomb limit
    if (fs >= 0.3 * fn * (1.0 - 1e-12)) ++sliding_steps;
  }
  // Skidding lasts (2/7) v0 / (mu g) = 9.7e-4 s, 9700 steps; the spring's loading and the
  // normal oscillation blur the end by a few steps.
  EXPECT_NEAR(sliding_steps, 9707, 100);
  // Rolling speed 5/7 v0: 0.5 % allows the small stick-slip oscillation of the shear spring.
  EXPECT_NEAR(sys.particles().velocity[0].x() / (5.0 / 7.0 * v0), 1.0, 0.005);
  EXPECT_NEAR(sys.particles().angular_velocity[0].y() * r / sys.particles().velocity[0].x(), 1.0, 0.005);
  EXPECT_GT(sys.energy().slip_dissipated, 0.0);
}

TEST(System, ServoHoldsTheTargetStress) {
  // One sphere between two platens; the top platen is servo-controlled to a target stress over
  // a nominal area. At the end the stress is on target and both platens carry the same force.
  Material g;
  KernelSettings s;
  System sys({g}, LinearSpring{}, s);
  const double r = 1e-3, area = 4e-6, target = 2.5e5;  // 1 N
  sys.add_particle(Vec3(0, 0, r), r, 0);
  PlaneWall bottom, top;
  top.point = Vec3(0, 0, 2 * r + 1e-4);
  top.normal = -Vec3::UnitZ();
  sys.walls().planes = {bottom, top};
  ServoController servo;
  servo.target_stress = target;
  servo.max_speed = 0.05;
  int on_target = 0;
  for (int k = 0; k < 200000 && on_target < 2000; ++k) {
    sys.update_time_step_if_due();
    sys.update_neighbours();
    sys.compute_forces();
    sys.integrate();
    auto& w = sys.walls().planes[1];
    const double sigma = w.force.dot(-w.normal) / area;
    const double v = servo.update(sigma, area, w.stiffness, sys.time_step());
    w.velocity = v * w.normal;
    sys.move_walls();
    on_target = servo.on_target(sigma) ? on_target + 1 : 0;
  }
  const auto& w = sys.walls().planes;
  EXPECT_EQ(on_target, 2000);
  EXPECT_NEAR(w[1].force.z() / area, target, 0.01 * target);  // the servo's tolerance
  EXPECT_NEAR(-w[0].force.z(), w[1].force.z(), 1e-3 * w[1].force.z());  // equilibrium
}

namespace {
// The compressed box after 2000 steps, its contacts formed (the density-scaling tests).
System settled_box() {
  System sys = compressed_box(0.0, 0.0);
  sys.update_time_step();
  for (int k = 0; k < 2000; ++k) sys.step();
  return sys;
}
}  // namespace

TEST(System, DensityScalingReachesTheTargetStepAndConservesEnergy) {
  System sys = settled_box();
  const double natural = sys.pfc_critical_time_step();
  sys.settings().density_scaling_step = 5.0 * natural;
  sys.update_time_step();
  EXPECT_DOUBLE_EQ(sys.time_step(), 5.0 * natural);
  EXPECT_GT(sys.max_inertia_scale(), 25.0);
  // Every particle's scaled step covers the target with the safety fraction.
  const auto& p = sys.particles();
  const std::vector<double> dti = sys.particle_critical_steps();
  for (std::size_t i = 0; i < p.size(); ++i)
    EXPECT_GE(sys.settings().time_step_safety * dti[i] * (1.0 + 1e-12), sys.time_step());
  // Stable and energy-consistent with the inertial masses (same 1 % bound as above).
  sys.compute_forces();
  const double e0 = sys.energy().balance(), w0 = sys.energy().wall_work;
  for (int k = 0; k < 5000; ++k) sys.step();
  const double work = sys.energy().wall_work - w0;
  ASSERT_GT(work, 0.0);
  EXPECT_NEAR(sys.energy().balance() - e0, 0.0, 0.01 * work);
}

// A bound from outside the grains (the membrane and its contact, max_time_step) caps the density
// scaling target: the step is the bound, and the grains are scaled only as far as it needs.
TEST(System, DensityScalingStaysWithinTheMaximumStep) {
  System sys = settled_box();
  const double natural = sys.pfc_critical_time_step();
  sys.settings().density_scaling_step = 5.0 * natural;
  sys.settings().max_time_step = 2.0 * natural;
  sys.update_time_step();
  EXPECT_DOUBLE_EQ(sys.time_step(), 2.0 * natural);
  // (2 / 0.8)^2 = 6.25 at most for the stiffest particle, against (5 / 0.8)^2 = 39 unbounded.
  EXPECT_LE(sys.max_inertia_scale(), 6.25 * (1.0 + 1e-12));
  EXPECT_GT(sys.max_inertia_scale(), 1.0);
  sys.settings().max_time_step = 10.0 * natural;  // a looser bound leaves the target alone
  sys.update_time_step();
  EXPECT_DOUBLE_EQ(sys.time_step(), 5.0 * natural);
}

// Switching density scaling off (a run resumed with Numerics/density scaling step = 0) gives
// every particle its real mass back and the step its natural value, as if never scaled.
TEST(System, DensityScalingSwitchedOffRestoresTheRealMasses) {
  System sys = settled_box();
  const double natural = sys.settings().time_step_safety * sys.pfc_critical_time_step();
  sys.settings().density_scaling_step = 5.0 * natural;
  sys.update_time_step();
  ASSERT_GT(sys.max_inertia_scale(), 1.0);
  sys.settings().density_scaling_step = 0.0;
  sys.update_time_step();
  EXPECT_EQ(sys.max_inertia_scale(), 1.0);
  // 1/(1 m) is the one rounding of the unscaled inverse: exact equality holds.
  const auto& p = sys.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.inv_inertial_mass[i], 1.0 / p.mass[i]);
    EXPECT_EQ(p.inv_inertial_inertia[i], 1.0 / p.inertia[i]);
  }
  EXPECT_DOUBLE_EQ(sys.time_step(), natural);
}

TEST(System, SimpleCubicHertzPackingFollowsTheClosedFormStressStrainCurve) {
  // Columns of N equal Hertz spheres between two frictionless platens, columns apart (simple
  // cubic in plan, no lateral contacts). Each of the N + 1 contacts of a column carries the same
  // force F = c d^(3/2), c = 2G sqrt(2R~)/(3(1-nu)), with R~ = R for ball-ball (equal radii) and
  // ball-wall alike. Strain eps = (N + 1) d / (2 R N), stress per column sigma = F / (2R)^2.
  const double R = 1e-3, G = 28e9, nu = 0.25;
  const int N = 5, columns = 2;
  Material g;
  g.shear_modulus = G;
  g.poisson_ratio = nu;
  g.friction = 0.0;
  KernelSettings s;
  s.local_damping = 0.7;
  System sys({g}, HertzMindlin{}, s);
  const double pitch = 2.2 * R;  // no lateral contacts
  for (int i = 0; i < columns; ++i)
    for (int j = 0; j < columns; ++j)
      for (int k = 0; k < N; ++k) sys.add_particle(Vec3(i * pitch, j * pitch, R + 2 * R * k), R, 0);
  PlaneWall bottom, top;
  const double H0 = 2 * R * N;
  top.point = Vec3(0, 0, H0);
  top.normal = -Vec3::UnitZ();
  sys.walls().planes = {bottom, top};
  const double c = 2.0 * G * std::sqrt(2.0 * R) / (3.0 * (1.0 - nu));
  for (const double eps : {2e-4, 5e-4, 1e-3}) {
    sys.walls().planes[1].point.z() = H0 * (1.0 - eps);  // displacement control
    relax(sys, 1e-9, 200000);
    const double d = eps * 2 * R * N / (N + 1);
    const double sigma = c * std::pow(d, 1.5) / (4 * R * R);
    const double measured = sys.walls().planes[1].force.z() / (columns * columns * 4 * R * R);
    // 1 %: the bound; the relaxation leaves an unbalanced-force ratio below 1e-9.
    EXPECT_NEAR(measured / sigma, 1.0, 0.01) << "eps = " << eps;
  }
}

TEST(System, DrivenParticleMovesWithItsVelocityWhateverTheForce) {
  // ParticleFlags::driven (the membrane's clamped end loops): x += v dt with the velocity set on
  // it, forces and damping ignored, spin held at zero; a free particle beside it accelerates.
  Material m;
  KernelSettings s;
  s.fixed_time_step = 1e-6;
  System sys({m}, LinearSpring{}, s);
  const double r = 1e-3;
  const std::size_t a = sys.add_particle(Vec3(0, 0, 0), r, 0);
  const std::size_t b = sys.add_particle(Vec3(1.9 * r, 0, 0), r, 0);  // overlapping: a force on both
  auto& p = sys.particles();
  p.flags[a] |= ParticleFlags::driven;
  p.velocity[a] = Vec3(0.0, 0.0, 0.25);
  p.angular_velocity[a] = Vec3(1.0, 0.0, 0.0);
  sys.update_time_step();
  sys.update_neighbours();
  sys.compute_forces();
  ASSERT_GT(p.force[a].norm(), 0.0);
  sys.integrate();
  EXPECT_EQ(p.velocity[a], Vec3(0.0, 0.0, 0.25));
  EXPECT_NEAR(p.position[a].z(), 0.25 * 1e-6, 1e-21);
  EXPECT_EQ(p.position[a].x(), 0.0);
  EXPECT_EQ(p.angular_velocity[a].norm(), 0.0);
  EXPECT_GT(p.velocity[b].x(), 0.0);
}

// A particle's share of the skin grows with its speed (KernelSettings::moving_skin_steps): the
// lists stay exact, so the run is the same bit for bit as with one skin for all, with fewer
// rebuilds when a few particles fly fast (fragments thrown from a split grain).
TEST(System, MovingSkinKeepsTheListsExactWithFewerRebuilds) {
  auto run = [](double moving_skin_steps) {
    Material g;
    g.friction = 0.5;
    KernelSettings s;
    s.local_damping = 0.0;   // grains in flight keep their speed
    s.skin_fraction = 0.02;  // skin 20 um: a grain crosses half of it in five steps (below)
    s.moving_skin_steps = moving_skin_steps;
    System sys({g, g}, LinearSpring{}, s);
    // A gas of 64 grains of 1 mm, 1 mm apart, in a box, thrown in random directions at the
    // speed that crosses 0.2 of the uniform half-skin per step, v = 0.2 (skin/2)/dt: about
    // 500 steps of flight between collisions.
    fixtures::add_jittered_lattice(sys, 4, 3e-3, 1e-3, 0.1e-3, 0.02, 3);
    fixtures::add_box_walls(sys, 4 * 3e-3, 0.0, 1);
    sys.update_time_step();
    const double v = 0.2 * 0.5 * s.skin_fraction * sys.particles().min_radius() / sys.time_step();
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n01;
    for (auto& vel : sys.particles().velocity) {
      const Vec3 dir(n01(rng), n01(rng), n01(rng));
      vel = v * dir.normalized();
    }
    std::size_t contact_steps = 0;
    for (int k = 0; k < 5000; ++k) {
      sys.step();
      contact_steps += sys.contact_count();
    }
    return std::make_pair(sys, contact_steps);
  };
  const auto [uniform, uniform_contacts] = run(0.0);
  const auto [moving, moving_contacts] = run(20.0);
  ASSERT_EQ(uniform.particles().size(), moving.particles().size());
  for (std::size_t i = 0; i < uniform.particles().size(); ++i) {
    EXPECT_EQ(uniform.particles().position[i], moving.particles().position[i]) << i;
    EXPECT_EQ(uniform.particles().velocity[i], moving.particles().velocity[i]) << i;
  }
  EXPECT_GT(uniform_contacts, 0u);  // the grains did collide
  EXPECT_EQ(uniform_contacts, moving_contacts);
  // One skin: a rebuild about every 5 steps. Moving skin: each margin covers 20 steps of its
  // grain's speed at the rebuild, so about 4 times fewer (collisions change speeds sooner).
  std::cout << "[ measured ] rebuilds in 5000 steps: one skin " << uniform.neighbour_rebuilds() << ", moving skin "
            << moving.neighbour_rebuilds() << ", contact-steps " << uniform_contacts << "\n";
  EXPECT_LT(2 * moving.neighbour_rebuilds(), uniform.neighbour_rebuilds());
}
