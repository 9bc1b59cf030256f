// The bonded-ball membrane (coupling/bonded_ball_membrane.h) against its geometry in closed
// form: touching hexagonal rows, the inner-polygon volume, the cell pressure's resultant on the
// specimen's lateral area, the clamped end loops and the hoop-tension relief.
#include <gtest/gtest.h>

#include <cmath>

#include "coupling/bonded_ball_membrane.h"
#include "dem/system.h"
#include "dem/walls.h"

using namespace demfe;

namespace {

constexpr double kSpecimenRadius = 5e-3;  // R_0 [m]
constexpr double kHeight = 10e-3;         // H [m]
constexpr double kBall = 1e-3;            // d_b [m]
constexpr double kSigma3 = 1e5;           // [Pa]
constexpr double kBondStiffness = 3e5;    // [N/m]

struct Membrane {
  dem::System system;
  coupling::BondedBallMembrane membrane;
  Membrane() : system({material(), material()}, dem::LinearSpring{}, kernel()), membrane(make()) {}
  coupling::BondedBallMembrane make() {
    dem::make_cylinder_container(system.walls(), 0.0, kHeight, 0.0, 1);
    coupling::BondedBallMembraneSettings s;
    s.ball_diameter = kBall;
    s.extension = 0.2;
    s.material = 1;
    s.bond_stiffness = kBondStiffness;
    s.hoop_relief_interval = 1;
    return coupling::BondedBallMembrane(system, 0, 1, kSpecimenRadius, 0.0, 0.0, s);
  }
  static dem::Material material() {
    dem::Material m;
    m.density = 1000.0;
    m.friction = 0.0;
    return m;
  }
  static dem::KernelSettings kernel() {
    dem::KernelSettings k;
    k.fixed_time_step = 1e-7;
    k.local_damping = 0.0;
    return k;
  }
  std::size_t n() const { return membrane.balls_per_row(); }
  const dem::Vec3& x(std::size_t row, std::size_t i) const {
    const auto& p = system.particles();
    return p.position[p.index_of(row * n() + i % n())];
  }
};

}  // namespace

TEST(BondedBallMembrane, BuildsTouchingHexagonalRowsClearOfTheSpecimen) {
  Membrane m;
  m.membrane.build();
  const std::size_t n = m.n();
  // The smallest n whose touching ring clears the specimen: R_c(n) >= R_0 + r_b > R_c(n - 1).
  const double target = kSpecimenRadius + 0.5 * kBall;
  const double rc = m.membrane.ring_radius();
  EXPECT_GE(rc, target);
  EXPECT_LT(kBall / (2.0 * std::sin(M_PI / static_cast<double>(n - 1))), target);
  EXPECT_NEAR(rc, kBall / (2.0 * std::sin(M_PI / static_cast<double>(n))), 1e-15);
  const std::size_t rows = m.membrane.row_count();
  EXPECT_EQ(m.membrane.ball_count(), rows * n);
  // Bonds: n in each row, 2n from each row to the next.
  EXPECT_EQ(m.membrane.bond_count(), n * (3 * rows - 2));
  // Neighbours in a row touch; the nearest balls of adjacent rows are pi/n apart in angle and
  // dz higher, the whole number of intervals nearest to d_b sqrt(3)/2 in H + d_b.
  const double dz = (kHeight + kBall) / std::round((kHeight + kBall) / (kBall * std::sqrt(3.0) / 2.0));
  const double chord = 2.0 * rc * std::sin(M_PI / (2.0 * static_cast<double>(n)));
  for (std::size_t k = 0; k + 1 < rows; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR((m.x(k, i + 1) - m.x(k, i)).norm(), kBall, 1e-15);
      const std::size_t above = k % 2 == 0 ? i : i + 1;
      EXPECT_NEAR((m.x(k + 1, above) - m.x(k, i)).norm(), std::hypot(chord, dz), 1e-15);
    }
  // It spans the specimen and extension/2 of its height beyond each platen, where it is clamped;
  // the clamped rows nearest the specimen touch the platens' faces from outside.
  EXPECT_LE(m.x(0, 0).z(), -0.1 * kHeight + 1e-15);
  EXPECT_GE(m.x(rows - 1, 0).z(), 1.1 * kHeight - 1e-15);
  std::size_t free_rows = 0;
  for (std::size_t k = 0; k < rows; ++k) {
    const auto& p = m.system.particles();
    const std::size_t i = p.index_of(k * n);
    const double z = p.position[i].z();
    const bool inside = z > -0.5 * kBall + 1e-12 && z < kHeight + 0.5 * kBall - 1e-12;
    if (!inside) EXPECT_TRUE(z + 0.5 * kBall <= 1e-15 || z - 0.5 * kBall >= kHeight - 1e-15) << "row " << k;
    EXPECT_EQ((p.flags[i] & dem::ParticleFlags::driven) == 0, inside) << "row " << k;
    EXPECT_TRUE(p.flags[i] & dem::ParticleFlags::boundary);
    free_rows += inside;
  }
  EXPECT_EQ(m.membrane.free_row_count(), free_rows);
  // The balls touch one another only through their bonds, and no wall.
  m.system.update_neighbours();
  m.system.compute_forces();
  EXPECT_EQ(m.system.contact_count(), 0u);
  EXPECT_EQ(m.system.wall_contact_count(), 0u);
}

TEST(BondedBallMembrane, VolumeOfTheUndeformedMembraneIsTheInnerPolygonPrism) {
  Membrane m;
  m.membrane.build();
  const double n = static_cast<double>(m.n()), rc = m.membrane.ring_radius(), r = 0.5 * kBall;
  // Regular n-gon of circumradius R_c: A = n/2 R_c^2 sin(2 pi/n), L = n d_b; offset inwards by r:
  // A_in = A - L r + pi r^2. Between the platens the rows are all alike: V = A_in H.
  const double a_in = 0.5 * n * rc * rc * std::sin(2.0 * M_PI / n) - n * kBall * r + M_PI * r * r;
  EXPECT_NEAR(m.membrane.volume() / (a_in * kHeight), 1.0, 1e-12);
}

TEST(BondedBallMembrane, PressureActsNormallyOnTheSpecimensLateralArea) {
  Membrane m;
  m.membrane.build();
  m.membrane.set_cell_pressure([](double) { return kSigma3; });
  auto& p = m.system.particles();
  for (auto& f : p.force) f.setZero();
  m.membrane.forces();
  // The free rows' bands tile the height between the platens: the rows carry sigma3 L_in H in
  // all, L_in = n d_b - 2 pi r_b, and no vertical force (equal areas above and below).
  const double l_in = static_cast<double>(m.n()) * kBall - M_PI * kBall;
  const double expected = kSigma3 * l_in * kHeight;
  EXPECT_NEAR(m.membrane.applied_radial_force() / expected, 1.0, 1e-12);
  EXPECT_NEAR(m.membrane.applied_vertical_force(), 0.0, 1e-12 * expected);
  // Every loaded ball is pushed straight at the axis (the bisector of its neighbours).
  double total = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.force[i].norm() == 0.0) continue;
    const dem::Vec3 radial(p.position[i].x(), p.position[i].y(), 0.0);
    EXPECT_NEAR(p.force[i].normalized().dot(-radial.normalized()), 1.0, 1e-12);
    total += p.force[i].norm();
  }
  EXPECT_NEAR(total / expected, 1.0, 1e-12);
}

TEST(BondedBallMembrane, EndLoopsFollowTheirPlatens) {
  Membrane m;
  m.membrane.build();
  auto& p = m.system.particles();
  const std::vector<dem::Vec3> before = p.position;
  m.membrane.follow_platens(0.1, -0.2);  // bottom up, top down [m/s]
  for (auto& f : p.force) f.setZero();
  m.system.integrate();
  const double dt = m.system.time_step();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double moved = p.position[i].z() - before[i].z();
    if (before[i].z() < 0.0) EXPECT_NEAR(moved, 0.1 * dt, 1e-18);
    else if (before[i].z() > kHeight) EXPECT_NEAR(moved, -0.2 * dt, 1e-18);
    else EXPECT_EQ(moved, 0.0);
  }
}

TEST(BondedBallMembrane, HoopReliefTakesTheStretchOutOfTheStretchedRow) {
  Membrane m;
  m.membrane.build();
  auto& p = m.system.particles();
  const std::size_t n = m.n();
  std::size_t row = 0;  // the first free row
  while (p.flags[p.index_of(row * n)] & dem::ParticleFlags::driven) ++row;
  // Widen that ring so that each gap is 2 % of r_b (the threshold is 1 %).
  const double r = 0.5 * kBall, gap = 0.02 * r;
  const double scale = (kBall + gap) / kBall;
  for (std::size_t i = 0; i < n; ++i) {
    dem::Vec3& x = p.position[p.index_of(row * n + i)];
    x.x() *= scale;
    x.y() *= scale;
  }
  m.system.update_neighbours();
  m.system.compute_forces();
  m.membrane.forces();  // the bonds see no motion (positions were set, not moved): F_n = 0 before relief
  EXPECT_EQ(m.membrane.hoop_reliefs(), 1u);
  for (std::size_t k = 0; k < m.membrane.row_count(); ++k)
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = p.index_of(k * n + i);
      EXPECT_DOUBLE_EQ(p.radius[j], k == row ? 1.005 * r : r) << "row " << k;
    }
  // Each in-row bond of the relieved row lost k (dr_a + dr_b) of tension; bonds from it to the
  // neighbouring rows k dr of their one enlarged ball.
  const auto& bonds = m.system.boundary_bonds().bonds();
  const auto in_row = [&](dem::GlobalId id) { return id / n == row; };
  std::size_t both = 0, one = 0;
  for (const auto& b : bonds) {
    const int enlarged = in_row(b.a) + in_row(b.b);
    EXPECT_NEAR(b.normal_force, -kBondStiffness * enlarged * 0.005 * r, 1e-15);
    both += enlarged == 2;
    one += enlarged == 1;
  }
  EXPECT_EQ(both, n);
  EXPECT_EQ(one, 4 * n);
}
