// Inflated cylinder with fixed ends (issue "FE membrane", inflation acceptance): a sleeve of
// radius R with its rings held axially (lambda_z = 1) inflates, and equilibrium of the hoop force
// with a follower pressure gives p = (mu H / R)(1 - lambda^-4) (S_theta = mu (1 - C33/lambda^2),
// C33 = lambda^-2). The discrete sleeve is an n-gon prism; a regular one would give
// p/p_exact = 1/cos(pi/n), and the alternating diagonals (nodes of 4 and 8 triangles, so unequal
// shares of the pressure) add a ripple of the same order. Measured (mean node radius):
// p/p_exact - 1 = 1.81e-3 (n = 64), 4.51e-4 (n = 128) at lambda = 1.1; 1.15e-3, 2.86e-4 at 1.5:
// second order in 1/n, inside the 0.5 % acceptance.
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "membrane_fe/membrane.h"
#include "membrane_fe/quasi_static_solver.h"
#include "membrane_fe/sleeve.h"
#include "tests/unit/sleeve_fixtures.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double mu = 0.467e6;  // [Pa]
constexpr double H = 0.3e-3;    // [m]
constexpr double R = 0.019;     // [m]

double cylinder_pressure(double lambda) { return mu * H / R * (1.0 - std::pow(lambda, -4.0)); }

// A short sleeve of `around` segments (4 rows along, the state being uniform along the axis),
// rings held axially, rigid rotation about z and translation removed by holding y of the ring
// nodes at angle 0 and x of those at angle pi/2 (the uniform solution leaves them there).
std::unique_ptr<Membrane> make_inflation_sleeve(unsigned int around, PressureLoad load, double damping = 0.0) {
  SleeveGeometry g = sleeve_with_segments(R, 0.0, around);
  g.length = 4.0 * g.element_size;
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  MembraneParameters p;
  p.young_modulus = 3.0 * mu;
  p.thickness = H;
  p.wrinkling = Wrinkling::none;
  p.pressure_load = load;
  p.damping = damping;
  auto m = std::make_unique<Membrane>(tria, p);
  EXPECT_EQ(m->ring_nodes(0).size(), around);
  for (unsigned int ring = 0; ring < 2; ++ring)
    for (const unsigned int n : m->ring_nodes(ring)) {
      m->constrain(n, 2);
      const dealii::Point<3>& X = m->reference_positions()[n];
      if (std::abs(X[1]) < 1e-12 * R && X[0] > 0.0) m->constrain(n, 1);
      if (std::abs(X[0]) < 1e-12 * R && X[1] > 0.0) m->constrain(n, 0);
    }
  return m;
}

// Mean hoop stretch: mean node radius over R (all nodes lie on one circle in the uniform state).
double hoop_stretch(const Membrane& m) {
  double sum = 0.0;
  for (const auto& x : m.positions()) sum += std::hypot(x[0], x[1]);
  return sum / m.n_nodes() / R;
}

// Quasi-static inflation to the pressure of the closed form at lambda_target, in load steps;
// returns the hoop stretch reached.
double implicit_inflation(Membrane& m, double lambda_target) {
  const double p = cylinder_pressure(lambda_target);
  m.set_pressure([p](double t) { return -p * t; });  // inflation: negative outside-minus-inside
  QuasiStaticSolver solver(m);
  for (int k = 1; k <= 5; ++k) solver.solve(0.2 * k);
  return hoop_stretch(m);
}

// Relative pressure error at the reached stretch: applied pressure against the closed form.
double pressure_error(double lambda_reached, double lambda_target) {
  return cylinder_pressure(lambda_target) / cylinder_pressure(lambda_reached) - 1.0;
}

}  // namespace

TEST(Inflation, ImplicitFollowerPressureMatchesTheClosedForm) {
  for (const double lambda : {1.1, 1.5}) {
    double coarse_error = 0.0;
    for (const unsigned int around : {64u, 128u}) {
      auto m = make_inflation_sleeve(around, PressureLoad::follower);
      const double reached = implicit_inflation(*m, lambda);
      const double error = pressure_error(reached, lambda);
      std::printf("[ measured ] implicit, lambda %.2f, n %u: lambda reached %.6f, p/p_exact - 1 = %.3g\n", lambda,
                  around, reached, error);
      EXPECT_GT(error, 0.0) << "lambda " << lambda << ", n " << around;
      EXPECT_LT(error, 0.005) << "lambda " << lambda << ", n " << around;
      // Node radii ripple about the mean by the discretisation error only.
      for (const auto& x : m->positions()) EXPECT_NEAR(std::hypot(x[0], x[1]) / R / reached, 1.0, 0.005);
      if (around == 128) {
        // Second-order convergence: halving h quarters the error (measured ratio 4.00).
        EXPECT_NEAR(coarse_error / error, 4.0, 0.2) << "lambda " << lambda;
      }
      coarse_error = error;
    }
  }
}

TEST(Inflation, DeadLoadDiffersMeasurably) {
  // A dead pressure acts on the reference area and direction: p R = lambda S H, so the same
  // pressure stretches the sleeve less, p = lambda (mu H/R)(1 - lambda^-4): 1.28 instead of 1.5.
  auto follower = make_inflation_sleeve(64, PressureLoad::follower);
  auto dead = make_inflation_sleeve(64, PressureLoad::dead);
  const double lambda_follower = implicit_inflation(*follower, 1.5);
  const double lambda_dead = implicit_inflation(*dead, 1.5);
  std::printf("[ measured ] p = %.4g Pa: follower lambda %.5f, dead lambda %.5f\n", cylinder_pressure(1.5),
              lambda_follower, lambda_dead);
  EXPECT_GT(lambda_follower - lambda_dead, 0.05);
  const double p = cylinder_pressure(1.5);
  // Within the discretisation error at n = 64 (measured 0.26 %).
  EXPECT_NEAR(lambda_dead * cylinder_pressure(lambda_dead) / p, 1.0, 0.005);
}

TEST(Inflation, ExplicitWithDampingReachesTheImplicitEquilibrium) {
  // Radial motion rho H R lambda'' = lambda (p - S(lambda) H/R) linearises to the breathing
  // frequency omega = sqrt(4 mu/rho)/(R lambda^2); damping alpha = 2 omega is critical for it at
  // the target stretch. The pressure ramps up over 20/omega0 (a sudden load would overshoot, the
  // cylinder's pressure saturating at mu H/R) and then holds for 40 damping times, after which the
  // remaining transient e^-40 is negligible against the tolerance.
  const double omega0 = std::sqrt(4.0 * mu / 1000.0) / R;
  for (const double lambda : {1.1, 1.5}) {
    auto implicit = make_inflation_sleeve(64, PressureLoad::follower);
    const double reference = implicit_inflation(*implicit, lambda);
    const double omega = omega0 / (lambda * lambda);
    auto m = make_inflation_sleeve(64, PressureLoad::follower, 2.0 * omega);
    const double p = cylinder_pressure(lambda), ramp = 20.0 / omega0;
    m->set_pressure([p, ramp](double t) { return -p * std::min(1.0, t / ramp); });
    const double dt = 0.5 * m->stable_time_step();
    double t = 0.0;
    while (t < ramp + 40.0 / omega) {
      m->step(t, dt);
      t += dt;
    }
    const double reached = hoop_stretch(*m);
    std::printf("[ measured ] explicit, lambda %.2f, n 64, %.0f steps of %.3g s: lambda %.8f (implicit %.8f)\n",
                lambda, t / dt, dt, reached, reference);
    EXPECT_NEAR(reached / reference, 1.0, 1e-6) << "lambda " << lambda;
    EXPECT_LT(pressure_error(reached, lambda), 0.005) << "lambda " << lambda;
  }
}
