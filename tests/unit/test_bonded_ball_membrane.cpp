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
  explicit Membrane(bool affine = false, bool sliding_end_loops = false)
      : system({material(), material()}, dem::LinearSpring{}, kernel()), membrane(make(affine, sliding_end_loops)) {}
  coupling::BondedBallMembrane make(bool affine, bool sliding_end_loops) {
    dem::make_cylinder_container(system.walls(), 0.0, kHeight, 0.0, 1);
    coupling::BondedBallMembraneSettings s;
    s.ball_diameter = kBall;
    s.extension = 0.2;
    s.material = 1;
    s.bond_stiffness = kBondStiffness;
    s.hoop_relief_interval = 1;
    s.affine_axial_motion = affine;
    s.end_loops_slide_radially = sliding_end_loops;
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
    if (!inside) {
      EXPECT_TRUE(z + 0.5 * kBall <= 1e-15 || z - 0.5 * kBall >= kHeight - 1e-15) << "row " << k;
    }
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
  // The free rows' bands tile the height between the platens: the rows carry sigma3 2 pi R_in H
  // in all, R_in the radius of the circle of the inner polygon's area A_in (as in the volume
  // test), and no vertical force (equal areas above and below).
  const double n = static_cast<double>(m.n()), rc = m.membrane.ring_radius(), r = 0.5 * kBall;
  const double a_in = 0.5 * n * rc * rc * std::sin(2.0 * M_PI / n) - n * kBall * r + M_PI * r * r;
  const double expected = kSigma3 * 2.0 * M_PI * std::sqrt(a_in / M_PI) * kHeight;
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

TEST(BondedBallMembrane, AffineRowsShortenEvenlyWithTheSpecimenAndSlidingEndLoopsMoveOutwards) {
  // Axial motion affine, end loops sliding: whatever the forces, every free ball moves axially
  // at v_b + (v_t - v_b)(z - z_b)/H and every end loop with its platen, while radial forces
  // still move them (a push outwards on all balls). Exact to round-off over 50 steps.
  Membrane m(true, true);
  m.membrane.build();
  m.membrane.set_cell_pressure([](double) { return kSigma3; });
  auto& p = m.system.particles();
  m.system.update_time_step();
  const double dt = m.system.time_step(), v_b = 0.1, v_t = -0.2;  // [m/s]
  const std::vector<dem::Vec3> before = p.position;
  auto& planes = m.system.walls().planes;
  planes[0].velocity = dem::Vec3(0, 0, v_b);
  planes[1].velocity = dem::Vec3(0, 0, v_t);
  const int steps = 50;
  for (int s = 0; s < steps; ++s) {
    m.membrane.follow_platens(v_b, v_t);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const dem::Vec3 e_r = dem::Vec3(p.position[i].x(), p.position[i].y(), 0.0).normalized();
      p.force[i] = 1.0 * e_r + dem::Vec3(0.0, 0.0, 5e-3);  // out (beyond the pressure) and up [N]
    }
    m.membrane.forces();
    m.system.integrate();
    m.system.move_walls();
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double z0 = before[i].z(), moved = p.position[i].z() - z0;
    // Each step follows the field at the ball's current height, so the heights scale by the
    // same factor as the gap between the platens: z - z_b = (z0 - z_b0) (H(t)/H) for free balls.
    const double h_end = kHeight + steps * dt * (v_t - v_b);
    const double expected = z0 < -0.5 * kBall + 1e-12   ? steps * dt * v_b
                            : z0 > kHeight + 0.5 * kBall - 1e-12 ? steps * dt * v_t
                            : (steps * dt * v_b + z0 * h_end / kHeight) - z0;
    EXPECT_NEAR(moved, expected, 1e-9 * std::abs(expected) + 1e-18) << "ball " << i;
    EXPECT_GT(std::hypot(p.position[i].x(), p.position[i].y()), std::hypot(before[i].x(), before[i].y()))
        << "ball " << i;
  }
}

TEST(BondedBallMembrane, PressureOnARoughRingIsThatOnItsEnvelope) {
  // A free row zig-zagged by pulling every other ball in by r_b/2: its polygon grows longer
  // than the envelope's, its area hardly changes. The row's horizontal force stays sigma3 2 pi
  // R_in t, R_in from the area (1e-12: round-off), where equal shares of sigma3 L_in t push
  // several per cent more.
  Membrane m;
  m.membrane.build();
  m.membrane.set_cell_pressure([](double) { return kSigma3; });
  auto& p = m.system.particles();
  const std::size_t n = m.n();
  std::size_t row = 0;
  while (p.flags[p.index_of(row * n)] & dem::ParticleFlags::driven) ++row;
  ++row;  // away from the end loops, so the neighbouring rows are free and round
  for (std::size_t i = 0; i < n; i += 2) {
    dem::Vec3& x = p.position[p.index_of(row * n + i)];
    const double rho = std::hypot(x.x(), x.y()), scale = (rho - 0.25 * kBall) / rho;
    x.x() *= scale;
    x.y() *= scale;
  }
  for (auto& f : p.force) f.setZero();
  m.membrane.forces();
  double polygon = 0.0, area = 0.0, row_force = 0.0, z_lo = 0.0, z_hi = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const dem::Vec3& a = p.position[p.index_of(row * n + i)];
    const dem::Vec3& b = p.position[p.index_of(row * n + (i + 1) % n)];
    polygon += std::hypot(b.x() - a.x(), b.y() - a.y());
    area += 0.5 * (a.x() * b.y() - b.x() * a.y());
    const dem::Vec3& f = p.force[p.index_of(row * n + i)];
    row_force += std::hypot(f.x(), f.y());
    z_lo += p.position[p.index_of((row - 1) * n + i)].z() / static_cast<double>(n);
    z_hi += p.position[p.index_of((row + 1) * n + i)].z() / static_cast<double>(n);
  }
  const double r = 0.5 * kBall, t = 0.5 * (z_hi - z_lo);
  const double a_in = area - polygon * r + M_PI * r * r, l_in = polygon - 2.0 * M_PI * r;
  const double expected = kSigma3 * 2.0 * M_PI * std::sqrt(a_in / M_PI) * t;
  EXPECT_NEAR(row_force / expected, 1.0, 1e-12);
  EXPECT_GT(kSigma3 * l_in * t / expected, 1.03);  // what equal shares of the perimeter would give
}

TEST(BondedBallMembrane, HoopReliefTakesTheStretchOutOfTheStretchedRow) {
  Membrane m;
  m.membrane.build();
  auto& p = m.system.particles();
  const std::size_t n = m.n();
  std::size_t row = 0;  // the first free row
  while (p.flags[p.index_of(row * n)] & dem::ParticleFlags::driven) ++row;
  // Widen that ring within one step so that each in-row bond stretches by 2 % of r_b (the
  // threshold is 1 %): a radial velocity v_r moves neighbours on a circle apart along their
  // chord at v_r chord / R_c, so v_r = gap R_c / (d_b dt) gives a bond increment of exactly `gap`.
  m.system.update_time_step();
  const double r = 0.5 * kBall, gap = 0.02 * r, dt = m.system.time_step();
  const double scale = (kBall + gap) / kBall;
  const double v_r = gap * m.membrane.ring_radius() / (kBall * dt);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = p.index_of(row * n + i);
    dem::Vec3& x = p.position[j];
    const dem::Vec3 e_r = dem::Vec3(x.x(), x.y(), 0.0).normalized();
    x.x() *= scale;
    x.y() *= scale;
    p.velocity[j] = v_r * e_r;
  }
  m.system.update_neighbours();
  m.system.compute_forces();
  m.membrane.forces();  // the bond increments, then the relief check (interval 1)
  EXPECT_EQ(m.membrane.hoop_reliefs(), 1u);
  for (std::size_t k = 0; k < m.membrane.row_count(); ++k)
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = p.index_of(k * n + i);
      EXPECT_DOUBLE_EQ(p.radius[j], k == row ? 1.005 * r : r) << "row " << k;
    }
  // Each in-row bond of the relieved row was stretched by `gap` and lost k (dr_a + dr_b) of it
  // to the relief (1e-12 N: the round-off of the chord of a circle of 5.5 mm).
  const auto& bonds = m.system.boundary_bonds().bonds();
  const auto in_row = [&](dem::GlobalId id) { return id / n == row; };
  std::size_t both = 0;
  for (const auto& b : bonds) {
    if (!in_row(b.a) || !in_row(b.b)) continue;
    EXPECT_NEAR(b.normal_force, kBondStiffness * (gap - 2.0 * 0.005 * r), 1e-12);
    ++both;
  }
  EXPECT_EQ(both, n);
}

TEST(BondedBallMembrane, HoopReliefIgnoresAWrinkledRingWhoseBallsMerelyMovedApart) {
  // Positions set apart without motion: the gaps open by 2 % of r_b but the bonds carry no
  // force, so the ring is not in tension and must not grow (the relief judges the bond forces).
  Membrane m;
  m.membrane.build();
  auto& p = m.system.particles();
  const std::size_t n = m.n();
  std::size_t row = 0;
  while (p.flags[p.index_of(row * n)] & dem::ParticleFlags::driven) ++row;
  const double scale = (kBall + 0.02 * 0.5 * kBall) / kBall;
  for (std::size_t i = 0; i < n; ++i) {
    dem::Vec3& x = p.position[p.index_of(row * n + i)];
    x.x() *= scale;
    x.y() *= scale;
  }
  m.system.update_neighbours();
  m.system.compute_forces();
  m.membrane.forces();
  EXPECT_EQ(m.membrane.hoop_reliefs(), 0u);
}
