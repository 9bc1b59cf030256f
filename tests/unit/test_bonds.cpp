// Cementation bonds: two bonded spheres in pure tension, shear, bending and twist against the
// closed forms of Potyondy & Cundall (2004); objectivity under rigid rotation; momentum and
// energy conservation; strength sampling; proximity installation; bond-breakage modes.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/bonds.h"
#include "dem/breakage.h"
#include "dem/measurements.h"
#include "dem/particle_stress.h"
#include "dem/system.h"

using namespace demfe::dem;

namespace {

constexpr double kR = 1e-3;      // grain radius [m]
constexpr double kStiff = 15e12;  // bond stiffness per area of the reference study [Pa/m]

BondProperties parallel_bond(double diameter, double sigma_c, double tau_c) {
  BondProperties b;
  b.kind = BondKind::parallel;
  b.radius = 0.5 * diameter;
  b.normal_stiffness = b.shear_stiffness = kStiff;
  b.normal_strength = sigma_c;
  b.shear_strength = tau_c;
  return b;
}

// Two touching grains of radius kR on the z axis, bonded; grain b above grain a.
struct Pair {
  ParticleStore p;
  BondSet bonds;
  explicit Pair(const BondProperties& props) {
    p.add(Vec3::Zero(), kR, 2650.0, 0);
    p.add(Vec3(0, 0, 2 * kR), kR, 2650.0, 0);
    bonds.add(p, p.global_id[0], p.global_id[1], props);
  }
  // One step: velocities and spins held as given, forces recomputed, positions advanced.
  std::size_t step(double dt, double time = 0.0) {
    for (std::size_t i = 0; i < 2; ++i) {
      p.force[i].setZero();
      p.torque[i].setZero();
    }
    const std::size_t failed = bonds.compute(p, dt, time);
    for (std::size_t i = 0; i < 2; ++i) p.position[i] += dt * p.velocity[i];
    return failed;
  }
};

const double kDt = 1e-8;  // [s]

}  // namespace

TEST(ParallelBond, PureTensionFollowsKnADuAndBreaksAtFiftyNewtons) {
  // Reference study: 15.92 N/mm^2 over a 2 mm bond, A = pi mm^2, breaks at 50.0 N.
  Pair t(parallel_bond(2e-3, 15.92e6, 1e12));
  const double A = M_PI * 1e-6;
  const double v = 0.1;  // separation speed [m/s]: 1 nm per step, dF = k A 1e-9 = 0.047 N
  t.p.velocity[1] = Vec3(0, 0, v);
  std::size_t steps = 0;
  for (; steps < 2000 && t.bonds.size() == 1; ++steps) {
    if (t.step(kDt) > 0) break;
    const double du = v * kDt * static_cast<double>(steps + 1);
    // Exact: the normal increment is linear in the separation (1e-9 relative: round-off).
    EXPECT_NEAR(t.bonds.bonds()[0].normal_force, kStiff * A * du, 1e-9 * kStiff * A * du);
    EXPECT_NEAR(t.p.force[1].z(), -kStiff * A * du, 1e-9 * kStiff * A * du);
    EXPECT_NEAR((t.p.force[0] + t.p.force[1]).norm(), 0.0, 1e-12);
  }
  ASSERT_EQ(t.bonds.size(), 0u);
  ASSERT_EQ(t.bonds.broken().size(), 1u);
  const BrokenBond& b = t.bonds.broken()[0];
  EXPECT_EQ(b.failure, BondFailure::tension);
  // It breaks in the step where F_n first reaches sigma_c A = 50.01 N; one step adds 0.047 N,
  // so the force at failure lies within 0.1 % of the strength formula (0.5 % asked).
  EXPECT_NEAR(b.bond.normal_force, 15.92e6 * A, 0.005 * 15.92e6 * A);
  EXPECT_NEAR(b.bond.normal_force, 50.0, 0.25);
  EXPECT_GE(b.bond.sigma_max, 15.92e6);
}

TEST(ParallelBond, PureShearFollowsKsADusAndBreaksAtTheShearStrength) {
  const double tau_c = 10e6;
  Pair t(parallel_bond(2e-3, 1e12, tau_c));
  const double A = M_PI * 1e-6;
  const double v = 0.1;
  t.p.velocity[1] = Vec3(v, 0, 0);
  double last_fs = 0.0;
  std::size_t steps = 0;
  while (t.bonds.size() == 1 && steps < 5000) {
    t.step(kDt);
    ++steps;
    if (t.bonds.size() == 1) last_fs = t.bonds.bonds()[0].shear_force.norm();
    if (steps == 100) {
      // The normal tilts by du/2R (5e-6 rad here), which rotates the history by as much:
      // agreement to 1e-5 relative.
      const double du = v * kDt * 100;
      EXPECT_NEAR(t.bonds.bonds()[0].shear_force.x(), -kStiff * A * du, 1e-5 * kStiff * A * du);
    }
  }
  ASSERT_EQ(t.bonds.broken().size(), 1u);
  EXPECT_EQ(t.bonds.broken()[0].failure, BondFailure::shear);
  const double fs = t.bonds.broken()[0].bond.shear_force.norm();
  EXPECT_NEAR(fs, tau_c * A, 0.005 * tau_c * A);
  EXPECT_LT(last_fs, tau_c * A);
}

TEST(ParallelBond, BendingFollowsKnIDthetaAndBreaksAtSigmaCIOverR) {
  // Opposite spins about x: no relative motion at the contact point, pure relative rotation.
  const double sigma_c = 20e6;
  Pair t(parallel_bond(2e-3, sigma_c, 1e12));
  const double R = 1e-3, I = 0.25 * M_PI * std::pow(R, 4);
  const double w = 1.0;  // [rad/s]
  t.p.angular_velocity[1] = Vec3(w, 0, 0);
  t.p.angular_velocity[0] = Vec3(-w, 0, 0);
  for (int k = 1; k <= 200; ++k) {
    t.step(kDt);
    const double dth = 2 * w * kDt * k;
    const Bond& b = t.bonds.bonds()[0];
    EXPECT_NEAR(b.bending_moment.x(), -kStiff * I * dth, 1e-9 * kStiff * I * dth);
    EXPECT_NEAR(b.shear_force.norm(), 0.0, 1e-12);
    EXPECT_NEAR(b.normal_force, 0.0, 1e-12);
    // Torques on the two grains are equal and opposite (no forces).
    EXPECT_NEAR((t.p.torque[0] + t.p.torque[1]).norm(), 0.0, 1e-12 * t.p.torque[1].norm());
  }
  while (t.bonds.size() == 1) t.step(kDt);
  EXPECT_EQ(t.bonds.broken()[0].failure, BondFailure::tension);
  const double m_break = sigma_c * I / R;
  EXPECT_NEAR(t.bonds.broken()[0].bond.bending_moment.norm(), m_break, 0.005 * m_break);
}

TEST(ParallelBond, TwistFollowsKsJDthetaAndBreaksAtTauCJOverR) {
  const double tau_c = 20e6;
  Pair t(parallel_bond(2e-3, 1e12, tau_c));
  const double R = 1e-3, J = 0.5 * M_PI * std::pow(R, 4);
  const double w = 1.0;
  t.p.angular_velocity[1] = Vec3(0, 0, w);
  t.p.angular_velocity[0] = Vec3(0, 0, -w);
  for (int k = 1; k <= 200; ++k) {
    t.step(kDt);
    const double dth = 2 * w * kDt * k;
    EXPECT_NEAR(t.bonds.bonds()[0].twist_moment, -kStiff * J * dth, 1e-9 * kStiff * J * dth);
    EXPECT_NEAR(t.p.torque[1].z(), -kStiff * J * dth, 1e-9 * kStiff * J * dth);
  }
  while (t.bonds.size() == 1) t.step(kDt);
  EXPECT_EQ(t.bonds.broken()[0].failure, BondFailure::shear);
  const double m_break = tau_c * J / R;
  EXPECT_NEAR(std::abs(t.bonds.broken()[0].bond.twist_moment), m_break, 0.005 * m_break);
}

TEST(ParallelBond, LoadRotatesWithTheBondUnderRigidRotation) {
  // Load the bond in shear and bending, then spin the pair rigidly about its midpoint by
  // 90 degrees: the loads must turn with it and keep their size (objectivity).
  Pair t(parallel_bond(2e-3, 1e12, 1e12));
  t.p.velocity[1] = Vec3(0.1, 0, 0);
  t.p.angular_velocity[1] = Vec3(0, 1, 0);
  t.p.angular_velocity[0] = Vec3(0, -1, 0);
  for (int k = 0; k < 50; ++k) t.step(kDt);
  const Bond before = t.bonds.bonds()[0];
  // Rigid rotation about y through the midpoint with rate W: v = W x (x - c), spin W.
  const double W = 1000.0;  // [rad/s]
  const int steps = 20000;
  const double dt = 0.5 * M_PI / W / steps;
  for (int k = 0; k < steps; ++k) {
    const Vec3 c = 0.5 * (t.p.position[0] + t.p.position[1]);
    for (std::size_t i = 0; i < 2; ++i) {
      t.p.angular_velocity[i] = Vec3(0, W, 0);
      // Midpoint velocity of the exact circular path over the step (second order).
      const Vec3 r = t.p.position[i] - c;
      const Eigen::AngleAxisd half(0.5 * W * dt, Vec3::UnitY());
      t.p.velocity[i] = Vec3(0, W, 0).cross(half * r);
    }
    t.step(dt);
  }
  const Bond& after = t.bonds.bonds()[0];
  const Eigen::AngleAxisd quarter(0.5 * M_PI, Vec3::UnitY());
  // The rotation is integrated in 20000 increments of 7.9e-5 rad: the state turns to within
  // 1e-4 of the exact rotation (second-order error per step, and the chord motion stretches
  // the bond by O(dtheta^2)).
  EXPECT_NEAR((after.normal - quarter * before.normal).norm(), 0.0, 1e-4);
  EXPECT_NEAR((after.shear_force - quarter * before.shear_force).norm(), 0.0, 1e-3 * before.shear_force.norm());
  EXPECT_NEAR((after.bending_moment - quarter * before.bending_moment).norm(), 0.0,
              1e-3 * before.bending_moment.norm());
}

TEST(ParallelBond, ForcesAndMomentsConserveMomentumAndAngularMomentum) {
  Pair t(parallel_bond(1.5e-3, 1e12, 1e12));
  t.p.velocity[1] = Vec3(0.03, -0.05, 0.02);
  t.p.velocity[0] = Vec3(-0.01, 0.02, 0.04);
  t.p.angular_velocity[1] = Vec3(3, -2, 5);
  t.p.angular_velocity[0] = Vec3(-1, 4, 2);
  for (int k = 0; k < 300; ++k) {
    for (std::size_t i = 0; i < 2; ++i) {
      t.p.force[i].setZero();
      t.p.torque[i].setZero();
    }
    t.bonds.compute(t.p, kDt, 0.0);
    const Vec3 F = t.p.force[0] + t.p.force[1];
    const Vec3 L = t.p.torque[0] + t.p.torque[1] + t.p.position[0].cross(t.p.force[0]) +
                   t.p.position[1].cross(t.p.force[1]);
    const double scale = t.p.force[1].norm() * kR + t.p.torque[1].norm();
    // Internal forces: zero net force and zero net moment about the origin, to round-off.
    EXPECT_NEAR(F.norm(), 0.0, 1e-12 * t.p.force[1].norm() + 1e-300);
    EXPECT_NEAR(L.norm(), 0.0, 1e-10 * scale + 1e-300);
    for (std::size_t i = 0; i < 2; ++i) t.p.position[i] += kDt * t.p.velocity[i];
  }
}

TEST(ContactBond, CarriesForceWithoutMomentAndBreaksAtItsStrengthInNewtons) {
  BondProperties cb;
  cb.kind = BondKind::contact;
  cb.normal_stiffness = cb.shear_stiffness = 1e7;  // [N/m]
  cb.normal_strength = 2.0;                        // [N]
  cb.shear_strength = 100.0;
  Pair t(cb);
  t.p.velocity[1] = Vec3(0, 0, 0.1);
  t.p.angular_velocity[1] = Vec3(1, 0, 0);
  t.p.angular_velocity[0] = Vec3(-1, 0, 0);
  while (t.bonds.size() == 1) {
    t.step(kDt);
    if (t.bonds.size() == 1) {
      EXPECT_EQ(t.bonds.bonds()[0].bending_moment.norm(), 0.0);
      EXPECT_EQ(t.bonds.bonds()[0].twist_moment, 0.0);
    }
  }
  EXPECT_EQ(t.bonds.broken()[0].failure, BondFailure::tension);
  // One step adds 1e7 * 1e-9 = 0.01 N: the force at failure is within 0.5 % of 2 N.
  EXPECT_NEAR(t.bonds.broken()[0].bond.normal_force, 2.0, 0.01);
}

TEST(ContactBond, SofterInCompressionItUnloadsAlongTheSameLine) {
  // Compression stiffness factor beta = 0.1 (the wrinkling membrane): shortened by delta the
  // bond pushes with beta k delta; back at its rest length it carries nothing (no memory of the
  // compression, unlike a cap); stretched by delta it pulls with k delta. Each leg is 100 steps
  // of 1e-9 m, so the closed forms hold to round-off (1e-12 of the forces).
  BondProperties cb;
  cb.kind = BondKind::contact;
  cb.normal_stiffness = cb.shear_stiffness = 1e7;  // [N/m]
  cb.normal_strength = cb.shear_strength = 1e9;
  Pair t(cb);
  t.bonds.compression_stiffness_factor = 0.1;
  const double k = 1e7, v = 0.1, delta = 100 * v * kDt;  // 1e-7 m
  const auto leg = [&](double velocity) {
    t.p.velocity[1] = Vec3(0, 0, velocity);
    for (int s = 0; s < 100; ++s) t.step(kDt);
    return t.bonds.bonds()[0].normal_force;  // tension positive
  };
  EXPECT_NEAR(leg(-v), -0.1 * k * delta, 1e-12);
  EXPECT_NEAR(t.bonds.strain_energy(), 0.5 * 0.1 * k * delta * delta, 1e-20);  // beta k delta^2 / 2
  EXPECT_NEAR(leg(v), 0.0, 1e-12);
  EXPECT_NEAR(leg(v), k * delta, 1e-12 * k * delta);
  // A leg across the rest length splits at zero: from the tension k delta down through a
  // shortening of 2 delta in one leg ends at -beta k delta.
  EXPECT_NEAR(leg(-2 * v), -0.1 * k * delta, 1e-12);
  // Lengthening (the hoop relief's grown balls) moves along the same bilinear line.
  t.bonds.lengthen(0, delta);
  EXPECT_NEAR(t.bonds.bonds()[0].normal_force, -0.2 * k * delta, 1e-12);
}

TEST(BondChecks, AtBreakageRoundsBondsOverStrengthFailOnlyWhenChecked) {
  Pair t(parallel_bond(2e-3, 1e6, 1e12));
  t.bonds.real_time_checks = false;
  t.p.velocity[1] = Vec3(0, 0, 0.1);
  for (int k = 0; k < 200; ++k) t.step(kDt);
  ASSERT_EQ(t.bonds.size(), 1u);
  EXPECT_GT(t.bonds.bonds()[0].sigma_max, 1e6);
  EXPECT_EQ(t.bonds.check(t.p, 1.0), 1u);
  EXPECT_EQ(t.bonds.size(), 0u);
  EXPECT_EQ(t.bonds.broken()[0].time, 1.0);
}

TEST(BondEnergy, BondedPairOscillatesWithConstantTotalEnergy) {
  // Two free grains bonded and pulled apart: without damping, kinetic + bond strain energy
  // stays constant; the critical step includes the bond stiffness.
  Material g;
  KernelSettings s;
  s.local_damping = 0.0;
  s.track_energy = true;
  System sys({g}, LinearSpring{}, s);
  sys.add_particle(Vec3::Zero(), kR, 0);
  sys.add_particle(Vec3(0, 0, 2 * kR), kR, 0);
  auto& p = sys.particles();
  sys.bonds().add(p, p.global_id[0], p.global_id[1], parallel_bond(2e-3, 1e12, 1e12));
  p.velocity[1] = Vec3(0.01, 0.02, 0.05);
  p.velocity[0] = -p.velocity[1];
  p.angular_velocity[1] = Vec3(2, 0, 1);
  sys.update_time_step();
  const double m = p.mass[0];
  const double k_bond = kStiff * M_PI * 1e-6;
  // Bond stiffness in the PFC estimate: dt <= 0.8 sqrt(m / (k_contact_ref + k_bond)).
  EXPECT_LE(sys.time_step(), 0.8 * std::sqrt(m / k_bond) * (1 + 1e-12));
  // The balance pairs the kinetic energy at the half step with the strain energy at the full
  // step, which differ by up to (w dt / 2) E: with w = sqrt(2 k/m) = 2.9e6 rad/s and dt = 1e-8 s
  // that is 1.5 %, so a 2 % bound holds while a wrong sign or a missing term fails by far.
  sys.settings().fixed_time_step = 1e-8;
  sys.update_time_step();
  const double e0 = sys.kinetic_energy();
  double worst = 0.0, most_strain = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sys.step();
    worst = std::max(worst, std::abs(sys.energy().balance() - e0));
    most_strain = std::max(most_strain, sys.energy().strain);
  }
  EXPECT_GT(most_strain, 0.5 * e0);
  EXPECT_LT(worst, 0.02 * e0);
}

TEST(BondStrengths, WeibullMeansAreKeptForModuliHalfOneAndTwo) {
  for (const double m : {0.5, 1.0, 2.0}) {
    BondRecipe r;
    r.normal_stiffness = r.shear_stiffness = kStiff;
    r.diameter = 2e-3;
    r.normal_strength = r.shear_strength = 37.5e6;
    r.distribution.kind = StrengthDistributionKind::weibull;
    r.distribution.weibull_modulus = m;
    Rng rng(42);
    const int n = 200000;
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += r.make(kR, kR, rng).normal_strength;
    // Coefficient of variation of a Weibull of modulus 0.5 is sqrt(5) = 2.24: the standard
    // error of 2e5 draws is 0.5 %, so 2 % is a four-sigma bound (smaller for m = 1, 2).
    EXPECT_NEAR(sum / n, 37.5e6, 0.02 * 37.5e6) << "m = " << m;
  }
}

namespace {
// A random loose cloud of grains in a box (overlaps allowed), for installation tests.
ParticleStore cloud(std::size_t count, std::uint64_t seed) {
  ParticleStore p;
  Rng rng(seed);
  const double L = 0.02;
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3 x(L * uniform_open01(rng), L * uniform_open01(rng), L * uniform_open01(rng));
    p.add(x, 0.5e-3 + 0.5e-3 * uniform_open01(rng), 2650.0, 0);
  }
  return p;
}
}  // namespace

TEST(BondInstallation, ProximityReachesTheTargetMeanWithinFivePercent) {
  const ParticleStore p = cloud(2000, 7);
  BondRecipe r;
  r.normal_stiffness = r.shear_stiffness = kStiff;
  r.diameter = 1e-3;
  r.normal_strength = r.shear_strength = 1e6;
  for (const double target : {5.0, 10.0, 15.0, 20.0}) {
    BondSet bonds;
    Rng rng(1);
    const double gap = BondSet::gap_for_mean_bonds(p, target, 0.01);
    const BondInstallReport rep = bonds.install_within_gap(p, gap, r, rng);
    EXPECT_NEAR(rep.mean_per_particle, target, 0.05 * target) << "target " << target;
    EXPECT_EQ(rep.bonds, bonds.size());
    EXPECT_GE(rep.unbonded_fraction, 0.0);
    EXPECT_LT(rep.unbonded_fraction, 1.0);
  }
  EXPECT_THROW(BondSet::gap_for_mean_bonds(p, 5.0, 1e-6), std::invalid_argument);
}

TEST(BondInstallation, AtContactsBondsExactlyTheTouchingPairs) {
  const ParticleStore p = cloud(500, 3);
  std::size_t touching = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      touching += (p.position[i] - p.position[j]).norm() <= p.radius[i] + p.radius[j];
  BondRecipe r;
  r.normal_stiffness = r.shear_stiffness = kStiff;
  r.radius_multiplier = 0.5;
  r.normal_strength = r.shear_strength = 1e6;
  BondSet bonds;
  Rng rng(1);
  const auto rep = bonds.install_within_gap(p, 0.0, r, rng);
  EXPECT_EQ(rep.bonds, touching);
  // Installing again adds nothing: pairs already bonded are skipped.
  EXPECT_EQ(bonds.install_within_gap(p, 0.0, r, rng).bonds, 0u);
  // Radius rule: 0.5 x the smaller grain.
  for (const auto& b : bonds.bonds())
    EXPECT_DOUBLE_EQ(b.properties.radius, 0.5 * std::min(p.radius[p.index_of(b.a)], p.radius[p.index_of(b.b)]));
}

TEST(BondInstallation, BadRecipesAreRefusedByName) {
  BondRecipe r;
  r.normal_stiffness = -1.0;
  try {
    r.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bond normal stiffness = -1 Pa/m"), std::string::npos);
  }
}

namespace {
// Grain 0 squeezed between two platens (q well above its strength), a smaller grain 1 beside
// it (clear of the platens, unloaded), bonded to it across a small gap.
System squeezed_bonded_grain(BondBreakageMode mode) {
  Material g;
  Material w = g;
  KernelSettings s;
  s.local_damping = 0.0;
  System sys({g, w}, LinearSpring{}, s);
  const double delta = 1e-6;
  sys.add_particle(Vec3(0, 0, kR - delta), kR, 0);
  sys.add_particle(Vec3(1.6 * kR, 0, kR - delta), 0.5 * kR, 0);
  PlaneWall bottom;
  bottom.point = Vec3::Zero();
  bottom.normal = Vec3::UnitZ();
  bottom.material = 1;
  PlaneWall top = bottom;
  top.point = Vec3(0, 0, 2 * kR - 2 * delta);
  top.normal = -Vec3::UnitZ();
  sys.walls().planes = {bottom, top};
  auto& p = sys.particles();
  sys.bonds().add(p, p.global_id[0], p.global_id[1], parallel_bond(1e-3, 1e12, 1e12));
  sys.bonds().breakage_mode = mode;
  sys.set_time_step(1e-9);
  sys.compute_forces();
  sys.compute_bond_forces();
  return sys;
}
BreakageModel weak_grains() {
  BreakageSettings bs;
  bs.strength.distribution.kind = StrengthDistributionKind::single;
  bs.strength.q0 = 1.0;  // [Pa]: any load breaks
  return BreakageModel(bs, 1);
}
}  // namespace

TEST(BondBreakageModes, ProtectKeepsABondedGrainWhole) {
  System sys = squeezed_bonded_grain(BondBreakageMode::protect);
  BreakageModel model = weak_grains();
  EXPECT_EQ(model.check(sys, 0.0), 0u);
  EXPECT_EQ(sys.particles().size(), 2u);
  // Once its bond is gone, it breaks.
  sys.bonds().fail(0, BondFailure::tension, sys.particles(), 0.0);
  EXPECT_EQ(model.check(sys, 0.0), 1u);
}

TEST(BondBreakageModes, DeleteLetsTheBondsFailWithTheGrain) {
  System sys = squeezed_bonded_grain(BondBreakageMode::delete_bonds);
  BreakageModel model = weak_grains();
  EXPECT_EQ(model.check(sys, 0.5), 1u);
  EXPECT_EQ(sys.bonds().size(), 0u);
  ASSERT_EQ(sys.bonds().broken().size(), 1u);
  EXPECT_EQ(sys.bonds().broken()[0].failure, BondFailure::grain_breakage);
  EXPECT_EQ(sys.bonds().broken()[0].time, 0.5);
}

TEST(BondBreakageModes, DurableRebondsTheNearestFragmentWithTheSameProperties) {
  System sys = squeezed_bonded_grain(BondBreakageMode::durable);
  const BondProperties props = sys.bonds().bonds()[0].properties;
  const GlobalId partner = sys.particles().global_id[1];
  BreakageModel model = weak_grains();
  EXPECT_EQ(model.check(sys, 0.0), 1u);
  ASSERT_EQ(sys.bonds().size(), 1u);
  EXPECT_TRUE(sys.bonds().broken().empty());
  const Bond& b = sys.bonds().bonds()[0];
  const GlobalId fragment = b.a == partner ? b.b : b.a;
  EXPECT_TRUE(b.a == partner || b.b == partner);
  const auto& p = sys.particles();
  // The fragment chosen is the one nearest the partner, and the bond keeps its properties.
  const Vec3 xp = p.position[p.index_of(partner)];
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.global_id[i] == partner) continue;
    EXPECT_LE((p.position[p.index_of(fragment)] - xp).norm(), (p.position[i] - xp).norm() + 1e-15);
  }
  EXPECT_EQ(b.properties.normal_strength, props.normal_strength);
  EXPECT_EQ(b.properties.radius, props.radius);
  EXPECT_EQ(b.normal_force, 0.0);
}

TEST(BondLoads, EnterTheGrainStressAndTheAverageStress) {
  // Two grains held 10 um apart by a bond in tension F: the average stress of the pair is
  // -F L / V along the bond (tension negative, L = centre distance) and each grain's stress is
  // -F (R + gap/2) / V_grain along it, both exact.
  Material g;
  KernelSettings s;
  s.local_damping = 0.0;
  System sys({g}, LinearSpring{}, s);
  const double gap = 1e-5;
  sys.add_particle(Vec3::Zero(), kR, 0);
  sys.add_particle(Vec3(0, 0, 2 * kR + gap), kR, 0);
  auto& p = sys.particles();
  sys.bonds().add(p, p.global_id[0], p.global_id[1], parallel_bond(2e-3, 1e12, 1e12));
  p.velocity[1] = Vec3(0, 0, 0.1);
  sys.set_time_step(1e-8);
  for (int k = 0; k < 10; ++k) {
    sys.compute_forces();
    sys.compute_bond_forces();
    p.position[1] += 1e-8 * p.velocity[1];
  }
  p.position[1] -= 1e-8 * p.velocity[1];  // positions of the last force evaluation
  const double F = sys.bonds().bonds()[0].normal_force;
  ASSERT_GT(F, 0.0);
  const double L = (p.position[1] - p.position[0]).norm();
  const double V = 1e-6;
  const Mat3 avg = average_stress(sys, V);
  EXPECT_NEAR(avg(2, 2), -F * L / V, 1e-9 * F * L / V);
  std::vector<Mat3> st;
  particle_stresses(sys, st);
  const double arm = kR + 0.5 * (L - 2 * kR), vg = 4.0 / 3.0 * M_PI * kR * kR * kR;
  EXPECT_NEAR(st[0](2, 2), -F * arm / vg, 1e-9 * F * arm / vg);
  EXPECT_NEAR(st[1](2, 2), -F * arm / vg, 1e-9 * F * arm / vg);
}
