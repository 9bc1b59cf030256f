// Grain crushing: particle stress against closed forms, strength sampling against the
// distributions it draws from, splitting against exact conservation laws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dem/breakage.h"
#include "dem/particle_stress.h"
#include "dem/strength.h"
#include "dem/system.h"

using namespace demfe::dem;

namespace {

void add_plane(System& sys, const Vec3& point, const Vec3& normal) {
  PlaneWall w;
  w.point = point;
  w.normal = normal;
  w.material = 1;
  sys.walls().planes.push_back(w);
}

System two_materials(ContactLaw law) {
  Material g;
  Material w = g;
  w.name = "wall";
  KernelSettings s;
  s.local_damping = 0.0;
  return System({g, w}, law, s);
}

// A sphere of radius r squeezed between platens z = 0 and z = 2r - 2 delta.
System sphere_between_platens(double r, double delta) {
  System sys = two_materials(LinearSpring{});
  sys.add_particle(Vec3(0, 0, r - delta), r, 0);
  add_plane(sys, Vec3::Zero(), Vec3::UnitZ());
  add_plane(sys, Vec3(0, 0, 2 * r - 2 * delta), -Vec3::UnitZ());
  sys.set_time_step(1e-9);
  sys.compute_forces();
  return sys;
}

}  // namespace

TEST(ParticleStress, DiametralLoadingGivesNinetyPercentOfFOverDSquared) {
  const double r = 1e-3, delta = 1e-9;
  System sys = sphere_between_platens(r, delta);
  const double F = sys.walls().planes[1].force.norm();
  ASSERT_GT(F, 0.0);
  std::vector<Mat3> s;
  particle_stresses(sys, s);
  const PrincipalStresses ps = principal_stresses(s[0]);
  const double q = octahedral_shear_stress(ps.values);
  const double d = 2 * r;
  // Closed form with the contact arms r - delta: s1 = 2 (r - delta) F / V, s2 = s3 = 0,
  // q = sqrt(2)/3 s1. Only rounding separates the two (1e-12).
  const double s1 = 2.0 * (r - delta) * F / (4.0 / 3.0 * M_PI * r * r * r);
  EXPECT_NEAR(ps.values(0), s1, 1e-12 * s1);
  EXPECT_NEAR(std::abs(ps.values(1)), 0.0, 1e-12 * s1);
  EXPECT_NEAR(q, std::sqrt(2.0) / 3.0 * s1, 1e-12 * s1);
  // DESIGN's q = 0.9 F/d^2 rounds sqrt(2)/3 * 6/pi = 0.9003: within 0.05 %.
  EXPECT_NEAR(q / (0.9 * F / (d * d)), 1.0, 5e-4);
  // The major principal direction is the loading axis.
  EXPECT_NEAR(std::abs(ps.directions.col(0).z()), 1.0, 1e-12);
}

TEST(ParticleStress, HydrostaticLoadingGivesNoShearStress) {
  const double r = 1e-3, delta = 2e-6;
  System sys = two_materials(HertzMindlin{});
  sys.add_particle(Vec3::Zero(), r, 0);
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = Vec3::Unit(k);
    add_plane(sys, -(r - delta) * e, e);
    add_plane(sys, (r - delta) * e, -e);
  }
  sys.set_time_step(1e-9);
  sys.compute_forces();
  std::vector<Mat3> s;
  particle_stresses(sys, s);
  const PrincipalStresses ps = principal_stresses(s[0]);
  const double mean = s[0].trace() / 3.0;
  ASSERT_GT(mean, 0.0);  // compression positive
  // Six equal contacts: q vanishes up to rounding of the Hertz forces (1e-12 of the mean).
  EXPECT_LT(octahedral_shear_stress(ps.values), 1e-12 * mean);
}

TEST(ParticleStress, StaleContactListsAreRefused) {
  System sys = sphere_between_platens(1e-3, 1e-9);
  sys.add_particle(Vec3(0.01, 0, 0), 1e-3, 0);
  std::vector<Mat3> s;
  EXPECT_THROW(particle_stresses(sys, s), std::logic_error);
}

TEST(Strength, WeibullSamplesFitBackModulusAndScale) {
  StrengthDistribution dist;
  dist.kind = StrengthDistributionKind::weibull;
  dist.weibull_modulus = 3.3;
  const double q0 = 37.5e6, mean = q0 * std::tgamma(1.0 + 1.0 / 3.3);
  Rng rng(42);
  const int n = 100000;
  std::vector<double> q(n);
  for (auto& v : q) v = dist.sample(mean, rng);
  std::sort(q.begin(), q.end());
  // Weibull plot: ln(-ln(1 - F_i)) = m ln q - m ln q0 with median ranks F_i = (i - 0.5)/n.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) {
    const double x = std::log(q[i]);
    const double y = std::log(-std::log(1.0 - (i + 0.5) / n));
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double m = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double q0_fit = std::exp((m * sx / n - sy / n) / m);
  // Acceptance: within 2 % (the sampling error of 1e5 draws is a few 0.1 %).
  EXPECT_NEAR(m / 3.3, 1.0, 0.02);
  EXPECT_NEAR(q0_fit / q0, 1.0, 0.02);
}

TEST(Strength, AlternativeDistributionsKeepTheMean) {
  const double mean = 40e6;
  Rng rng(7);
  const int n = 100000;
  auto moments = [&](const StrengthDistribution& d, double& m, double& cv, double& lo) {
    double s = 0, ss = 0;
    lo = 1e300;
    for (int i = 0; i < n; ++i) {
      const double v = d.sample(mean, rng);
      s += v;
      ss += v * v;
      lo = std::min(lo, v);
    }
    m = s / n;
    cv = std::sqrt(ss / n - m * m) / m;
  };
  double m, cv, lo;
  StrengthDistribution single;
  single.kind = StrengthDistributionKind::single;
  moments(single, m, cv, lo);
  EXPECT_DOUBLE_EQ(m, mean);
  EXPECT_NEAR(cv, 0.0, 1e-6);  // rounding of the sum of squares only

  StrengthDistribution range;
  range.kind = StrengthDistributionKind::uniform_range;
  range.half_range = 10e6;
  moments(range, m, cv, lo);
  // Uniform on [30, 50] MPa: mean 40 MPa, sd 20/sqrt(12) MPa; 1e5 draws: the mean to 0.1 %.
  EXPECT_NEAR(m / mean, 1.0, 1e-3);
  EXPECT_NEAR(cv, 20e6 / std::sqrt(12.0) / mean, 5e-3);
  EXPECT_GE(lo, 30e6);

  StrengthDistribution ucv;
  ucv.kind = StrengthDistributionKind::uniform_cv;
  ucv.coefficient_of_variation = 0.3;
  moments(ucv, m, cv, lo);
  EXPECT_NEAR(m / mean, 1.0, 2e-3);
  EXPECT_NEAR(cv, 0.3, 5e-3);
  EXPECT_GE(lo, 0.0);

  StrengthDistribution normal;
  normal.kind = StrengthDistributionKind::normal;
  normal.coefficient_of_variation = 0.2;
  moments(normal, m, cv, lo);
  // At cv 0.2 the redrawn tail below zero is 3e-7 of the draws: the mean is kept to 0.2 %.
  EXPECT_NEAR(m / mean, 1.0, 2e-3);
  EXPECT_NEAR(cv, 0.2, 5e-3);
  EXPECT_GE(lo, 0.0);
}

TEST(Strength, SizeHardeningLawsAndComminutionLimit) {
  GrainStrengthModel g;
  g.distribution.weibull_modulus = 3.3;
  g.q0 = 37.5e6;
  g.d0 = 2e-3;
  const double d = 1e-3;
  g.hardening = SizeHardening::volume;
  EXPECT_NEAR(g.characteristic(d), 37.5e6 * std::pow(0.5, -3.0 / 3.3), 1e-6);
  g.hardening = SizeHardening::surface;
  EXPECT_NEAR(g.characteristic(d), 37.5e6 * std::pow(0.5, -2.0 / 3.3), 1e-6);
  g.hardening = SizeHardening::griffith;
  EXPECT_NEAR(g.characteristic(d), 37.5e6 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(g.mean(2e-3), 37.5e6 * std::tgamma(1.0 + 1.0 / 3.3), 1e-6);
  g.comminution_limit = 0.5e-3;
  Rng rng(1);
  EXPECT_TRUE(std::isinf(g.sample(0.5e-3, rng)));
  EXPECT_TRUE(std::isfinite(g.sample(0.6e-3, rng)));
}

TEST(Strength, BadShapeAndNamesAreRefused) {
  StrengthDistribution d;
  d.weibull_modulus = 0.0;
  EXPECT_THROW(d.validate(), std::invalid_argument);
  EXPECT_THROW(strength_distribution_from_string("gaussian"), std::invalid_argument);
  EXPECT_THROW(size_hardening_from_string("3m"), std::invalid_argument);
  EXPECT_EQ(size_hardening_from_string("2/m"), SizeHardening::surface);
  EXPECT_EQ(strength_distribution_from_string("uniform cv"), StrengthDistributionKind::uniform_cv);
  GrainStrengthModel g;
  g.q0 = -1.0;
  EXPECT_THROW(g.validate(), std::invalid_argument);
}

TEST(Splitting, ConservesVolumeMomentumAndCentreOfMass) {
  for (int n = 2; n <= 4; ++n) {
    System sys = two_materials(HertzMindlin{});
    const double r = 1.3e-3;
    const Vec3 x(1e-3, -2e-3, 3e-3), v(0.2, -0.1, 0.05), w(30.0, -10.0, 5.0);
    const std::size_t i = sys.add_particle(x, r, 0);
    sys.particles().velocity[i] = v;
    sys.particles().angular_velocity[i] = w;
    sys.particles().enable_breakage_arrays();
    const double m = sys.particles().mass[i];
    const Mat3 dirs = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()))
                          .toRotationMatrix();
    const auto frags = split_particle(sys, i, dirs, n);
    ASSERT_EQ(frags.size(), static_cast<std::size_t>(n));
    const ParticleStore& p = sys.particles();
    double volume = 0, mass = 0;
    Vec3 momentum = Vec3::Zero(), moment = Vec3::Zero();
    for (const auto k : frags) {
      volume += std::pow(p.radius[k], 3);
      mass += p.mass[k];
      momentum += p.mass[k] * p.velocity[k];
      moment += p.mass[k] * p.position[k];
      EXPECT_EQ(p.generation[k], 1u);
      // Inside the parent (rounding only).
      EXPECT_LE((p.position[k] - x).norm() + p.radius[k], r * (1 + 1e-12));
      EXPECT_EQ(p.angular_velocity[k], w);
    }
    // Exact up to rounding (acceptance: 1e-12 relative).
    EXPECT_NEAR(volume / std::pow(r, 3), 1.0, 1e-12);
    EXPECT_NEAR(mass / m, 1.0, 1e-12);
    EXPECT_NEAR((momentum - m * v).norm(), 0.0, 1e-12 * m * v.norm());
    EXPECT_NEAR((moment / mass - x).norm(), 0.0, 1e-12 * x.norm());
  }
}

TEST(Splitting, FragmentPlacementFollowsThePrincipalAxes) {
  const Vec3 major = Vec3::UnitZ(), minor = Vec3::UnitX();
  const double a = 0.2;
  const auto two = fragment_offsets(2, major, minor, a);
  EXPECT_EQ(two[0], a * minor);
  const auto three = fragment_offsets(3, major, minor, a);
  EXPECT_EQ(three[0], a * major);
  // The other two on a line along the minor axis, all three equidistant from the centre.
  EXPECT_NEAR(three[1].z(), three[2].z(), 1e-15);
  for (const auto& o : three) EXPECT_NEAR(o.norm(), a, 1e-15);
  const auto four = fragment_offsets(4, major, minor, a);
  for (const auto& o : four) {
    EXPECT_NEAR(o.norm(), a, 1e-15);
    EXPECT_NEAR(std::abs(o.x()), std::abs(o.z()), 1e-15);  // square with sides on the axes
    EXPECT_EQ(o.y(), 0.0);                                 // in the major–minor plane
  }
  EXPECT_THROW(fragment_offsets(5, major, minor, a), std::invalid_argument);
}

TEST(BreakageModel, BreaksExactlyTheGrainsOverStrength) {
  const double r = 1e-3, delta = 1e-6;
  System sys = sphere_between_platens(r, delta);
  BreakageSettings bs;
  bs.strength.distribution.kind = StrengthDistributionKind::single;
  BreakageModel model(bs, 5);
  model.assign_strengths(sys);
  std::vector<Mat3> s;
  particle_stresses(sys, s);
  const double q = octahedral_shear_stress(principal_stresses(s[0]).values);
  sys.particles().strength[0] = 1.01 * q;
  EXPECT_EQ(model.check(sys, 0.0), 0u);
  EXPECT_NEAR(sys.particles().octahedral_stress[0], q, 1e-9 * q);
  sys.particles().strength[0] = 0.99 * q;
  EXPECT_EQ(model.check(sys, 0.5), 1u);
  EXPECT_EQ(sys.particles().size(), 2u);
  const auto ev = model.take_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].time, 0.5);
  EXPECT_NEAR(ev[0].q, q, 1e-9 * q);
  EXPECT_EQ(model.original_grains_broken(), 1u);
  // Fragments of a diametral load lie on the minor axis, i.e. side by side in the plane of
  // the platens, and drew strengths at their own (smaller, stronger) size.
  const ParticleStore& p = sys.particles();
  EXPECT_NEAR(p.position[0].z(), p.position[1].z(), 1e-12);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_NEAR(p.strength[k], bs.strength.mean(2 * p.radius[k]), 1e-3);
  // The creep factor lowers every strength.
  model.set_strength_factor(0.5);
  EXPECT_EQ(model.strength_factor(), 0.5);
  EXPECT_THROW(model.set_strength_factor(0.0), std::invalid_argument);
}

TEST(BreakageModel, SameSeedSameStrengths) {
  BreakageSettings bs;
  auto draw = [&](std::uint64_t seed) {
    System sys = two_materials(HertzMindlin{});
    for (int k = 0; k < 50; ++k) sys.add_particle(Vec3(3e-3 * k, 0, 0), 1e-3, 0);
    BreakageModel model(bs, seed);
    model.assign_strengths(sys);
    return sys.particles().strength;
  };
  EXPECT_EQ(draw(11), draw(11));
  EXPECT_NE(draw(11), draw(12));
}

TEST(BreakageModel, StepAfterSplitUsesTheFragmentsStiffness) {
  // A split grain's fragments overlap by about 1.5 fragment radii; the next step's critical
  // step must come from that contact, not from the stale lists of before the split.
  System sys = two_materials(HertzMindlin{});
  sys.settings().local_damping = 0.7;
  const std::size_t i = sys.add_particle(Vec3::Zero(), 1e-3, 0);
  sys.add_particle(Vec3(2.5e-3, 0, 0), 1e-3, 0);
  sys.step();
  const double dt_before = sys.time_step();
  split_particle(sys, i, Mat3::Identity(), 2);
  sys.step();
  const double dt_after = sys.time_step();
  const auto crit = sys.particle_critical_steps();
  EXPECT_NEAR(dt_after, sys.settings().time_step_safety * *std::min_element(crit.begin(), crit.end()),
              1e-12 * dt_after);
  EXPECT_LT(dt_after, dt_before);
  for (int k = 0; k < 200; ++k) sys.step();
  for (const auto& x : sys.particles().position) EXPECT_TRUE(x.allFinite());
}

// While an overlap is released, the critical step takes the contact's stiffness at the full
// geometric overlap, the most it can reach. Once the two grains have come apart the open pair
// gives the step nothing, however long the lists hold it: the grain then gets the reference
// contact of a grain without contacts. (Counting it at its Hertz floor, as before, made the
// step depend on how long the lists' margins held the pair.) Unequal radii, so that the
// pair's floor, at R~ = 2 r_a r_b/(r_a + r_b), differs from the reference contact, at r_a.
TEST(OverlapRelease, StepCountsTheFullOverlapWhileThePairOverlapsOnly) {
  const double r = 1e-3, rb = 0.5e-3, delta0 = 0.3e-3;
  System lone = two_materials(HertzMindlin{});
  lone.add_particle(Vec3::Zero(), r, 0);
  lone.set_time_step(1e-9);
  lone.compute_forces();
  const double free_step = lone.particle_critical_steps()[0];

  System sys = two_materials(HertzMindlin{});
  const std::size_t a = sys.add_particle(Vec3::Zero(), r, 0);
  const std::size_t b = sys.add_particle(Vec3(r + rb - delta0, 0, 0), rb, 0);
  sys.particles().flags[a] = sys.particles().flags[b] = ParticleFlags::fixed;
  sys.set_time_step(1e-9);
  sys.compute_forces();
  const double pressing_step = sys.particle_critical_steps()[a];
  ASSERT_LT(pressing_step, free_step);

  sys.release_overlap(sys.particles().global_id[a], sys.particles().global_id[b], delta0, 100);
  sys.update_neighbours();
  sys.compute_forces();
  ASSERT_EQ(sys.particles().force[a].norm(), 0.0);  // the released contact does not press yet
  EXPECT_DOUBLE_EQ(sys.particle_critical_steps()[a], pressing_step);

  sys.particles().position[b] = Vec3(r + rb + 1e-6, 0, 0);  // 1 µm apart, within the lists' skin
  sys.update_neighbours();
  sys.compute_forces();
  ASSERT_EQ(sys.pair_list().size(), 1u);
  ASSERT_GT(sys.pair_released_part(0), 0.0);
  EXPECT_DOUBLE_EQ(sys.particle_critical_steps()[a], free_step);
}

TEST(OverlapRelease, ForceGrowsFromZeroToTheFullLawOverTheReleaseSteps) {
  // Two fixed spheres overlapping by delta0: the released contact acts on the overlap
  // delta0 k/N after k of N steps, so the Hertz force is F_full (k/N)^1.5, exactly.
  System sys = two_materials(HertzMindlin{});
  const double r = 1e-3, delta0 = 0.4e-3;
  const std::size_t a = sys.add_particle(Vec3::Zero(), r, 0);
  const std::size_t b = sys.add_particle(Vec3(2 * r - delta0, 0, 0), r, 0);
  sys.particles().flags[a] = sys.particles().flags[b] = ParticleFlags::fixed;
  sys.set_time_step(1e-9);
  sys.compute_forces();
  const double full = sys.particles().force[b].norm();
  ASSERT_GT(full, 0.0);
  const std::uint32_t n = 100;
  sys.release_overlap(sys.particles().global_id[a], sys.particles().global_id[b], delta0, n);
  sys.update_neighbours();
  sys.compute_forces();
  EXPECT_EQ(sys.particles().force[b].norm(), 0.0);  // released overlap: contact still open
  for (std::uint32_t k = 0; k < n / 2; ++k) {
    sys.integrate();
    sys.compute_forces();
  }
  EXPECT_NEAR(sys.particles().force[b].norm(), full * std::pow(0.5, 1.5), 1e-9 * full);
  EXPECT_TRUE(sys.overlap_release_running());  // what relaxation-mode breakage checks wait for
  for (std::uint32_t k = 0; k < n; ++k) {
    sys.integrate();
    sys.compute_forces();
  }
  EXPECT_NEAR(sys.particles().force[b].norm(), full, 1e-9 * full);
  EXPECT_FALSE(sys.overlap_release_running());
}
