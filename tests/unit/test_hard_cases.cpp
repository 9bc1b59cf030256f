// Hard numerical cases (issue "Robustness", docs/robustness.md "Hard cases"), fast versions:
// a size ratio of 2000 in one packing, many grains breaking in one round, a split with the
// largest overlap next to a wall, bonds failing in a cascade. Each asserts that the run stays
// stable (no guard fires) and conserves what it must (mass, momentum, the energy balance).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "dem/bonds.h"
#include "dem/breakage.h"
#include "dem/guards.h"
#include "dem/neighbour_search.h"
#include "dem/system.h"
#include "tests/unit/box_fixtures.h"

using namespace demfe::dem;

namespace {

KernelSettings settings(double damping) {
  KernelSettings s;
  s.local_damping = damping;
  s.track_energy = true;
  return s;
}

void add_box(System& sys, double L, double top_speed) { fixtures::add_box_walls(sys, L, top_speed, 0); }

// n^3 grains of radius ~1 mm (linear springs of 1e7 N/m) on a jittered lattice with small
// gaps, in a box whose top moves down.
System grain_box(int n, double damping, double top_speed) {
  Material g;
  g.friction = 0.5;
  System sys({g}, LinearSpring{}, settings(damping));
  const double sp = 2.08e-3;
  fixtures::add_jittered_lattice(sys, n, sp, 1e-3, 0.02e-3, 0.02, 7);
  add_box(sys, n * sp, top_speed);
  sys.update_time_step();
  return sys;
}

// Steps with the time step renewed at its interval; the first guard that fires, or "".
// `kinetic_max` records the largest kinetic energy seen [J].
std::string run_guarded(System& sys, int steps, double* kinetic_max = nullptr) {
  for (int k = 0; k < steps; ++k) {
    sys.update_time_step_if_due();
    sys.step();
    if (kinetic_max) *kinetic_max = std::max(*kinetic_max, sys.energy().kinetic);
    if (k % 10 == 0)
      if (const auto r = check_guards(sys, GuardLimits{})) return r->message(sys.step_count());
  }
  return "";
}

// Elastic energy the fragments' mutual overlaps hold once fully released: sum over sibling
// pairs of k U^2 / 2 with the series stiffness k = k_n / 2 of two equal linear springs [J].
double sibling_overlap_energy(const System& sys, double k_n) {
  const ParticleStore& p = sys.particles();
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if (p.generation[i] > 0 && p.origin[i] == p.origin[j] && p.generation[i] == p.generation[j]) {
        const double u = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
        if (u > 0.0) e += 0.25 * k_n * u * u;
      }
  return e;
}

double total_mass(const ParticleStore& p) {
  double m = 0.0;
  for (const double x : p.mass) m += x;
  return m;
}

Vec3 momentum(const ParticleStore& p) {
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) m += p.mass[i] * p.velocity[i];
  return m;
}

}  // namespace

TEST(HardCase, SizeRatioTwoThousandInOnePacking) {
  // Eight grains of 1 mm radius in a box, and 300 grains of 0.5 um (ratio 2000) in a cloud in
  // their central pore, colliding with each other at up to 5 m/s. Linear springs, no damping,
  // step 0.2 of the critical one (a collision then takes ~15 steps): the energy balance must
  // close, and the hierarchical grid must find exactly the pairs of a brute-force search.
  Material g;
  g.friction = 0.3;
  g.normal_stiffness = 1e6;
  g.shear_stiffness = 1e6;
  KernelSettings ks = settings(0.0);
  ks.time_step_safety = 0.2;
  System sys({g}, LinearSpring{}, ks);
  const double R = 1e-3, r = 0.5e-6;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) sys.add_particle(Vec3((2 * i + 1) * R, (2 * j + 1) * R, (2 * k + 1) * R), R, 0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 pore(2 * R, 2 * R, 2 * R);  // the centre of the eight: a pore of ~0.7 mm
  for (int a = 0; a < 7 && sys.particles().size() < 308; ++a)
    for (int b = 0; b < 7 && sys.particles().size() < 308; ++b)
      for (int c = 0; c < 7 && sys.particles().size() < 308; ++c) {
        const std::size_t i = sys.add_particle(pore + 2.1 * r * Vec3(a - 3, b - 3, c - 3), r, 0);
        sys.particles().velocity[i] = 5.0 * Vec3(u(rng), u(rng), u(rng));
      }
  add_box(sys, 4 * R, 0.0);
  sys.update_time_step();
  ASSERT_EQ(run_guarded(sys, 1), "");
  const double e0 = sys.energy().balance(), k0 = sys.energy().kinetic;
  std::size_t contact_steps = 0;  // sum over steps of the touching pairs: collisions x duration
  for (int k = 0; k < 20000; ++k) {
    ASSERT_EQ(run_guarded(sys, 1), "");
    contact_steps += sys.contact_count();
  }
  const EnergyTally& e = sys.energy();
  std::printf("[ measured ] size ratio %.0f: dt %.3g s, %zu contact-steps, kinetic %.4g -> %.4g J, balance drift %.3g J\n",
              sys.particles().max_radius() / sys.particles().min_radius(), sys.time_step(), contact_steps, k0,
              e.kinetic, e.balance() - e0);
  // About 15 steps per collision: more than 3000 contact-steps are a few hundred collisions.
  EXPECT_GT(contact_steps, 3000u) << "the small grains must collide for the case to mean anything";
  // The leapfrog's energy error is O((omega dt)^2) per collision: with ~15 steps per collision
  // and a few collisions per grain it stays within 2 % of the kinetic energy.
  EXPECT_LT(std::abs(e.balance() - e0), 0.02 * k0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> grid, brute;
  HierarchicalGrid hg;
  hg.find_pairs(sys.particles(), 0.1 * r, grid);
  brute_force_pairs(sys.particles(), 0.1 * r, brute);
  EXPECT_EQ(grid, brute);
}

TEST(HardCase, ManyGrainsBreakInOneRound) {
  // A compressed box of 125 grains whose strengths are all far below their stress: the whole
  // loaded sample breaks in one round, 2 fragments each overlapping inside their parent, their
  // overlap released over 2000 steps (as in the shipped crushing scenes). Mass and momentum are
  // exact; afterwards the energy balance may grow by at most the elastic energy the overlaps
  // hold, and the sample settles again.
  System sys = grain_box(5, 0.7, 0.3);
  ASSERT_EQ(run_guarded(sys, 4000), "");
  sys.walls().planes[1].velocity.setZero();
  ASSERT_EQ(run_guarded(sys, 2000), "");
  BreakageSettings bs;
  bs.strength.distribution.kind = StrengthDistributionKind::single;
  bs.strength.q0 = 1.0;  // [Pa]: every loaded grain is over strength
  bs.release_steps = 2000;
  BreakageModel model(bs, 1);
  model.assign_strengths(sys);
  const double m0 = total_mass(sys.particles());
  const Vec3 p0 = momentum(sys.particles());
  const std::size_t broken = model.check(sys, sys.time());
  EXPECT_GE(broken, 100u);
  // Round-off only: sums of ~250 terms.
  EXPECT_NEAR(total_mass(sys.particles()), m0, 1e-12 * m0);
  EXPECT_LT((momentum(sys.particles()) - p0).norm(), 1e-12 * m0);
  const double stored = sibling_overlap_energy(sys, 1e7);
  sys.compute_forces();
  const double balance_after = sys.energy().balance();
  double kinetic_max = 0.0;
  const std::string guard = run_guarded(sys, 20000, &kinetic_max);
  EXPECT_EQ(guard, "");
  const EnergyTally& e = sys.energy();
  std::printf("[ measured ] %zu grains broke in one round: overlap energy %.4g J, balance change %.4g J, largest "
              "kinetic %.3g J, kinetic at the end %.3g J\n",
              broken, stored, e.balance() - balance_after, kinetic_max, e.kinetic);
  EXPECT_LT(e.balance() - balance_after, 1.02 * stored);
  EXPECT_LT(kinetic_max, stored);
  EXPECT_LT(e.kinetic, 0.01 * stored) << "the sample must settle again";
}

TEST(HardCase, SplitWithLargestOverlapNextToAWall) {
  // One grain pressed between two platens splits into four fragments touching the platens, the
  // largest overlap a split makes (each fragment touches the parent's surface from inside),
  // released over 2000 steps: nothing may escape, the energy balance may grow by at most the
  // overlap energy, and the fragments come to rest inside the box.
  Material g;
  g.friction = 0.5;
  System sys({g}, LinearSpring{}, settings(0.7));
  sys.add_particle(Vec3(2e-3, 2e-3, 0.999e-3), 1e-3, 0);
  add_box(sys, 4e-3, 0.0);
  sys.walls().planes[1].point.z() = 1.998e-3;
  sys.update_time_step();
  ASSERT_EQ(run_guarded(sys, 100), "");
  sys.particles().enable_breakage_arrays();
  Mat3 directions;
  directions.col(0) = Vec3::UnitX();  // major
  directions.col(1) = Vec3::UnitY();
  directions.col(2) = Vec3::UnitZ();  // minor: along the platen normal
  const double m0 = total_mass(sys.particles());
  split_particle(sys, 0, directions, 4, 2000);
  EXPECT_NEAR(total_mass(sys.particles()), m0, 1e-15);
  const double stored = sibling_overlap_energy(sys, 1e7);
  sys.compute_forces();
  const double balance_after = sys.energy().balance();
  double kinetic_max = 0.0;
  EXPECT_EQ(run_guarded(sys, 30000, &kinetic_max), "");
  const EnergyTally& e = sys.energy();
  double z_min = 1.0, z_max = 0.0;
  for (std::size_t i = 0; i < sys.particles().size(); ++i) {
    z_min = std::min(z_min, sys.particles().position[i].z() - sys.particles().radius[i]);
    z_max = std::max(z_max, sys.particles().position[i].z() + sys.particles().radius[i]);
  }
  std::printf("[ measured ] split next to a wall: overlap energy %.4g J, balance change %.4g J, largest kinetic %.3g J, "
              "kinetic end %.3g J, fragments between z = %.4g and %.4g m\n",
              stored, e.balance() - balance_after, kinetic_max, e.kinetic, z_min, z_max);
  EXPECT_LT(e.balance() - balance_after, 1.02 * stored);
  EXPECT_LT(kinetic_max, stored);
  EXPECT_LT(e.kinetic, 0.01 * stored);
  EXPECT_EQ(sys.particles().size(), 4u);
  // Nothing escaped: every centre is between the platens and inside the box. The fragments jam
  // between the platens held by friction, pressed into them by 0.17 mm (27 % of their radius,
  // measured), below the deep-overlap limit of 50 %.
  for (const Vec3& x : sys.particles().position) {
    EXPECT_GT(x.z(), 0.0);
    EXPECT_LT(x.z(), 1.998e-3);
    EXPECT_TRUE(x.x() > 0.0 && x.x() < 4e-3 && x.y() > 0.0 && x.y() < 4e-3) << x.transpose();
  }
}

TEST(HardCase, BondsFailInACascade) {
  // A cemented box (parallel bonds at every contact, Weibull m = 1 strengths) compressed by its
  // top platen: bonds fail progressively, each failure loading its neighbours. The energy
  // balance including the energy released with failed bonds must close, and no guard may fire.
  System sys = grain_box(5, 0.7, 0.3);
  ASSERT_EQ(run_guarded(sys, 3000), "");
  sys.walls().planes[1].velocity.setZero();
  ASSERT_EQ(run_guarded(sys, 2000), "");
  Rng rng(2);
  sys.bonds().install_within_gap(sys.particles(), 0.05e-3, fixtures::weibull_parallel_bonds(5e6), rng);
  const std::size_t installed = sys.bonds().size();
  ASSERT_GT(installed, 150u);
  sys.update_time_step();
  sys.walls().planes[1].velocity = Vec3(0, 0, -0.2);
  const double balance0 = sys.energy().balance();
  std::size_t largest_burst = 0;
  for (int k = 0; k < 30; ++k) {
    const std::size_t before = sys.bonds().failed_count();
    ASSERT_EQ(run_guarded(sys, 1000), "");
    largest_burst = std::max(largest_burst, sys.bonds().failed_count() - before);
  }
  const EnergyTally& e = sys.energy();
  std::printf("[ measured ] bond cascade: %zu of %zu bonds failed, largest burst %zu in 1000 steps, wall work %.4g J, "
              "released %.4g J, balance change %.4g J\n",
              sys.bonds().failed_count(), installed, largest_burst, e.wall_work, e.bond_released,
              e.balance() - balance0);
  EXPECT_EQ(sys.bonds().size() + sys.bonds().failed_count(), installed);
  EXPECT_GT(sys.bonds().failed_count(), installed / 4);
  EXPECT_LT(std::abs(e.balance() - balance0), 0.02 * e.wall_work);
}
