// Inflation of a spherical neo-Hookean balloon (issue "FE membrane", limit point acceptance):
// under volume control the quasi-static solve follows p = (2 mu H / R)(lambda^-1 - lambda^-7)
// through its maximum at lambda = 7^(1/6) = 1.383, which no pressure-controlled solve can pass.
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "membrane_fe/balloon.h"
#include "membrane_fe/membrane.h"
#include "membrane_fe/quasi_static_solver.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double mu = 0.467e6;  // [Pa]
constexpr double H = 0.3e-3;    // [m]
constexpr double R = 0.01;      // [m]

// Inflation pressure of the thin neo-Hookean sphere at stretch lambda [Pa].
double closed_form_pressure(double lambda) {
  return 2.0 * mu * H / R * (1.0 / lambda - std::pow(lambda, -7.0));
}

MembraneParameters balloon_membrane() {
  MembraneParameters p;
  p.young_modulus = 3.0 * mu;
  p.thickness = H;
  // Equibiaxial tension everywhere: no wrinkling; the elastic law also gives Newton a regular
  // tangent at the unstressed start (a tension-field point there is slack).
  p.wrinkling = Wrinkling::none;
  return p;
}

struct InflationCurve {
  std::vector<double> stretch, pressure;  // pressure as inflation (inside minus outside) [Pa]
  double worst_error = 0.0;               // largest |p / p_exact - 1|
  double radius_spread = 0.0;             // largest (r_max - r_min) / r_mean of the nodes
};

// Volume-controlled inflation from lambda = `from` to `to` in steps of `step`; each solve starts
// from the previous one scaled to the new stretch. lambda is (V / V0)^(1/3) with V0 the volume of
// the reference polyhedron.
InflationCurve inflate(double element_size, double from, double to, double step) {
  dealii::Triangulation<2, 3> tria;
  make_balloon(tria, R, element_size);
  Membrane m(tria, balloon_membrane());
  for (const auto& [node, component] : balloon_rigid_body_constraints()) m.constrain(node, component);
  QuasiStaticSolver solver(m);
  const double v0 = m.enclosed_volume();
  InflationCurve curve;
  double lambda_previous = 1.0, pressure = -closed_form_pressure(from);
  for (double lambda = from; lambda <= to + 1e-12; lambda += step) {
    std::vector<dealii::Point<3>> guess = m.positions();
    for (auto& x : guess) x *= lambda / lambda_previous;
    m.set_positions(guess);
    const QuasiStaticResult result = solver.solve_at_volume(v0 * lambda * lambda * lambda, pressure);
    EXPECT_NEAR(result.volume / (v0 * lambda * lambda * lambda), 1.0, 1e-9);
    pressure = result.pressure;
    curve.stretch.push_back(lambda);
    curve.pressure.push_back(-pressure);
    curve.worst_error = std::max(curve.worst_error, std::abs(-pressure / closed_form_pressure(lambda) - 1.0));
    double r_min = 1e30, r_max = 0.0, r_sum = 0.0;
    for (const auto& x : m.positions()) {
      r_min = std::min(r_min, x.norm());
      r_max = std::max(r_max, x.norm());
      r_sum += x.norm();
    }
    curve.radius_spread = std::max(curve.radius_spread, (r_max - r_min) / (r_sum / m.n_nodes()));
    lambda_previous = lambda;
  }
  return curve;
}

}  // namespace

TEST(Balloon, GeodesicSphereIsClosedAndOrientedOutward) {
  dealii::Triangulation<2, 3> tria;
  make_balloon(tria, R, 2e-3);
  Membrane m(tria, balloon_membrane());
  EXPECT_EQ(m.triangles().size(), 20u * 4u * 4u * 4u);  // three subdivisions for 2 mm
  EXPECT_TRUE(m.hinges().empty());
  for (unsigned int t = 0; t < m.triangles().size(); ++t) {
    const TriangleNodes x = m.triangle_positions(t);
    const Eigen::Vector3d n = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0));
    EXPECT_GT(n.dot(x.rowwise().mean()), 0.0) << "triangle " << t;
  }
  for (const auto& x : m.positions()) EXPECT_NEAR(x.norm(), R, 1e-15);
  const auto rigid = balloon_rigid_body_constraints();
  ASSERT_EQ(rigid.size(), 6u);
  for (const auto& [node, component] : rigid) EXPECT_NEAR(m.positions()[node][component], 0.0, 1e-18);
  // The inscribed polyhedron holds a little less than the sphere, by O(h^2/R^2).
  const double sphere = 4.0 / 3.0 * M_PI * R * R * R;
  EXPECT_LT(m.enclosed_volume(), sphere);
  EXPECT_GT(m.enclosed_volume(), 0.97 * sphere);
  EXPECT_THROW(make_balloon(tria, -1.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(make_balloon(tria, R, 0.0), std::invalid_argument);
  EXPECT_THROW(make_balloon(tria, R, 1e-9 * R), std::invalid_argument);
}

TEST(Balloon, VolumeControlPassesTheLimitPoint) {
  // lambda from 1.05 to 2.0 on two meshes (1280 and 5120 triangles). The polyhedral balloon errs
  // in pressure by O(h^2/R^2): the measured worst errors (3.9e-3 and 9.7e-4) fall by 4 with the
  // halved element size. The peak, located by a parabola through the largest sample and its
  // neighbours (steps 0.025: the parabola's own error is O(step^2) in lambda), sits at 7^(1/6)
  // within 1 % with the closed-form peak pressure within the mesh error.
  const double lambda_peak = std::pow(7.0, 1.0 / 6.0);
  double previous_error = 0.0;
  for (const double element_size : {2e-3, 1e-3}) {
    const InflationCurve c = inflate(element_size, 1.05, 2.0, 0.025);
    const auto top = std::max_element(c.pressure.begin(), c.pressure.end()) - c.pressure.begin();
    ASSERT_GT(top, 0);
    ASSERT_LT(static_cast<std::size_t>(top) + 1, c.pressure.size());
    const double h = c.stretch[top + 1] - c.stretch[top];
    const double pm = c.pressure[top - 1], p0 = c.pressure[top], pp = c.pressure[top + 1];
    const double offset = 0.5 * h * (pm - pp) / (pm - 2.0 * p0 + pp);
    const double lambda_max = c.stretch[top] + offset;
    const double p_max = p0 - 0.25 * (pm - pp) * offset / h;
    std::printf("[ measured ] element size %.0e m: worst |p/p_exact - 1| %.3g, peak at lambda %.4f "
                "(exact %.4f), p_max / exact - 1 = %.3g, radius spread %.2g\n",
                element_size, c.worst_error, lambda_max, lambda_peak, p_max / closed_form_pressure(lambda_peak) - 1.0,
                c.radius_spread);
    EXPECT_NEAR(lambda_max / lambda_peak, 1.0, 0.01);
    EXPECT_NEAR(p_max / closed_form_pressure(lambda_peak), 1.0, 1.5 * c.worst_error);
    // Past the peak the pressure falls while the volume grows: the limit point was passed.
    EXPECT_LT(c.pressure.back(), 0.9 * p0);
    for (std::size_t k = top + 1; k < c.pressure.size(); ++k) EXPECT_LT(c.pressure[k], c.pressure[k - 1]);
    EXPECT_LT(c.worst_error, 0.01);
    EXPECT_LT(c.radius_spread, 0.02);  // it stays a sphere about the origin
    if (previous_error > 0.0) {
      EXPECT_LT(c.worst_error, 0.4 * previous_error);
    }
    previous_error = c.worst_error;
  }
}

TEST(Balloon, PressureControlCannotPassTheLimitPoint) {
  // 2 % above the peak pressure there is no equilibrium: Newton under pressure control fails
  // (it diverges or stalls), while 2 % below it converges.
  dealii::Triangulation<2, 3> tria;
  make_balloon(tria, R, 2e-3);
  const double p_peak = closed_form_pressure(std::pow(7.0, 1.0 / 6.0));
  {
    Membrane m(tria, balloon_membrane());
    for (const auto& [node, component] : balloon_rigid_body_constraints()) m.constrain(node, component);
    m.set_pressure([p_peak](double) { return -0.98 * p_peak; });
    QuasiStaticSettings settings;
    settings.max_iterations = 100;
    QuasiStaticSolver solver(m, settings);
    EXPECT_NO_THROW(solver.solve(0.0));
  }
  Membrane m(tria, balloon_membrane());
  for (const auto& [node, component] : balloon_rigid_body_constraints()) m.constrain(node, component);
  m.set_pressure([p_peak](double) { return -1.02 * p_peak; });
  QuasiStaticSolver solver(m);
  EXPECT_THROW(solver.solve(0.0), std::runtime_error);
}
