// Rotation-free hinge bending of the membrane (issue "FE membrane", optional bending): angle
// gradient and stiffness against differences, the continuum energy of a rolled strip, invariance
// under rigid motion, and a pinched ring against the closed form of Timoshenko.
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <vector>

#include "membrane_fe/hinge_bending.h"
#include "membrane_fe/membrane.h"
#include "membrane_fe/quasi_static_solver.h"
#include "membrane_fe/sleeve.h"
#include "tests/unit/sleeve_fixtures.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double E = 1.4e6;   // [Pa]
constexpr double H = 0.3e-3;  // [m]
constexpr double D = E * H * H * H / 9.0;  // plate bending stiffness, nu = 1/2 [N m]

// A bent, non-symmetric hinge (a, b shared; c, d opposite).
HingeNodes sample_hinge() {
  HingeNodes x;
  x.col(0) << 0.0, 0.0, 0.0;
  x.col(1) << 1.1, 0.1, -0.05;
  x.col(2) << 0.4, 0.9, 0.3;
  x.col(3) << 0.6, -0.8, 0.45;
  return 1e-3 * x;
}

Eigen::Matrix3d rotation() {
  return Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -1.0, 0.6).normalized()).toRotationMatrix();
}

// A flat strip of nx x ny rectangles a x b in the plane z = 0, split along alternating diagonals
// and oriented counter-clockwise seen from +z.
struct Strip {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<std::array<unsigned int, 3>> triangles;
};

Strip make_strip(unsigned int nx, unsigned int ny, double a, double b) {
  Strip s;
  for (unsigned int j = 0; j <= ny; ++j)
    for (unsigned int i = 0; i <= nx; ++i) s.nodes.emplace_back(i * a, j * b, 0.0);
  auto id = [nx](unsigned int i, unsigned int j) { return j * (nx + 1) + i; };
  for (unsigned int j = 0; j < ny; ++j)
    for (unsigned int i = 0; i < nx; ++i) {
      const unsigned int p = id(i, j), q = id(i + 1, j), r = id(i + 1, j + 1), t = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        s.triangles.push_back({p, q, r});
        s.triangles.push_back({p, r, t});
      } else {
        s.triangles.push_back({p, q, t});
        s.triangles.push_back({q, r, t});
      }
    }
  return s;
}

double bending_energy(const std::vector<Hinge>& hinges, const std::vector<Eigen::Vector3d>& x) {
  double energy = 0.0;
  HingeForces f;
  for (const Hinge& h : hinges) {
    HingeNodes xh;
    for (int j = 0; j < 4; ++j) xh.col(j) = x[h.nodes[j]];
    energy += hinge_forces(h, xh, f);
  }
  return energy;
}

MembraneParameters bending_membrane() {
  MembraneParameters p;
  p.young_modulus = E;
  p.thickness = H;
  p.bending = Bending::discrete_hinge;
  p.wrinkling = Wrinkling::none;
  return p;
}

}  // namespace

TEST(HingeBending, AngleGradientMatchesCentralDifferences) {
  const HingeNodes x = sample_hinge();
  const HingeForces grad = dihedral_angle_gradient(x);
  // Central differences with step 1e-9 m on a 1 mm hinge: truncation ~1e-12, round-off ~1e-7
  // of the gradient scale 1/h ~ 1e3 per m.
  const double step = 1e-9;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 3; ++i) {
      HingeNodes plus = x, minus = x;
      plus(i, j) += step;
      minus(i, j) -= step;
      const double fd = (dihedral_angle(plus) - dihedral_angle(minus)) / (2.0 * step);
      EXPECT_NEAR(grad(i, j), fd, 1e-6 * grad.norm()) << "node " << j << " component " << i;
    }
  // Translation invariance: the gradient columns sum to zero.
  EXPECT_LT(grad.rowwise().sum().norm(), 1e-12 * grad.norm());
  // A flat hinge has angle zero; folding c up towards +n1 turns the angle negative.
  HingeNodes flat = x;
  flat.row(2).setZero();
  EXPECT_NEAR(dihedral_angle(flat), 0.0, 1e-14);
}

TEST(HingeBending, RigidMotionLeavesAngleAndForcesUnchanged) {
  const HingeNodes x = sample_hinge();
  const Eigen::Matrix3d Q = rotation();
  HingeNodes moved = Q * x;
  moved.colwise() += Eigen::Vector3d(0.3, -0.2, 0.7);
  EXPECT_NEAR(dihedral_angle(moved), dihedral_angle(x), 1e-12);
  const std::vector<Eigen::Vector3d> nodes = {x.col(0), x.col(1), x.col(2), x.col(3)};
  const std::vector<Hinge> hinges = make_hinges(nodes, {{{0, 1, 2}}, {{1, 0, 3}}}, D);
  ASSERT_EQ(hinges.size(), 1u);
  // At the reference shape the hinge is unloaded; rotated and shifted it stays so.
  HingeForces f;
  EXPECT_EQ(hinge_forces(hinges[0], x, f), 0.0);
  EXPECT_EQ(f.norm(), 0.0);
  EXPECT_LT(hinge_forces(hinges[0], moved, f), 1e-28);
  EXPECT_LT(f.norm(), 1e-12 * D / 1e-3);
}

TEST(HingeBending, ForcesAreMinusTheEnergyGradientAndStiffnessIsGaussNewtonAtRest) {
  const HingeNodes x = sample_hinge();
  const std::vector<Eigen::Vector3d> nodes = {x.col(0), x.col(1), x.col(2), x.col(3)};
  const Hinge hinge = make_hinges(nodes, {{{0, 1, 2}}, {{1, 0, 3}}}, D)[0];
  // Away from rest: forces are -dW/dx (central differences, step 1e-9 m).
  HingeNodes bent = x;
  bent.col(3) += Eigen::Vector3d(0.0, 0.1e-3, 0.2e-3);
  HingeForces f, scratch;
  hinge_forces(hinge, bent, f);
  const double step = 1e-9;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 3; ++i) {
      HingeNodes plus = bent, minus = bent;
      plus(i, j) += step;
      minus(i, j) -= step;
      const double fd = -(hinge_forces(hinge, plus, scratch) - hinge_forces(hinge, minus, scratch)) / (2.0 * step);
      EXPECT_NEAR(f(i, j), fd, 1e-6 * f.norm());
    }
  // At rest the second-derivative term (theta - theta0) d2theta/dx2 vanishes: K = 2 k g g^T.
  const HingeForces g = dihedral_angle_gradient(x);
  Eigen::Matrix<double, 12, 1> gv;
  for (int j = 0; j < 4; ++j) gv.segment<3>(3 * j) = g.col(j);
  const HingeStiffness expected = 2.0 * hinge.stiffness * gv * gv.transpose();
  EXPECT_LT((hinge_stiffness(hinge, x) - expected).norm(), 1e-6 * expected.norm());
  // Away from rest the stiffness is symmetric and predicts the force change of a small move.
  const HingeStiffness K = hinge_stiffness(hinge, bent);
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  Eigen::Matrix<double, 12, 1> dx;
  for (int k = 0; k < 12; ++k) dx(k) = 1e-9 * std::sin(1.0 + k);
  HingeNodes moved = bent;
  for (int j = 0; j < 4; ++j) moved.col(j) += dx.segment<3>(3 * j);
  HingeForces f_moved;
  hinge_forces(hinge, moved, f_moved);
  Eigen::Matrix<double, 12, 1> df;
  for (int j = 0; j < 4; ++j) df.segment<3>(3 * j) = f_moved.col(j) - f.col(j);
  EXPECT_LT((df + K * dx).norm(), 1e-3 * (K * dx).norm());
}

TEST(HingeBending, RolledStripStoresTheContinuumBendingEnergy) {
  // A flat strip rolled onto a cylinder of radius R, about an axis along y or along x, with the
  // chords kept at their length s (a or b): each hinge on the lines across the rolling direction
  // turns by 2 asin(s/2R), all others stay flat, and the strip stores (D/2) A / R^2 over the area
  // A between its first and last such hinge line times (2R asin(s/2R)/s)^2 = 1 + s^2/12R^2 + ...
  // (the chord turns slightly more than the arc).
  const unsigned int nx = 20, ny = 6;
  const double a = 1e-3, b = 1.5e-3, R = 10e-3;
  const Strip strip = make_strip(nx, ny, a, b);
  const std::vector<Hinge> hinges = make_hinges(strip.nodes, strip.triangles, D);
  EXPECT_EQ(bending_energy(hinges, strip.nodes), 0.0);
  for (const bool about_y : {true, false}) {
    const double s = about_y ? a : b;
    const double turn = 2.0 * std::asin(s / (2.0 * R));
    std::vector<Eigen::Vector3d> rolled = strip.nodes;
    for (unsigned int j = 0; j <= ny; ++j)
      for (unsigned int i = 0; i <= nx; ++i) {
        const double phi = turn * (about_y ? i : j), along = about_y ? j * b : i * a;
        const double across = R * std::sin(phi), lift = R * (1.0 - std::cos(phi));
        rolled[j * (nx + 1) + i] = about_y ? Eigen::Vector3d(across, along, lift) : Eigen::Vector3d(along, across, lift);
      }
    const double area = about_y ? (nx - 1) * a * ny * b : nx * a * (ny - 1) * b;
    const double continuum = 0.5 * D * area / (R * R);
    const double energy = bending_energy(hinges, rolled);
    std::printf("[ measured ] rolled about %s: energy / continuum - 1 = %.3g (s/R = %.2f)\n", about_y ? "y" : "x",
                energy / continuum - 1.0, s / R);
    EXPECT_NEAR(energy / continuum, std::pow(R * turn / s, 2), 1e-12);
    EXPECT_NEAR(energy / continuum, 1.0 + s * s / (12.0 * R * R), 1e-5);
  }
  // Inconsistent orientation is refused.
  Strip flipped = strip;
  std::swap(flipped.triangles[3][0], flipped.triangles[3][1]);
  EXPECT_THROW(make_hinges(flipped.nodes, flipped.triangles, D), std::invalid_argument);
}

TEST(HingeBending, SleeveIsUnloadedAtRestUnderRigidMotionAndRadialInflation) {
  dealii::Triangulation<2, 3> tria;
  SleeveGeometry g;
  g.radius = 0.019;
  g.length = 0.04;
  g.element_size = 4e-3;
  make_sleeve(tria, g);
  Membrane m(tria, bending_membrane());
  ASSERT_GT(m.hinges().size(), 0u);
  m.compute_forces(0.0);
  double force_scale = E * H * g.element_size;
  for (const auto& f : m.forces()) EXPECT_LT(f.norm(), 1e-12 * force_scale);
  // Rigid rotation and translation.
  const Eigen::Matrix3d Q = rotation();
  std::vector<dealii::Point<3>> moved(m.n_nodes());
  for (unsigned int n = 0; n < m.n_nodes(); ++n) {
    const dealii::Point<3>& X = m.reference_positions()[n];
    const Eigen::Vector3d y = Q * Eigen::Vector3d(X[0], X[1], X[2]) + Eigen::Vector3d(0.01, -0.02, 0.005);
    moved[n] = dealii::Point<3>(y(0), y(1), y(2));
  }
  m.set_positions(moved);
  m.compute_forces(0.0);
  for (const auto& f : m.forces()) EXPECT_LT(f.norm(), 1e-9 * force_scale);
  EXPECT_LT(m.energy().bending, 1e-12 * D);
  // Radial inflation keeps every dihedral angle: the hinges store nothing, so the inflation
  // closed form p = (mu H/R)(1 - lambda^-4) holds with bending as without.
  std::vector<dealii::Point<3>> inflated = m.reference_positions();
  for (auto& x : inflated) {
    x[0] *= 1.3;
    x[1] *= 1.3;
  }
  m.set_positions(inflated);
  m.compute_forces(0.0);
  EXPECT_LT(m.energy().bending, 1e-20);
  EXPECT_GT(m.energy().elastic, 0.0);
}

TEST(HingeBending, PinchedRingDeflectsWithinTheHingeMeshBiasOfTimoshenkosClosedForm) {
  // A sleeve with free ends loaded by a line load P [N/m] along its top generator and held along
  // its bottom generator is a ring under diametral point loads (plane strain): the diameter
  // shortens by delta = (pi/4 - 2/pi) P R^3 / D (Timoshenko, Strength of Materials I, §83). The
  // deformation is inextensional, so the membrane stores almost nothing and the hinges carry the
  // load. delta/R = 5e-4 keeps the response linear, so the implicit solve with the hinge
  // stiffness converges quadratically (measured: 3 iterations).
  // Measured delta / closed form = 1.18-1.20 at 32, 64 and 128 segments and at lengths from R/4
  // to 4R: the hinges of the alternating-diagonal sleeve mesh let each quad fold a little along
  // its diagonal (energy in the diagonal and ring hinges), which bends the ring more softly than
  // a uniform roll (exact, RolledStrip test). This mesh bias of the hinge model does not fall
  // with refinement; the bounds below admit it and fail for a wrong stiffness (the response is
  // linear: halving or doubling D doubles or halves delta).
  const double R = 0.019, L = 0.02;
  const unsigned int around = 64;
  dealii::Triangulation<2, 3> tria;
  const SleeveGeometry g = sleeve_with_segments(R, L, around);
  make_sleeve(tria, g);
  const SleeveResolution res = sleeve_resolution(g);
  ASSERT_EQ(res.around, around);
  const double coefficient = M_PI / 4.0 - 2.0 / M_PI;
  const double delta_target = 5e-4 * R;
  const double P = delta_target * D / (coefficient * R * R * R);

  Membrane m(tria, bending_membrane());
  const double b = L / res.along;
  std::vector<unsigned int> top;
  for (unsigned int n = 0; n < m.n_nodes(); ++n) {
    const dealii::Point<3>& X = m.reference_positions()[n];
    const bool end = X[2] < 1e-9 || X[2] > L - 1e-9;
    if (X[1] > R * (1.0 - 1e-9)) {  // top generator, phi = 90 degrees
      top.push_back(n);
      m.constrain(n, 0);  // no rotation about the bottom generator
      m.add_external_force(n, dealii::Tensor<1, 3>({0.0, -P * b * (end ? 0.5 : 1.0), 0.0}));
    } else if (X[1] < -R * (1.0 - 1e-9)) {  // bottom generator, the support
      for (unsigned int c = 0; c < 3; ++c) m.constrain(n, c);
    }
  }
  ASSERT_EQ(top.size(), res.along + 1);
  QuasiStaticSolver solver(m);
  const QuasiStaticResult result = solver.solve(0.0);
  double delta = 0.0;
  for (const unsigned int n : top) delta += m.reference_positions()[n][1] - m.positions()[n][1];
  delta /= top.size();
  std::printf("[ measured ] pinched ring: delta / closed form = %.4f, bending share of the energy %.4f, "
              "%u Newton iterations\n",
              delta / delta_target, m.energy().bending / m.energy().elastic, result.iterations);
  EXPECT_GT(delta / delta_target, 0.98);
  EXPECT_LT(delta / delta_target, 1.25);
  EXPECT_GT(m.energy().bending / m.energy().elastic, 0.99);
  // Work of the load equals the stored energy (Clapeyron, linear response).
  EXPECT_NEAR(0.5 * P * L * delta / m.energy().elastic, 1.0, 0.01);
  EXPECT_LE(result.iterations, 5u);
}

TEST(HingeBending, ExplicitRunConservesEnergyWithinTheStableStep) {
  // A thick sleeve (H = 3 mm, about the element size, so that the hinges raise the highest
  // frequency), rings clamped, set swinging from rest in the ovalising mode v_r = v0 cos(3 phi),
  // undamped, no pressure. The stable step bound includes the hinges (it falls below the pure
  // membrane's); at 0.9 of it the run stays bounded over 3000 steps with kinetic + elastic
  // (membrane + bending) energy constant to O(dt^2): halving dt quarters the drift.
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, sleeve_with_segments(0.019, 0.038, 32));
  MembraneParameters p = bending_membrane();
  p.thickness = 3e-3;
  MembraneParameters pure = p;
  pure.bending = Bending::none;
  const double dt_pure = Membrane(tria, pure).stable_time_step();

  auto drift = [&](double fraction, unsigned int steps, double& dt_stable) {
    Membrane m(tria, p);
    m.clamp_ring(0);
    m.clamp_ring(1);
    dt_stable = m.stable_time_step();
    std::vector<dealii::Tensor<1, 3>> v(m.n_nodes());
    for (unsigned int n = 0; n < m.n_nodes(); ++n) {
      const dealii::Point<3>& X = m.reference_positions()[n];
      if (m.is_constrained(n, 0)) continue;
      const double phi = std::atan2(X[1], X[0]);
      const double vr = 0.05 * std::cos(3.0 * phi);  // [m/s]
      v[n] = dealii::Tensor<1, 3>({vr * std::cos(phi), vr * std::sin(phi), 0.0});
    }
    m.set_velocities(v);
    const double dt = fraction * dt_stable;
    double e0 = 0.0, worst = 0.0, bending_max = 0.0;
    for (unsigned int k = 0; k < steps; ++k) {
      m.step(k * dt, dt);
      const double total = m.energy().kinetic + m.energy().elastic;
      if (k == 0) e0 = total;
      worst = std::max(worst, std::abs(total - e0));
      bending_max = std::max(bending_max, m.energy().bending);
    }
    EXPECT_GT(bending_max, 0.05 * e0);  // the hinges take part
    return worst / e0;
  };
  double dt_stable = 0.0;
  const double bounded = drift(0.9, 3000, dt_stable);
  const double coarse = drift(0.4, 1000, dt_stable);
  const double fine = drift(0.2, 2000, dt_stable);
  std::printf("[ measured ] thick sleeve: stable step %.3g s with hinges, %.3g s without; energy drift %.3g "
              "(0.9 dt_stable, 3000 steps), %.3g (0.4), %.3g (0.2)\n",
              dt_stable, dt_pure, bounded, coarse, fine);
  EXPECT_LT(dt_stable, 0.95 * dt_pure);
  EXPECT_LT(bounded, 0.05);
  EXPECT_NEAR(coarse / fine, 4.0, 0.8);
}
