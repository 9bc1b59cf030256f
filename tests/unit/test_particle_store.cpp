#include <gtest/gtest.h>

#include "dem/particle_store.h"
#include "dem/system.h"

using namespace demfe::dem;

TEST(ParticleStore, RemoveKeepsGlobalIdsAndMass) {
  ParticleStore p;
  for (int k = 0; k < 5; ++k) p.add(Vec3(k, 0, 0), 0.1 * (k + 1), 1000.0, 0);
  const GlobalId moved = p.global_id[4];
  p.remove(1);
  EXPECT_EQ(p.size(), 4u);
  EXPECT_EQ(p.index_of(1), ParticleStore::npos);
  EXPECT_EQ(p.index_of(moved), 1u);
  EXPECT_DOUBLE_EQ(p.radius[1], 0.5);
  EXPECT_DOUBLE_EQ(p.mass[1], 1000.0 * 4.0 / 3.0 * M_PI * 0.125);
  // New particles get fresh ids, never a reused one.
  p.add(Vec3::Zero(), 0.1, 1000.0, 0);
  EXPECT_EQ(p.global_id.back(), 5u);
}

TEST(ParticleStore, OptionalArraysOnlyWhenEnabled) {
  ParticleStore p;
  p.add(Vec3::Zero(), 1.0, 1.0, 0);
  EXPECT_TRUE(p.cumulative_rotation.empty());
  p.enable_cumulative_rotation();
  EXPECT_EQ(p.cumulative_rotation.size(), 1u);
  p.add(Vec3::Ones(), 1.0, 1.0, 0);
  EXPECT_EQ(p.cumulative_rotation.size(), 2u);
}

TEST(ParticleStore, RejectsBadInput) {
  ParticleStore p;
  EXPECT_THROW(p.add(Vec3::Zero(), -1.0, 1.0, 0), std::invalid_argument);
  EXPECT_THROW(p.add(Vec3::Zero(), 1.0, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(p.remove(0), std::out_of_range);
}

TEST(System, RemovingAParticleKeepsOtherHistories) {
  Material m;
  KernelSettings s;
  s.local_damping = 0.0;
  s.fixed_time_step = 1e-7;
  System sys({m}, LinearSpring{}, s);
  const double r = 1e-3;
  sys.add_particle(Vec3(0, 0, 0), r, 0);
  sys.add_particle(Vec3(2 * r - 1e-5, 0, 0), r, 0);   // touches 0
  sys.add_particle(Vec3(-2 * r + 1e-5, 0, 0), r, 0);  // touches 0
  sys.add_particle(Vec3(0, 0, 5 * r), r, 0);           // alone
  sys.particles().velocity[1] = Vec3(0, 0.01, 0);      // shearing contact 0-1
  for (int k = 0; k < 10; ++k) sys.step();
  const Vec3 before = sys.shear_history(0, 1);
  ASSERT_GT(before.norm(), 0.0);
  sys.remove_particle(sys.particles().index_of(3));
  sys.add_particle(Vec3(0, 0, -5 * r), r, 0);
  sys.update_neighbours();
  EXPECT_EQ(sys.shear_history(0, 1), before);
}
