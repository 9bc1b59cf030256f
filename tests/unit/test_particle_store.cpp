#include <gtest/gtest.h>

#include "dem/particle_store.h"
#include "dem/system.h"
#include "tests/unit/box_fixtures.h"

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

TEST(ParticleStore, ReorderMovesEveryArrayAndKeepsIds) {
  ParticleStore p;
  p.enable_cumulative_rotation();
  p.enable_breakage_arrays();
  for (int k = 0; k < 4; ++k) {
    p.add(Vec3(k, 0, 0), 0.1 * (k + 1), 1000.0, k);
    p.velocity[k] = Vec3(0, k, 0);
    p.angular_velocity[k] = Vec3(0, 0, k);
    p.force[k] = Vec3(k, k, 0);
    p.torque[k] = Vec3(0, k, k);
    p.flags[k] = static_cast<std::uint32_t>(k);
    p.cumulative_rotation[k] = Vec3(k, k, k);
    p.strength[k] = 10.0 * k;
    p.generation[k] = static_cast<std::uint16_t>(k);
    p.octahedral_stress[k] = 100.0 * k;
  }
  p.set_inertia_scale(2, 3.0);
  const ParticleStore before = p;
  const std::vector<std::size_t> order = {2, 0, 3, 1};
  p.reorder(order);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t o = order[k];
    EXPECT_EQ(p.position[k], before.position[o]);
    EXPECT_EQ(p.velocity[k], before.velocity[o]);
    EXPECT_EQ(p.angular_velocity[k], before.angular_velocity[o]);
    EXPECT_EQ(p.force[k], before.force[o]);
    EXPECT_EQ(p.torque[k], before.torque[o]);
    EXPECT_EQ(p.radius[k], before.radius[o]);
    EXPECT_EQ(p.mass[k], before.mass[o]);
    EXPECT_EQ(p.inertia[k], before.inertia[o]);
    EXPECT_EQ(p.inv_inertial_mass[k], before.inv_inertial_mass[o]);
    EXPECT_EQ(p.inv_inertial_inertia[k], before.inv_inertial_inertia[o]);
    EXPECT_EQ(p.material[k], before.material[o]);
    EXPECT_EQ(p.global_id[k], before.global_id[o]);
    EXPECT_EQ(p.flags[k], before.flags[o]);
    EXPECT_EQ(p.cumulative_rotation[k], before.cumulative_rotation[o]);
    EXPECT_EQ(p.strength[k], before.strength[o]);
    EXPECT_EQ(p.generation[k], before.generation[o]);
    EXPECT_EQ(p.origin[k], before.origin[o]);
    EXPECT_EQ(p.octahedral_stress[k], before.octahedral_stress[o]);
    EXPECT_EQ(p.index_of(p.global_id[k]), k);
  }
  EXPECT_THROW(p.reorder({0, 1, 2}), std::invalid_argument);     // wrong length
  EXPECT_THROW(p.reorder({0, 1, 1, 3}), std::invalid_argument);  // not a permutation
  EXPECT_THROW(p.reorder({0, 1, 2, 4}), std::invalid_argument);  // index out of range
}

TEST(System, RemovingAParticleKeepsOtherHistories) {
  System sys = fixtures::undamped_system(1e-7);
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

// A shear history is stored as the force on the pair's second particle j. When a removal moves
// a particle to a lower index, j and i swap; the history must keep its physical direction.
TEST(System, HistoryKeepsItsDirectionWhenAPairsLocalOrderFlips) {
  System sys = fixtures::undamped_system(1e-7);
  const double r = 1e-3;
  sys.add_particle(Vec3(0, 0, 5 * r), r, 0);          // id 0, alone, index 0
  sys.add_particle(Vec3(0, 0, 0), r, 0);              // id 1, index 1
  sys.add_particle(Vec3(2 * r - 1e-5, 0, 0), r, 0);   // id 2, index 2, touches 1
  sys.particles().velocity[2] = Vec3(0, 0.01, 0);     // shearing contact 1-2
  for (int k = 0; k < 10; ++k) sys.step();
  System reference = sys;
  const Vec3 before = sys.shear_history(1, 2);
  ASSERT_GT(before.norm(), 0.0);
  sys.remove_particle(0);  // id 2 moves to index 0: the pair is now (i = id 2, j = id 1)
  ASSERT_EQ(sys.particles().index_of(2), 0u);
  sys.update_neighbours();
  EXPECT_EQ(sys.shear_history(1, 2), before);
  ASSERT_EQ(sys.pair_list().size(), 1u);
  EXPECT_EQ(sys.pair_global_ids(0).second, 1u);
  for (int k = 0; k < 20; ++k) {
    sys.step();
    reference.step();
  }
  // Both continue with one contact each way round: negations are exact, so only the last bits
  // may differ; a history with the wrong sign would turn the shear force around at once.
  const Vec3 h = sys.shear_history(1, 2), h_ref = reference.shear_history(1, 2);
  EXPECT_LE((h - h_ref).norm(), 1e-12 * h_ref.norm());
  const Vec3& v = sys.particles().velocity[sys.particles().index_of(2)];
  const Vec3& v_ref = reference.particles().velocity[reference.particles().index_of(2)];
  EXPECT_LE((v - v_ref).norm(), 1e-12 * v_ref.norm());
}
