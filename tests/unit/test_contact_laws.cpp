// Contact laws against closed forms (DESIGN §8): Hertz impact, linear oscillator, Coulomb slip,
// rotation of the shear force, rolling without loss.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact_law.h"
#include "dem/system.h"

using namespace demfe::dem;

namespace {

Material quartz() {
  Material m;
  m.density = 2650.0;
  m.shear_modulus = 28e9;
  m.poisson_ratio = 0.25;
  m.normal_stiffness = 1e7;
  m.shear_stiffness = 1e7;
  m.friction = 0.5;
  return m;
}

KernelSettings undamped(double dt) {
  KernelSettings s;
  s.local_damping = 0.0;
  s.fixed_time_step = dt;
  return s;
}

struct Collision {
  double duration = 0.0;     // [s]
  double max_overlap = 0.0;  // [m]
  double restitution = 0.0;  // |v_after| / |v_before|
};

// Two equal spheres approach head-on at +-v/2 and separate again.
Collision collide(const ContactLaw& law, double r, double v, double dt) {
  System s({quartz()}, law, undamped(dt));
  s.add_particle(Vec3(-r - 1e-7, 0, 0), r, 0);
  s.add_particle(Vec3(r + 1e-7, 0, 0), r, 0);
  s.particles().velocity[0] = Vec3(0.5 * v, 0, 0);
  s.particles().velocity[1] = Vec3(-0.5 * v, 0, 0);
  s.update_time_step();
  Collision c;
  bool touched = false;
  for (int k = 0; k < 10000000; ++k) {
    s.step();
    const double gap = (s.particles().position[1] - s.particles().position[0]).norm() - 2 * r;
    if (gap < 0.0) {
      touched = true;
      c.duration += dt;
      c.max_overlap = std::max(c.max_overlap, -gap);
    } else if (touched) {
      break;
    }
  }
  c.restitution = (s.particles().velocity[1] - s.particles().velocity[0]).norm() / v;
  return c;
}

}  // namespace

TEST(HertzMindlin, HeadOnImpactMatchesHertzTheory) {
  const Material m = quartz();
  const double r = 1e-3, v = 1.0;
  const double E = 2.0 * m.shear_modulus * (1.0 + m.poisson_ratio);
  const double E_star = E / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
  const double R_star = 0.5 * r;
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double m_star = 0.5 * mass;
  // Hertz: t_c = 2.87 (m*^2/(R* E*^2 v))^(1/5), delta_max = (15 m* v^2/(16 E* sqrt(R*)))^(2/5).
  const double tc = 2.87 * std::pow(m_star * m_star / (R_star * E_star * E_star * v), 0.2);
  const double dmax = std::pow(15.0 * m_star * v * v / (16.0 * E_star * std::sqrt(R_star)), 0.4);
  const Collision c = collide(HertzMindlin{}, r, v, tc / 2000.0);
  // 1 %: the bound; the constant 2.87 itself is rounded (2.868), and the duration is
  // resolved to one step in 2000.
  EXPECT_NEAR(c.duration / tc, 1.0, 0.01);
  EXPECT_NEAR(c.max_overlap / dmax, 1.0, 0.01);
  // Undamped elastic impact: restitution 1 within 0.5 %.
  EXPECT_NEAR(c.restitution, 1.0, 0.005);
}

TEST(HertzMindlin, EnergyErrorConvergesAtSecondOrder) {
  // Restitution error 1 - e^2 is the relative energy error of the collision; halving the step
  // must divide it by about 4 (leapfrog is second order). Accept a factor > 3.
  const double r = 1e-3, v = 1.0, tc = 5.5e-6;
  const double e1 = std::abs(1.0 - std::pow(collide(HertzMindlin{}, r, v, tc / 50).restitution, 2));
  const double e2 = std::abs(1.0 - std::pow(collide(HertzMindlin{}, r, v, tc / 100).restitution, 2));
  ASSERT_GT(e1, 0.0);
  EXPECT_GT(e1 / e2, 3.0) << "e1 = " << e1 << ", e2 = " << e2;
}

TEST(LinearSpring, OscillationPeriodMatches) {
  // Contact lasts half a period of the two-body oscillator: pi sqrt(m*/K_n), K_n = k/2 (series).
  const Material m = quartz();
  const double r = 1e-3, mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double period = 2.0 * M_PI * std::sqrt(0.5 * mass / (0.5 * m.normal_stiffness));
  const Collision c = collide(LinearSpring{}, r, 0.5, period / 4000.0);
  // 0.5 %: the bound; the duration is resolved to 1/4000 of a period.
  EXPECT_NEAR(2.0 * c.duration / period, 1.0, 0.005);
  EXPECT_NEAR(c.restitution, 1.0, 0.005);
}

TEST(ContactLaw, CoulombSlipStartsExactlyAtTheLimit) {
  const Coefficients pc = LinearSpring::prepare({1e6, 2e6}, 1e-3);
  ContactKinematics k;
  k.normal = Vec3::UnitZ();
  k.overlap = 1e-5;  // F_n = 10 N
  k.relative_velocity = Vec3(0.01, 0, 0);
  k.mass_eff = 1e-3;
  k.friction = 0.4;  // limit 4 N
  Vec3 fs = Vec3::Zero();
  const double dt = 1e-6;  // increment k_s v dt = 0.02 N per step
  double slipped = 0.0;
  for (int step = 1; step <= 400; ++step) {
    const ContactResult r = resolve_contact<LinearSpring>(pc, k, dt, 0.0, fs);
    const double elastic = 2e6 * 0.01 * dt * step;
    // Step 200 reaches the limit exactly in exact arithmetic; round-off decides its side.
    if (step == 200) continue;
    if (elastic < 4.0) {
      EXPECT_NEAR(fs.norm(), elastic, 1e-9);  // sticking: |F_s| = k_s |U_s|
      EXPECT_EQ(r.slip_dissipation, 0.0);
    } else {
      EXPECT_NEAR(fs.norm(), 4.0, 1e-12);  // sliding: |F_s| = mu F_n exactly
      slipped += r.slip_dissipation;
    }
    EXPECT_LT(fs.x(), 0.0);  // opposes the sliding of B
  }
  // Dissipation once sliding (steps 201..400): mu F_n times the slip distance v dt per step;
  // 1e-12 J is far below one step's 4e-8 J.
  EXPECT_NEAR(slipped, 4.0 * 0.01 * dt * 200, 1e-12);
}

TEST(ContactLaw, RigidRotationKeepsShearMagnitude) {
  const Coefficients pc = HertzMindlin::prepare({28e9, 0.25}, 1e-3);
  ContactKinematics k;
  k.normal = Vec3::UnitZ();
  k.overlap = 1e-6;
  k.relative_velocity = Vec3::Zero();
  k.mass_eff = 1e-5;
  k.friction = 10.0;
  Vec3 fs(0.3, -0.2, 0.0);
  const double before = fs.norm();
  // Rotate the pair rigidly by 30 degrees about y, in steps, with the history rotated along.
  for (int s = 1; s <= 30; ++s) {
    const double a = M_PI / 180.0 * s;
    k.normal = Vec3(std::sin(a), 0.0, std::cos(a));
    resolve_contact<HertzMindlin>(pc, k, 1e-8, 0.0, fs);
    EXPECT_NEAR(fs.norm(), before, 1e-12 * before);
    EXPECT_NEAR(fs.dot(k.normal), 0.0, 1e-12);
  }
}

TEST(ContactLaw, RollingSphereLosesNoEnergy) {
  // A sphere rolling without slip on a frictional plane under gravity, no damping, starting at
  // its equilibrium overlap U = m g / K_n: the contact point does not slide, so kinetic energy
  // stays constant and nothing is dissipated.
  Material m = quartz();
  KernelSettings s = undamped(1e-7);
  s.track_energy = true;
  s.gravity = Vec3(0, 0, -9.81);
  System sys({m, m}, LinearSpring{}, s);
  const double r = 1e-3;
  const double mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
  sys.add_particle(Vec3(0, 0, r - mass * 9.81 / LinearSpring::pair(m, m).kn), r, 0);
  PlaneWall w;
  w.material = 1;
  sys.walls().planes.push_back(w);
  sys.update_time_step();
  const double v = 0.1;
  sys.particles().velocity[0] = Vec3(v, 0, 0);
  sys.particles().angular_velocity[0] = Vec3(0, v / r, 0);  // rolling: v = omega r
  sys.compute_forces();
  const double ek0 = sys.kinetic_energy();
  for (int k = 0; k < 20000; ++k) sys.step();
  // Tolerance 1e-9: only round-off in the equilibrium overlap remains.
  EXPECT_NEAR(sys.kinetic_energy() / ek0, 1.0, 1e-9);
  EXPECT_EQ(sys.energy().slip_dissipated, 0.0);
  EXPECT_NEAR(sys.particles().position[0].x(), v * sys.time(), 1e-3 * v * sys.time());
}

TEST(HertzMindlin, PreparedCoefficientsReproduceThePfcFormulas) {
  // k_s = 2 (G^2 3 (1-nu) R~)^(1/3) / (2-nu) |F_n|^(1/3), F_n = 2G sqrt(2R~)/(3(1-nu)) U^(3/2),
  // tangent k_n = 1.5 F_n / U, evaluated directly against the one-square-root form.
  const double G = 28e9, nu = 0.25, R = 7e-4, U = 3e-6;
  const NormalResponse r = HertzMindlin::respond(HertzMindlin::prepare({G, nu}, R), U);
  const double F = 2.0 * G * std::sqrt(2.0 * R) / (3.0 * (1.0 - nu)) * std::pow(U, 1.5);
  EXPECT_NEAR(r.force / F, 1.0, 1e-14);
  EXPECT_NEAR(r.tangent_stiffness / (1.5 * F / U), 1.0, 1e-14);
  EXPECT_NEAR(r.shear_stiffness / (2.0 * std::cbrt(G * G * 3.0 * (1.0 - nu) * R) / (2.0 - nu) * std::cbrt(F)), 1.0, 1e-14);
}
