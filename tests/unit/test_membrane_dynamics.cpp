// Explicit membrane dynamics (issue "FE membrane"): lumped mass, external forces, prescribed ring
// motion, energy conservation of the undamped central difference, stable step, volume rate.
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <omp.h>

#include "membrane_fe/membrane.h"
#include "membrane_fe/sleeve.h"
#include "tests/unit/sleeve_fixtures.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double mu = 0.467e6;  // [Pa]
constexpr double H = 0.3e-3;    // [m]
constexpr double R = 0.019;     // [m]
constexpr double rho = 1000.0;  // [kg/m^3]

SleeveGeometry small_sleeve() { return sleeve_with_segments(R, 2.0 * R, 32); }

std::unique_ptr<Membrane> make_membrane(Wrinkling wrinkling = Wrinkling::none, double damping = 0.0) {
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, small_sleeve());
  MembraneParameters p;
  p.young_modulus = 3.0 * mu;
  p.thickness = H;
  p.density = rho;
  p.wrinkling = wrinkling;
  p.damping = damping;
  return std::make_unique<Membrane>(tria, p);
}

// Largest drift of kinetic + elastic - pressure work over an undamped run of `duration` from rest
// under a suddenly applied inflation pressure, both rings clamped; relative to the largest
// elastic energy. Also returns the largest gap between the accumulated pressure work and
// -p (V - V0), which it equals for a constant pressure on a surface with fixed rings.
struct EnergyDrift {
  double energy, work_vs_volume;
};

EnergyDrift energy_drift(double dt, double duration) {
  auto m = make_membrane();
  m->clamp_ring(0);
  m->clamp_ring(1);
  const double p = -2.0e3;  // inflation [Pa]
  m->set_pressure([p](double) { return p; });
  const double v0 = m->enclosed_volume();
  double e0 = 0.0, drift = 0.0, work_gap = 0.0, elastic_max = 0.0;
  const unsigned int steps = static_cast<unsigned int>(std::lround(duration / dt));
  for (unsigned int k = 0; k < steps; ++k) {
    const double volume = m->enclosed_volume();  // at the positions of this step's forces
    m->step(k * dt, dt);
    const MembraneEnergy& e = m->energy();
    const double total = e.kinetic + e.elastic - e.pressure_work;
    if (k == 0) e0 = total;
    drift = std::max(drift, std::abs(total - e0));
    work_gap = std::max(work_gap, std::abs(e.pressure_work + p * (volume - v0)));
    elastic_max = std::max(elastic_max, e.elastic);
  }
  return {drift / elastic_max, work_gap / elastic_max};
}

}  // namespace

TEST(MembraneDynamics, LumpedMassIsTheSleeveMass) {
  auto m = make_membrane();
  double total = 0.0;
  for (const double mass : m->nodal_masses()) total += mass;
  // The polygonal sleeve: perimeter 2 n R sin(pi/n) instead of 2 pi R, exact to round-off.
  const SleeveGeometry g = small_sleeve();
  const double area = 2.0 * 32.0 * R * std::sin(M_PI / 32.0) * g.length;
  EXPECT_NEAR(total / (rho * H * area), 1.0, 1e-12);
}

TEST(MembraneDynamics, ExternalForceAcceleratesAFreeNode) {
  auto m = make_membrane();
  const unsigned int node = m->n_nodes() / 2;
  const dealii::Tensor<1, 3> f({0.1, -0.2, 0.05});
  m->add_external_force(node, f);
  const double dt = 1e-6;
  m->step(0.0, dt);
  // From rest in the stress-free state the only force is f: v = dt f/m.
  const dealii::Tensor<1, 3> expected = dt / m->nodal_masses()[node] * f;
  EXPECT_LT((m->velocities()[node] - expected).norm(), 1e-12 * expected.norm());
  // External forces act for one step.
  for (const auto& fe : m->external_forces()) EXPECT_EQ(fe.norm(), 0.0);
  EXPECT_THROW(m->add_external_force(m->n_nodes(), f), std::invalid_argument);
}

TEST(MembraneDynamics, ClampedRingsFollowTheirPrescribedVelocity) {
  auto m = make_membrane(Wrinkling::tension_field, 2000.0);
  m->clamp_ring(0);
  m->clamp_ring(1);
  const dealii::Tensor<1, 3> v({0.0, 0.0, -0.05});
  m->set_ring_velocity(1, v);
  const double dt = 0.5 * m->stable_time_step();
  for (int k = 0; k < 200; ++k) m->step(k * dt, dt);
  for (const unsigned int n : m->ring_nodes(1))
    EXPECT_LT((m->positions()[n] - m->reference_positions()[n] - 200 * dt * v).norm(), 1e-15);
  for (const unsigned int n : m->ring_nodes(0)) EXPECT_EQ((m->positions()[n] - m->reference_positions()[n]).norm(), 0.0);
  EXPECT_THROW(m->ring_nodes(2), std::invalid_argument);
  EXPECT_THROW(m->constrain(0, 3), std::invalid_argument);
}

TEST(MembraneDynamics, UndampedEnergyIsConservedToSecondOrder) {
  // Over one breathing period 2 pi R/sqrt(4 mu/rho) the energy error of the central difference
  // (with on-step kinetic energy and trapezoidal work) is O(dt^2): halving dt quarters it
  // (measured ratios ~4), and it is small against the elastic energy.
  auto probe = make_membrane();
  const double dt_stable = probe->stable_time_step();
  const double period = 2.0 * M_PI * R / std::sqrt(4.0 * mu / rho);
  const EnergyDrift coarse = energy_drift(0.4 * dt_stable, period);
  const EnergyDrift fine = energy_drift(0.2 * dt_stable, period);
  std::printf("[ measured ] dt_stable %.4g s; energy drift %.3g (dt = 0.4 dt_stable), %.3g (0.2); "
              "work - (-p dV) %.3g, %.3g\n",
              dt_stable, coarse.energy, fine.energy, coarse.work_vs_volume, fine.work_vs_volume);
  EXPECT_LT(coarse.energy, 1e-2);
  EXPECT_NEAR(coarse.energy / fine.energy, 4.0, 0.6);
  // The trapezoidal pressure work matches -p dV to the same order.
  EXPECT_LT(coarse.work_vs_volume, 1e-2);
  EXPECT_NEAR(coarse.work_vs_volume / fine.work_vs_volume, 4.0, 0.6);
}

TEST(MembraneDynamics, StableStepBoundsTheCentralDifference) {
  // At 0.95 of the estimated stable step an undamped sleeve under pressure stays bounded for
  // many periods of its highest mode (energy drift as in the conservation test); at 1.6 times the
  // estimate the highest mode grows without bound. The estimate is the Irons-Flanagan element
  // bound, so the true limit lies above it but below the element's own limit.
  auto m = make_membrane();
  const double dt = m->stable_time_step();
  EXPECT_GT(dt, 0.0);
  m->clamp_ring(0);
  m->clamp_ring(1);
  m->set_pressure([](double) { return -2.0e3; });
  double e0 = 0.0;
  for (int k = 0; k < 2000; ++k) {
    m->step(k * 0.95 * dt, 0.95 * dt);
    const MembraneEnergy& e = m->energy();
    if (k == 0) e0 = e.kinetic + e.elastic - e.pressure_work;
  }
  const MembraneEnergy& e = m->energy();
  EXPECT_LT(std::abs(e.kinetic + e.elastic - e.pressure_work - e0), 0.05 * e.elastic);

  auto unstable = make_membrane();
  unstable->clamp_ring(0);
  unstable->clamp_ring(1);
  unstable->set_pressure([](double) { return -2.0e3; });
  bool blew_up = false;
  try {
    for (int k = 0; k < 2000 && !blew_up; ++k) {
      unstable->step(k * 1.6 * dt, 1.6 * dt);
      blew_up = !(unstable->energy().kinetic < 1e3 * std::max(e.elastic, 1e-12));
    }
  } catch (const std::runtime_error&) {
    blew_up = true;  // a triangle collapsed
  }
  EXPECT_TRUE(blew_up);
}

// A tension-field sleeve crumpled to 0.6 of its height and 0.6 of its radius (every triangle
// slack at 0.36 of its area) has the stable step of its reference state: it carries nothing, and
// pulled taut again it is about as stiff as at the reference (the elastic law at the crumpled
// shape would say 1/0.36^2 = 7.7 times stiffer). Inflated from there at 0.95 of that step it
// passes back through the wrinkled into the taut states without the central difference
// growing: the kinetic energy stays within the pressure work done on it.
TEST(MembraneDynamics, CrumpledSleeveKeepsTheStableStepOfItsTautStates) {
  auto m = make_membrane(Wrinkling::tension_field, 200.0);
  const double dt_reference = m->stable_time_step();
  std::vector<dealii::Point<3>> crumpled = m->reference_positions();
  for (auto& x : crumpled) x = dealii::Point<3>(0.6 * x[0], 0.6 * x[1], 0.6 * x[2]);
  m->set_positions(crumpled);
  EXPECT_NEAR(m->stable_time_step() / dt_reference, 1.0, 1e-12);
  m->clamp_ring(0);
  m->clamp_ring(1);
  m->set_pressure([](double) { return -2.0e3; });  // inflation [Pa]
  const double dt = 0.95 * dt_reference;
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k) {
    m->step(k * dt, dt);
    const MembraneEnergy& e = m->energy();
    ASSERT_TRUE(std::isfinite(e.kinetic)) << "step " << k;
    if (e.pressure_work > 0.0) worst = std::max(worst, e.kinetic / e.pressure_work);
  }
  // The first step reads 1.11: its on-step kinetic energy against the trapezoidal work of a
  // suddenly applied pressure. An unstable step would grow without bound.
  EXPECT_LT(worst, 1.2);
  // It did inflate past the crumpled radius and pull taut: the largest radius exceeds R.
  double r_max = 0.0;
  for (const auto& x : m->positions()) r_max = std::max(r_max, std::hypot(x[0], x[1]));
  EXPECT_GT(r_max, R);
  std::printf("[ measured ] crumpled sleeve: largest kinetic / pressure work %.3g, largest radius %.4g R\n", worst,
              r_max / R);
}

TEST(MembraneDynamics, VolumeRateIsTheDerivativeOfTheVolume) {
  auto m = make_membrane();
  // A smooth non-rigid velocity field, and the centred difference of the volume along it
  // (step 1e-6 R: truncation ~1e-12, round-off ~1e-10 relative).
  std::vector<dealii::Tensor<1, 3>> v(m->n_nodes());
  for (unsigned int n = 0; n < m->n_nodes(); ++n) {
    const dealii::Point<3>& x = m->positions()[n];
    v[n] = dealii::Tensor<1, 3>({x[0] * (1.0 + x[2] / R), 0.5 * x[1], 0.2 * x[0] - 0.1 * x[2]});
  }
  m->set_velocities(v);
  const double rate = m->volume_rate();
  const double delta = 1e-6;
  std::vector<dealii::Point<3>> plus = m->positions(), minus = m->positions();
  for (unsigned int n = 0; n < m->n_nodes(); ++n) {
    plus[n] += delta * v[n];
    minus[n] -= delta * v[n];
  }
  const SurfaceMesh mesh{m->positions(), m->triangles(), {m->ring_nodes(0), m->ring_nodes(1)}};
  const double fd = (enclosed_volume(plus, mesh.triangles, mesh.rings) - enclosed_volume(minus, mesh.triangles, mesh.rings)) /
                    (2.0 * delta);
  EXPECT_NEAR(rate / fd, 1.0, 1e-8);
  // Rigid motion (rotation about an axis plus translation) leaves the volume unchanged.
  const dealii::Tensor<1, 3> omega({0.3, -1.0, 2.0}), shift({1.0, 2.0, -0.5});
  for (unsigned int n = 0; n < m->n_nodes(); ++n)
    v[n] = dealii::cross_product_3d(omega, dealii::Tensor<1, 3>(m->positions()[n])) + shift;
  m->set_velocities(v);
  EXPECT_NEAR(m->volume_rate(), 0.0, 1e-12 * m->enclosed_volume() * omega.norm());
}

TEST(MembraneGuard, FoldedTriangleIsCountedAsInverted) {
  // The stability guard of a coupled run stops on inverted triangles: a node pushed through the
  // opposite side of its triangles flips their normals against the reference normals.
  auto m = make_membrane();
  m->compute_forces(0.0);
  EXPECT_EQ(m->inverted_triangles(), 0u);
  // Move node 0 of triangle 0 past the opposite edge in the triangle's own plane: that triangle
  // (and neighbours sharing the node) fold over.
  const auto& tri = m->triangles()[0];
  auto x = m->positions();
  const auto mid = 0.5 * (x[tri[1]] + x[tri[2]]);
  x[tri[0]] = mid + 0.7 * (mid - x[tri[0]]);
  m->set_positions(x);
  m->compute_forces(0.0);
  EXPECT_GE(m->inverted_triangles(), 1u);
  // A checkpoint of the state restores the count with everything else.
  const MembraneRunState s = m->state();
  auto fresh = make_membrane();
  fresh->set_state(s);
  EXPECT_EQ(fresh->inverted_triangles(), m->inverted_triangles());
  EXPECT_EQ(fresh->positions()[tri[0]], m->positions()[tri[0]]);
}

TEST(MembraneThreads, ElementForcesDoNotDependOnTheThreadCount) {
  // Above 512 triangles the element forces run on all threads and each node gathers its corners
  // in triangle order, the order of the serial sweep: the nodal forces, the elastic energy and
  // the area and fold counts must come out bit for bit the same on one thread and on two.
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, sleeve_with_segments(R, 4.0 * R, 64));
  MembraneParameters p;
  p.young_modulus = 3.0 * mu;
  p.thickness = H;
  p.density = rho;
  p.wrinkling = Wrinkling::tension_field;
  Membrane m(tria, p);
  ASSERT_GT(m.triangles().size(), 512u);
  m.set_pressure([](double) { return 1.0e4; });
  // A deformed state, stretched here and crumpled there, so that taut, wrinkled and slack
  // triangles all occur: each node moved by a smooth field plus a node-dependent jitter.
  auto x = m.positions();
  for (unsigned int n = 0; n < x.size(); ++n) {
    const double jitter = 2e-4 * std::sin(12.9898 * n) * std::cos(78.233 * n);
    x[n][0] *= 1.0 + 0.05 * std::sin(x[n][2] / R) + jitter / R;
    x[n][1] *= 1.0 + 0.05 * std::sin(x[n][2] / R) - jitter / R;
    x[n][2] *= 1.0 - 0.1 * std::cos(3.0 * x[n][0] / R);
  }
  m.set_positions(x);
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
  m.compute_forces(0.0);
  const auto serial_forces = m.forces();
  const double serial_elastic = m.energy().elastic, serial_ratio = m.min_area_ratio();
  omp_set_num_threads(2);
  m.compute_forces(0.0);
  omp_set_num_threads(threads_before);
  for (unsigned int n = 0; n < serial_forces.size(); ++n)
    for (unsigned int c = 0; c < 3; ++c) ASSERT_EQ(m.forces()[n][c], serial_forces[n][c]) << "node " << n;
  EXPECT_EQ(m.energy().elastic, serial_elastic);
  EXPECT_EQ(m.min_area_ratio(), serial_ratio);
  EXPECT_GT(serial_elastic, 0.0);  // the state is deformed, so the comparison is not of zeros
}
