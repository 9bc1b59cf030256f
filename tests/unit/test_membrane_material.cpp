// Neo-Hookean membrane law and triangle kernel (issue "FE membrane", patch-test acceptance).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

#include "membrane_fe/neo_hookean.h"
#include "membrane_fe/triangle_kernel.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double mu = 0.467e6;  // [Pa]
constexpr double H = 0.3e-3;    // [m]

// A flat rectangular patch nx x ny of squares (side h) in the plane z = 0, each split into two
// triangles along alternating diagonals, with reference data.
struct Patch {
  std::vector<Eigen::Vector3d> X;
  std::vector<TriangleReference> triangles;
  unsigned int nx, ny;
  double h;
  unsigned int id(unsigned int i, unsigned int j) const { return j * (nx + 1) + i; }
};

Patch make_patch(unsigned int nx, unsigned int ny, double h) {
  Patch p{{}, {}, nx, ny, h};
  for (unsigned int j = 0; j <= ny; ++j)
    for (unsigned int i = 0; i <= nx; ++i) p.X.emplace_back(i * h, j * h, 0.0);
  auto add = [&](unsigned int a, unsigned int b, unsigned int c) {
    TriangleNodes X;
    X << p.X[a], p.X[b], p.X[c];
    p.triangles.push_back(make_triangle_reference({{a, b, c}}, X));
  };
  for (unsigned int j = 0; j < ny; ++j)
    for (unsigned int i = 0; i < nx; ++i) {
      const unsigned int a = p.id(i, j), b = p.id(i + 1, j), c = p.id(i + 1, j + 1), d = p.id(i, j + 1);
      if ((i + j) % 2 == 0) {
        add(a, b, c);
        add(a, c, d);
      } else {
        add(a, b, d);
        add(b, c, d);
      }
    }
  return p;
}

// Assembled internal nodal forces of the patch at positions x.
std::vector<Eigen::Vector3d> patch_forces(const Patch& p, const std::vector<Eigen::Vector3d>& x,
                                          const NeoHookeanMembrane& law) {
  std::vector<Eigen::Vector3d> f(x.size(), Eigen::Vector3d::Zero());
  TriangleForces fe;
  for (const auto& t : p.triangles) {
    TriangleNodes xt;
    xt << x[t.nodes[0]], x[t.nodes[1]], x[t.nodes[2]];
    internal_forces(t, xt, law, H, fe);
    for (int a = 0; a < 3; ++a) f[t.nodes[a]] += fe.col(a);
  }
  return f;
}

// Closed-form principal second Piola-Kirchhoff stresses for principal stretches l1, l2:
// S_i = mu (1 - 1/(l1^2 l2^2 l_i^2)).
double closed_form_s(double li, double l1, double l2) { return mu * (1.0 - 1.0 / (l1 * l1 * l2 * l2 * li * li)); }

Eigen::Matrix3d rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()) *
          Eigen::AngleAxisd(-1.9, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

}  // namespace

TEST(NeoHookean, UniformStretchGivesTheClosedFormStress) {
  const NeoHookeanMembrane law(mu);
  for (const auto& [l1, l2] : {std::pair{1.1, 1.0}, std::pair{1.5, 1.0}, std::pair{1.3, 0.9}, std::pair{2.0, 1.7}}) {
    const Eigen::Matrix2d C = Eigen::Vector2d(l1 * l1, l2 * l2).asDiagonal();
    const Eigen::Matrix2d S = law.second_piola_kirchhoff(C);
    // Round-off only: a handful of operations on O(1) numbers, so 1e-10 relative is ample.
    EXPECT_NEAR(S(0, 0) / closed_form_s(l1, l1, l2), 1.0, 1e-10);
    EXPECT_NEAR(S(1, 1) / closed_form_s(l2, l1, l2), 1.0, 1e-10);
    EXPECT_NEAR(S(0, 1), 0.0, 1e-10 * mu);
    EXPECT_NEAR(NeoHookeanMembrane::c33(C), 1.0 / (l1 * l1 * l2 * l2), 1e-15);
  }
  EXPECT_DOUBLE_EQ(NeoHookeanMembrane::from_young_modulus(1.4e6).shear_modulus(), 1.4e6 / 3.0);
  EXPECT_THROW(NeoHookeanMembrane(0.0), std::invalid_argument);
  EXPECT_THROW(NeoHookeanMembrane::from_young_modulus(-1.0), std::invalid_argument);
}

TEST(NeoHookean, PatchUnderUniformStretchCarriesTheClosedFormTraction) {
  const NeoHookeanMembrane law(mu);
  const Patch p = make_patch(4, 3, 2e-3);
  const double l1 = 1.3, l2 = 0.95;
  std::vector<Eigen::Vector3d> x;
  for (const auto& X : p.X) x.emplace_back(l1 * X(0), l2 * X(1), 0.0);
  const auto f = patch_forces(p, x, law);
  // Edge x = Lx carries the first Piola-Kirchhoff traction P11 = l1 S11 over the reference
  // width ny h and thickness H; interior nodes are in equilibrium.
  const double edge_force = l1 * closed_form_s(l1, l1, l2) * H * p.ny * p.h;
  Eigen::Vector3d right = Eigen::Vector3d::Zero();
  for (unsigned int j = 0; j <= p.ny; ++j) right += f[p.id(p.nx, j)];
  EXPECT_NEAR(-right(0) / edge_force, 1.0, 1e-10);
  EXPECT_NEAR(right(1), 0.0, 1e-10 * edge_force);
  for (unsigned int j = 1; j < p.ny; ++j)
    for (unsigned int i = 1; i < p.nx; ++i) EXPECT_LT(f[p.id(i, j)].norm(), 1e-10 * edge_force);
}

TEST(NeoHookean, RigidMotionGivesNoForceAndUnchangedStress) {
  const NeoHookeanMembrane law(mu);
  const Patch p = make_patch(3, 3, 2e-3);
  const Eigen::Matrix3d Q = rotation();
  const Eigen::Vector3d shift(0.3, -1.2, 4.0);
  // Rigid motion of the reference: every nodal force vanishes (round-off against mu H h).
  std::vector<Eigen::Vector3d> x;
  for (const auto& X : p.X) x.push_back(Q * X + shift);
  for (const auto& f : patch_forces(p, x, law)) EXPECT_LT(f.norm(), 1e-10 * mu * H * p.h);
  // Rigid motion of a stretched state: C and S unchanged, forces rotated with Q.
  std::vector<Eigen::Vector3d> stretched, moved;
  for (const auto& X : p.X) {
    stretched.emplace_back(1.4 * X(0) + 0.2 * X(1), 1.1 * X(1), 0.05 * X(0));
    moved.push_back(Q * stretched.back() + shift);
  }
  const auto f0 = patch_forces(p, stretched, law), f1 = patch_forces(p, moved, law);
  for (std::size_t n = 0; n < f0.size(); ++n) EXPECT_LT((Q * f0[n] - f1[n]).norm(), 1e-10 * mu * H * p.h);
  for (const auto& t : p.triangles) {
    TriangleNodes a, b;
    a << stretched[t.nodes[0]], stretched[t.nodes[1]], stretched[t.nodes[2]];
    b << moved[t.nodes[0]], moved[t.nodes[1]], moved[t.nodes[2]];
    const Eigen::Matrix<double, 3, 2> Fa = deformation_gradient(t, a), Fb = deformation_gradient(t, b);
    const Eigen::Matrix2d Sa = law.second_piola_kirchhoff(Fa.transpose() * Fa);
    const Eigen::Matrix2d Sb = law.second_piola_kirchhoff(Fb.transpose() * Fb);
    EXPECT_LT((Sa - Sb).norm(), 1e-10 * mu);
  }
}

// Finite-difference checks of forces (against the energy) and of both stiffness matrices. Central
// differences with step 1e-7 h have truncation error ~ (1e-7)^2 and round-off ~ 1e-16/1e-7
// relative, so 1e-6 relative to the matrix norm separates a correct derivative from a wrong one.
class KernelDerivatives : public ::testing::TestWithParam<Wrinkling> {};

TEST_P(KernelDerivatives, MatchFiniteDifferences) {
  const NeoHookeanMembrane law(mu, GetParam());
  TriangleNodes X;
  X << 0.0, 2e-3, 0.4e-3, 0.0, 0.1e-3, 1.8e-3, 0.0, 0.0, 0.0;
  const TriangleReference ref = make_triangle_reference({{0, 1, 2}}, X);
  // Stretched 1.4 along x and about 0.8 along y (wrinkled under tension field: 0.8 < 1.4^-1/2),
  // sheared and rotated.
  Eigen::Matrix3d A;
  A << 1.4, 0.1, 0.0, 0.05, 0.8, 0.0, 0.0, 0.0, 1.0;
  const TriangleNodes x = rotation() * A * X;
  const Eigen::Matrix<double, 3, 2> F = deformation_gradient(ref, x);
  const MembraneState expected_state = GetParam() == Wrinkling::none ? MembraneState::taut : MembraneState::wrinkled;
  ASSERT_EQ(law.state(F.transpose() * F), expected_state);

  const double step = 1e-7 * 2e-3;
  TriangleForces f;
  internal_forces(ref, x, law, H, f);
  const TriangleStiffness K = internal_stiffness(ref, x, law, H);
  const double p = 5.9e3;
  const TriangleStiffness Kp = pressure_load_stiffness(x, p);
  TriangleStiffness K_fd, Kp_fd;
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 3; ++k) {
      TriangleNodes xp = x, xm = x;
      xp(k, b) += step;
      xm(k, b) -= step;
      TriangleForces fp, fm;
      const double ep = internal_forces(ref, xp, law, H, fp), em = internal_forces(ref, xm, law, H, fm);
      EXPECT_NEAR(-(ep - em) / (2 * step), f(k, b), 1e-6 * f.norm());
      for (int a = 0; a < 3; ++a) {
        K_fd.block<3, 1>(3 * a, 3 * b + k) = -(fp.col(a) - fm.col(a)) / (2 * step);
        Kp_fd.block<3, 1>(3 * a, 3 * b + k) =
            (pressure_forces(xp, p).col(a) - pressure_forces(xm, p).col(a)) / (2 * step);
      }
    }
  EXPECT_LT((K - K_fd).norm(), 1e-6 * K.norm());
  EXPECT_LT((Kp - Kp_fd).norm(), 1e-6 * Kp.norm());
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
}

INSTANTIATE_TEST_SUITE_P(Laws, KernelDerivatives, ::testing::Values(Wrinkling::none, Wrinkling::tension_field));

TEST(TensionField, UniaxialWrinkledAndSlackStates) {
  const NeoHookeanMembrane law(mu, Wrinkling::tension_field);
  // Stretch 1.3 with the cross stretch held at 1: the elastic law would carry
  // S22 = mu (1 - 1/1.3^2) > 0, so this point is taut and unrelaxed.
  Eigen::Matrix2d C = Eigen::Vector2d(1.69, 1.0).asDiagonal();
  EXPECT_EQ(law.state(C), MembraneState::taut);
  // Cross stretch 0.8 < 1.3^-1/2: compressive S22 elastically; wrinkled, uniaxial stress.
  C = Eigen::Vector2d(1.69, 0.64).asDiagonal();
  EXPECT_EQ(law.state(C), MembraneState::wrinkled);
  const Eigen::Matrix2d S = law.second_piola_kirchhoff(C);
  EXPECT_NEAR(S(0, 0) / (mu * (1.0 - std::pow(1.3, -3.0))), 1.0, 1e-12);
  EXPECT_NEAR(S(1, 1), 0.0, 1e-12 * mu);
  EXPECT_NEAR(law.strain_energy_density(C) / (0.5 * mu * (1.69 + 2.0 / 1.3 - 3.0)), 1.0, 1e-12);
  // Compressed both ways: slack, no stress, no energy.
  C = Eigen::Vector2d(0.9, 0.8).asDiagonal();
  EXPECT_EQ(law.state(C), MembraneState::slack);
  EXPECT_EQ(law.second_piola_kirchhoff(C).norm(), 0.0);
  EXPECT_EQ(law.strain_energy_density(C), 0.0);
  // At the taut/wrinkled boundary lambda2 = lambda1^-1/2 the two stresses agree.
  const double l1 = 1.3, l2 = 1.0 / std::sqrt(l1);
  const NeoHookeanMembrane elastic(mu);
  C = Eigen::Vector2d(l1 * l1, l2 * l2 * (1.0 + 1e-9)).asDiagonal();
  EXPECT_NEAR((law.second_piola_kirchhoff(C) - elastic.second_piola_kirchhoff(C)).norm(), 0.0, 1e-6 * mu);
}

TEST(TensionField, WrinkledStressFollowsTheRotatedMajorStretchOfACrumpledPoint) {
  // C = R diag(c1, c2) R^T with c2 << c1 (a triangle crumpled to 1e-5 of its cross width) at
  // angles in all four quadrants and on both branches of the principal-vector formula. The
  // relaxed stress is s(c1) N1 N1^T with N1 = (cos a, sin a) and must be found to round-off,
  // 1e-12 relative to mu, even where c2 is 1e-10 of c1.
  const NeoHookeanMembrane law(mu, Wrinkling::tension_field);
  const double c1 = 1.44, c2 = 1e-10;
  for (const double angle : {0.0, 0.3, 1.2, M_PI / 2, 2.0, -0.7, 3.0}) {
    const Eigen::Rotation2Dd rotation(angle);
    const Eigen::Matrix2d C =
        rotation.toRotationMatrix() * Eigen::Vector2d(c1, c2).asDiagonal() * rotation.toRotationMatrix().transpose();
    const NeoHookeanMembrane::Response r = law.response(C);
    ASSERT_EQ(r.state, MembraneState::wrinkled) << angle;
    const Eigen::Vector2d n1(std::cos(angle), std::sin(angle));
    const Eigen::Matrix2d expected = mu * (1.0 - std::pow(c1, -1.5)) * n1 * n1.transpose();
    EXPECT_LT((r.stress - expected).norm(), 1e-12 * mu) << angle;
    EXPECT_NEAR(r.energy_density, 0.5 * mu * (c1 + 2.0 / std::sqrt(c1) - 3.0), 1e-12 * mu) << angle;
    // The three single-purpose calls agree with the combined one.
    EXPECT_EQ(law.state(C), r.state);
    EXPECT_EQ(law.second_piola_kirchhoff(C), r.stress);
    EXPECT_EQ(law.strain_energy_density(C), r.energy_density);
  }
}
