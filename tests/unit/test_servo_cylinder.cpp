// The rigid cylinder servo-controlled to the cell pressure (coupling/servo_cylinder.h) against
// closed forms. Twelve fixed grains on a ring touch the cylinder from inside, so the specimen is
// a set of linear springs and the wall's equilibrium radius and its lag are exact.
#include <gtest/gtest.h>

#include <cmath>

#include "coupling/servo_cylinder.h"
#include "dem/system.h"
#include "dem/walls.h"

using namespace demfe;

namespace {

constexpr int kGrains = 12;
constexpr double kRadius = 1e-3;       // grain radius r [m]
constexpr double kRing = 4e-3;         // ring radius rho of the grain centres [m]
constexpr double kHeight = 3e-3;       // distance between the platens H [m]
constexpr double kStiffness = 1e6;     // grain and wall normal stiffness [N/m]; in series 5e5
constexpr double kSigma3 = 1e5;        // cell pressure [Pa]
constexpr double kDt = 1e-7;           // fixed step [s]

struct Ring {
  dem::System system;
  explicit Ring(double initial_radius)
      : system({grain(), grain()}, dem::LinearSpring{}, settings()) {
    for (int k = 0; k < kGrains; ++k) {
      const double phi = 2.0 * M_PI * k / kGrains;
      const auto i = system.add_particle(dem::Vec3(kRing * std::cos(phi), kRing * std::sin(phi), kRadius), kRadius, 0);
      system.particles().flags[i] |= dem::ParticleFlags::fixed;
    }
    dem::make_cylinder_container(system.walls(), 0.0, kHeight, initial_radius, 1);
  }
  static dem::Material grain() {
    dem::Material m;
    m.normal_stiffness = m.shear_stiffness = kStiffness;
    m.friction = 0.0;
    return m;
  }
  static dem::KernelSettings settings() {
    dem::KernelSettings s;
    s.fixed_time_step = kDt;
    s.local_damping = 0.0;
    return s;
  }
  // One step: forces at the current radius, the servo's speed, the wall moves; then the ring
  // of grains grows by `ring_speed` dt (a dilating specimen).
  void step(coupling::ServoCylinderBoundary& servo, double ring_speed) {
    system.update_time_step_if_due();
    system.update_neighbours();
    system.compute_forces();
    servo.follow_platens(0.0, 0.0);
    system.move_walls();
    auto& p = system.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const dem::Vec3 radial(p.position[i].x(), p.position[i].y(), 0.0);
      p.position[i] += ring_speed * kDt * radial.normalized();
    }
  }
};

dem::ServoController servo_settings(double integral_steps) {
  dem::ServoController s;
  s.relaxation = 0.5;
  s.max_speed = 1.0;
  s.max_acceleration = 1e9;  // no acceleration cap: the closed forms are those of the gain alone
  s.integral_steps = integral_steps;
  return s;
}

}  // namespace

TEST(ServoCylinder, SettlesOnTheClosedFormRadius) {
  // Twelve springs of k = 5e5 N/m in series pressed by delta = rho + r - R give the wall stress
  // N k delta / (2 pi R H) = sigma3, so R = N k (rho + r) / (N k + 2 pi H sigma3).
  const double k = 0.5 * kStiffness;
  const double expected = kGrains * k * (kRing + kRadius) / (kGrains * k + 2.0 * M_PI * kHeight * kSigma3);
  for (const double integral_steps : {0.0, 1000.0}) {
    Ring ring(kRing + kRadius + 2e-6);  // 2 um clear of the grains: the servo closes in at full speed
    coupling::ServoCylinderBoundary servo(ring.system, 0, 0, 1, servo_settings(integral_steps));
    servo.set_cell_pressure([](double) { return kSigma3; });
    for (int n = 0; n < 20000; ++n) ring.step(servo, 0.0);
    // Round-off of the radius is 1e-16 m; 1e-12 relative is far below any physical scale.
    EXPECT_NEAR(servo.radius(), expected, 1e-12 * expected) << "integral steps " << integral_steps;
    EXPECT_NEAR(servo.measured_radial_stress(kHeight), kSigma3, 1e-6 * kSigma3);
    EXPECT_DOUBLE_EQ(servo.volume(), M_PI * servo.radius() * servo.radius() * kHeight);
  }
}

TEST(ServoCylinder, IntegralActionRemovesTheLagOfADilatingSpecimen) {
  // The ring grows at v = 0.1 m/s. The proportional servo follows at the same speed with the
  // constant error that sets it, sigma - sigma3 = v (N k) dt / (relaxation 2 pi R H) (here about
  // 1.3 % of sigma3); the PI servo's integral takes over that speed and the error goes to zero.
  const double v = 0.1, k = 0.5 * kStiffness;
  double lag_proportional = 0.0;
  for (const double integral_steps : {0.0, 1000.0}) {
    Ring ring(kRing + kRadius);
    coupling::ServoCylinderBoundary servo(ring.system, 0, 0, 1, servo_settings(integral_steps));
    servo.set_cell_pressure([](double) { return kSigma3; });
    for (int n = 0; n < 30000; ++n) ring.step(servo, v);  // 30 integral times: the PI loop has settled
    const double error = servo.measured_radial_stress(kHeight) - kSigma3;
    if (integral_steps == 0.0) {
      lag_proportional = error;
      const double expected = v * kGrains * k * kDt / (0.5 * 2.0 * M_PI * servo.radius() * kHeight);
      // Exact in steady state up to the wall moving v dt within the step (relative 1e-6).
      EXPECT_NEAR(error, expected, 1e-3 * expected);
      EXPECT_GT(error, 0.01 * kSigma3);
    } else {
      // The PI loop's slow root decays as (1 - 1/N_i)^n, e^-30 after 30 N_i steps. What remains
      // (measured 1.5e-4 of the lag) follows the gain G = relaxation 2 pi R H / (k dt) growing
      // with R; 2e-3 of the lag, 2.5 Pa, bounds it with margin and is far below any tolerance.
      EXPECT_LT(std::abs(error), 2e-3 * lag_proportional);
    }
  }
}
