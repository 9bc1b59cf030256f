// Stability guards (dem/guards.h): each one is triggered on purpose and names what, where and
// the knob; a healthy packing passes them all.
#include <gtest/gtest.h>

#include <limits>

#include "dem/guards.h"
#include "dem/system.h"

using namespace demfe::dem;

namespace {

// Two grains of 1 mm radius side by side on a bottom plate inside a cylinder of 5 mm.
System pair_in_cylinder(double gap) {
  Material g;
  System sys({g}, LinearSpring{}, KernelSettings{});
  sys.add_particle(Vec3(-1e-3 - 0.5 * gap, 0, 1e-3), 1e-3, 0);
  sys.add_particle(Vec3(1e-3 + 0.5 * gap, 0, 1e-3), 1e-3, 0);
  make_cylinder_container(sys.walls(), 0.0, 0.01, 5e-3, 0);
  sys.walls().planes[0].name = "bottom_platen";
  sys.set_time_step(1e-7);
  sys.update_neighbours();
  return sys;
}

GuardReport expect_guard(const System& sys, const std::string& what) {
  const auto r = check_guards(sys, GuardLimits{});
  EXPECT_TRUE(r.has_value()) << "guard '" << what << "' did not fire";
  if (!r) return {};
  EXPECT_EQ(r->what, what);
  const std::string m = r->message(123);
  EXPECT_NE(m.find("at step 123"), std::string::npos) << m;
  EXPECT_NE(m.find("particle "), std::string::npos) << m;
  EXPECT_NE(m.find("Numerics/") == std::string::npos && m.find("Container/") == std::string::npos &&
                    m.find("Oedometer/") == std::string::npos,
            true)
      << "no knob named: " << m;
  return *r;
}

}  // namespace

TEST(Guards, HealthyPackingPasses) {
  const System sys = pair_in_cylinder(1e-6);
  EXPECT_FALSE(check_guards(sys, GuardLimits{}).has_value());
}

TEST(Guards, NonFiniteVelocityIsCaught) {
  System sys = pair_in_cylinder(1e-6);
  sys.particles().velocity[1].x() = std::numeric_limits<double>::quiet_NaN();
  const auto r = expect_guard(sys, "non-finite");
  EXPECT_EQ(r.particle, sys.particles().global_id[1]);
}

TEST(Guards, RunawayMotionIsCaughtAtItsLimit) {
  System sys = pair_in_cylinder(1e-6);
  // |v| dt / r = 0.11 > 0.1 with dt = 1e-7 s, r = 1 mm: v = 1100 m/s.
  sys.particles().velocity[0] = Vec3(0, 0, 1100.0);
  expect_guard(sys, "runaway motion");
  sys.particles().velocity[0] = Vec3(0, 0, 900.0);  // 0.09 of the radius: allowed
  EXPECT_FALSE(check_guards(sys, GuardLimits{}).has_value());
}

TEST(Guards, DeepOverlapOfTwoGrainsIsCaught) {
  // Overlap 0.6 mm = 0.6 of the radius > 0.5.
  const System sys = pair_in_cylinder(-0.6e-3);
  const auto r = expect_guard(sys, "deep overlap");
  EXPECT_NE(r.detail.find("overlaps particle"), std::string::npos) << r.detail;
  // 0.4 of the radius is allowed.
  EXPECT_FALSE(check_guards(pair_in_cylinder(-0.4e-3), GuardLimits{}).has_value());
}

TEST(Guards, PiecesOfOneGrainAndReleasedOverlapsAreExempt) {
  System sys = pair_in_cylinder(-0.6e-3);
  auto& p = sys.particles();
  p.enable_breakage_arrays();
  p.origin[1] = p.origin[0];
  p.generation[0] = 2;  // a fragment of a fragment next to a fragment of its grandparent
  p.generation[1] = 1;
  EXPECT_FALSE(check_guards(sys, GuardLimits{}).has_value());
  p.origin[1] = p.global_id[1];  // unrelated grains: the overlap counts
  expect_guard(sys, "deep overlap");
  // An overlap being released (here over 100 steps) is exempt while it is released.
  sys.release_overlap(p.global_id[0], p.global_id[1], 0.6e-3, 100);
  sys.update_neighbours();
  EXPECT_FALSE(check_guards(sys, GuardLimits{}).has_value());
}

TEST(Guards, GrainLoadedBeyondItsStrengthIsExempt) {
  // The same 0.6 overlap with the contact force computed: the grains' q is F-determined and
  // positive. Over its strength the smaller grain breaks at the next check: exempt; below it
  // (or unbreakable, strength infinite) the overlap counts.
  System sys = pair_in_cylinder(-0.6e-3);
  sys.compute_forces();
  auto& p = sys.particles();
  p.enable_breakage_arrays();
  ASSERT_GT(sys.pair_force(0).norm(), 0.0);
  p.strength[0] = p.strength[1] = 1.0;  // Pa: far below q
  EXPECT_FALSE(check_guards(sys, GuardLimits{}).has_value());
  p.strength[0] = p.strength[1] = 1e30;
  const auto r = expect_guard(sys, "deep overlap");
  EXPECT_NE(r.detail.find("contact force"), std::string::npos) << r.detail;
  p.strength[0] = p.strength[1] = std::numeric_limits<double>::infinity();
  expect_guard(sys, "deep overlap");
  // The breakage model's factor on every strength (creep's (t_0/t)^(1/n)) applies: the same
  // drawn strengths scaled far below q exempt the grain, scaled far above it they do not.
  GuardLimits degraded;
  degraded.strength_factor = 1e-40;
  p.strength[0] = p.strength[1] = 1e30;
  EXPECT_FALSE(check_guards(sys, degraded).has_value());
  GuardLimits raised;
  raised.strength_factor = 1e40;
  p.strength[0] = p.strength[1] = 1.0;
  EXPECT_TRUE(check_guards(sys, raised).has_value());
}

TEST(Guards, GrainHeldInBalanceIsExempt) {
  // A grain of 0.2 mm radius squeezed between two of 1 mm, 0.6 of its radius into each: the
  // two contact forces cancel (same law, same overlap), net force zero against 2 x the contact
  // force's half: exempt. With one neighbour moved off, the same overlap on the other side is
  // out of balance (net force = the contact force): the guard fires.
  Material g;
  System sys({g}, LinearSpring{}, KernelSettings{});
  const double r = 0.2e-3, R = 1e-3, overlap = 0.6 * r;
  sys.add_particle(Vec3(-(R + r - overlap), 0, 2e-3), R, 0);
  sys.add_particle(Vec3(0, 0, 2e-3), r, 0);
  sys.add_particle(Vec3(R + r - overlap, 0, 2e-3), R, 0);
  make_cylinder_container(sys.walls(), 0.0, 0.01, 5e-3, 0);
  sys.set_time_step(1e-7);
  sys.update_neighbours();
  sys.compute_forces();
  ASSERT_GT(sys.pair_force(0).norm(), 0.0);
  EXPECT_FALSE(check_guards(sys, GuardLimits{}).has_value());
  sys.particles().position[2].x() = 3e-3;  // no longer touching
  sys.update_neighbours();
  sys.compute_forces();
  const auto r_report = expect_guard(sys, "deep overlap");
  EXPECT_NE(r_report.detail.find("net force on it"), std::string::npos) << r_report.detail;
}

TEST(Guards, GrainPushedIntoAWallIsCaught) {
  System sys = pair_in_cylinder(1e-6);
  sys.particles().position[0].z() = 0.3e-3;  // 0.7 of its radius inside the bottom platen
  const auto r = expect_guard(sys, "deep overlap");
  EXPECT_NE(r.detail.find("bottom_platen"), std::string::npos) << r.detail;
}

TEST(Guards, EscapedParticlesAreCaught) {
  System sys = pair_in_cylinder(1e-6);
  sys.particles().position[1].z() = -1.5e-3;  // centre below the bottom platen by more than r
  auto r = expect_guard(sys, "escaped");
  EXPECT_NE(r.detail.find("beyond wall 'bottom_platen'"), std::string::npos) << r.detail;
  System out = pair_in_cylinder(1e-6);
  out.particles().position[0] = Vec3(6.5e-3, 0, 2e-3);  // outside the 5 mm cylinder
  r = expect_guard(out, "escaped");
  EXPECT_NE(r.detail.find("outside cylinder"), std::string::npos) << r.detail;
}

TEST(Guards, NonFinitePositionOrSpinIsCaught) {
  System sys = pair_in_cylinder(1e-6);
  sys.particles().angular_velocity[0].z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(expect_guard(sys, "non-finite").particle, sys.particles().global_id[0]);
  System other = pair_in_cylinder(1e-6);
  other.particles().position[1].y() = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(expect_guard(other, "non-finite").particle, other.particles().global_id[1]);
}

TEST(Guards, ParticleFaultsAreReportedBeforeWallFaultsOfEarlierParticles) {
  // The particle and wall guards share one screening sweep (dem/guards.cpp); the report must
  // still follow the guards' order, non-finite values and runaway motion over all particles
  // first, whatever particle the sweep meets first.
  System sys = pair_in_cylinder(1e-6);
  sys.particles().position[0].z() = -1.5e-3;  // escaped below the bottom platen
  sys.particles().velocity[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(expect_guard(sys, "non-finite").particle, sys.particles().global_id[1]);
}
