// Specimen measurements against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/measurements.h"

using namespace demfe::dem;

TEST(Voxel, AgreesWithVolumesWithoutOverlap) {
  // 200 non-overlapping spheres of 2 mm on a jittered lattice in a 30 mm x 7 mm cylinder; cells
  // of d/12 as in the reference study. 0.5 %: the bound for the voxel method.
  ParticleStore p;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 1e-3, sp = 2.2e-3;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int k = 0; k < 3; ++k) {
        const Vec3 x(i * sp, j * sp, 1.1e-3 + k * sp);
        if (std::hypot(x.x(), x.y()) + r > 0.015) continue;
        p.add(x + 0.05e-3 * Vec3(u(rng), u(rng), u(rng)), r * (1.0 + 0.05 * u(rng)), 2650.0, 0);
      }
  const CylinderRegion region{0.015, 0.0, 0.007};
  const VoxelCount v = voxel_count(p, region, 2e-3 / 12.0);
  const double e_volume = region.volume() / solid_volume(p) - 1.0;
  EXPECT_NEAR(v.solid_volume() / solid_volume(p), 1.0, 0.005);
  EXPECT_NEAR(v.voids_ratio() / e_volume, 1.0, 0.005);
}

TEST(Voxel, CountsOverlapOnce) {
  // Two spheres of radius R at distance d overlap in a lens of volume
  //   V_lens = pi (2R - d)^2 (d + 4R) / 12.
  ParticleStore p;
  const double R = 1e-3, d = 1.2e-3;
  p.add(Vec3(-0.5 * d, 0, 2e-3), R, 1.0, 0);
  p.add(Vec3(0.5 * d, 0, 2e-3), R, 1.0, 0);
  const double lens = M_PI * std::pow(2 * R - d, 2) * (d + 4 * R) / 12.0;
  const double union_volume = solid_volume(p) - lens;
  const VoxelCount v = voxel_count(p, CylinderRegion{0.004, 0.0, 0.004}, R / 60.0);
  // Cells of R/60: the surface discretisation error is below 0.2 % of the volume.
  EXPECT_NEAR(v.solid_volume() / union_volume, 1.0, 0.002);
  EXPECT_GT(std::abs(v.solid_volume() - solid_volume(p)), 0.5 * lens);
}

TEST(Voxel, MarksExactlyTheCellsWhoseCentreLiesInASphere) {
  // The count finds each sphere's cells run by run along a row; the definition tests every cell.
  // Overlapping spheres of radii spread 1:20, some reaching beyond the region: the counts must be
  // equal, cell for cell (no tolerance: both apply the same test to the same cell centres).
  ParticleStore p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), s(0.0, 1.0);
  for (int q = 0; q < 300; ++q)
    p.add(Vec3(0.0055 * u(rng), 0.0055 * u(rng), 0.0035 + 0.004 * u(rng)), 5e-5 + 9.5e-4 * s(rng), 2650.0, 0);
  const CylinderRegion region{0.005, 0.0, 0.007};
  const double cell = 1e-4;  // 100 x 100 x 70 cells, 1 to 20 per smallest diameter
  const VoxelCount v = voxel_count(p, region, cell);
  const long nxy = static_cast<long>(std::ceil(2.0 * region.radius / cell));
  const long nz = static_cast<long>(std::ceil((region.z_max - region.z_min) / cell));
  std::size_t expected = 0;
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < nxy; ++j)
      for (long i = 0; i < nxy; ++i) {
        const Vec3 c(-region.radius + (i + 0.5) * cell, -region.radius + (j + 0.5) * cell, (k + 0.5) * cell);
        if (c.z() > region.z_max || c.x() * c.x() + c.y() * c.y() > region.radius * region.radius) continue;
        for (std::size_t q = 0; q < p.size(); ++q) {
          const Vec3 d = c - p.position[q];
          if (d.x() * d.x() + d.y() * d.y() + d.z() * d.z() <= p.radius[q] * p.radius[q]) {
            ++expected;
            break;
          }
        }
      }
  EXPECT_GT(expected, 50000u);  // the test spans many cells
  EXPECT_EQ(v.solid_cells, expected);
}

namespace {
// Area of the star of a disc of radius s whose centre is at distance c > s from the origin
// (the convex hull of the origin and the disc): two tangent triangles, L s with L = sqrt(c^2 - s^2),
// plus the disc sector beyond them, (pi - beta) s^2 with beta = acos(s/c).
double hull_area(double c, double s) {
  return std::sqrt(c * c - s * s) * s + (M_PI - std::acos(s / c)) * s * s;
}
}  // namespace

TEST(Envelope, SphereOnTheAxisAndSphereBesideIt) {
  const double a = 1e-3, cell = a / 6.0;
  // On the axis the envelope is the sphere: midpoint slices of a parabola err by h^2/(8 a^2)
  // relative (3.5e-3 at h = a/6); sectors are exact.
  ParticleStore p;
  p.add(Vec3(0, 0, 0), a, 1.0, 0);
  const double sphere = 4.0 / 3.0 * M_PI * a * a * a;
  EXPECT_NEAR(envelope_volume(p, -a, a, cell, 0.0) / sphere, 1.0, 0.004);
  // Off the axis (centre at c = 3a) each slice holds the convex hull of the axis and the cut;
  // reference: the same slices' exact hull areas. Sectors err at the tangent rays, where the
  // far intersection has an infinite slope: within 1 % at arcs of a/6.
  ParticleStore q;
  const double c = 3.0 * a;
  q.add(Vec3(c * std::cos(0.7), c * std::sin(0.7), 0), a, 1.0, 0);
  const int n = 12;
  double exact = 0.0;
  for (int k = 0; k < n; ++k) {
    const double z = -a + (k + 0.5) * 2.0 * a / n;
    exact += hull_area(c, std::sqrt(a * a - z * z)) * 2.0 * a / n;
  }
  const double v = envelope_volume(q, -a, a, 2.0 * a / n, 0.0);
  EXPECT_NEAR(v / exact, 1.0, 0.01);
  EXPECT_GT(v, 1.5 * sphere);  // the shadow between the axis and the grain counts (about 2/3 of it)
  // A grain hidden behind another along every ray adds nothing.
  q.add(Vec3(0.5 * c * std::cos(0.7), 0.5 * c * std::sin(0.7), 0), 0.25 * a, 1.0, 0);
  EXPECT_DOUBLE_EQ(envelope_volume(q, -a, a, 2.0 * a / n, 0.0), v);
  EXPECT_THROW(envelope_volume(q, a, a, cell, 0.0), std::invalid_argument);
  EXPECT_THROW(envelope_volume(q, -a, a, cell, -a), std::invalid_argument);
}

TEST(Envelope, BallRollingOverASleeveOfGrains) {
  // Touching grains of radius a on a square lattice wrapped round a cylinder (centres at
  // radius R_c, 48 around, 10 high). A ball of radius 2a resting on four of them sits with its
  // centre sqrt((3a)^2 - 2a^2) = sqrt(7) a out from their plane, so the envelope dips from the
  // grain tops (R_c + a) to (sqrt(7) - 2) a = 0.646 a in the hollows. The rolled surface lies
  // between those radii everywhere: the volume between pi (R_c + 0.646 a)^2 H and
  // pi (R_c + a)^2 H (H: the middle 6 rows, clear of the ends). With no ball, rays slip
  // between the grains and the envelope is lower than with it.
  const double a = 1e-3;
  const int around = 48;
  const double Rc = around * 2.0 * a / (2.0 * M_PI);  // arc spacing 2a (chord slightly less)
  ParticleStore p;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < around; ++j) {
      const double phi = 2.0 * M_PI * j / around;
      p.add(Vec3(Rc * std::cos(phi), Rc * std::sin(phi), (2 * k + 1) * a), a, 1.0, 0);
    }
  const double z0 = 4.0 * a, z1 = 16.0 * a, H = z1 - z0;
  const double v = envelope_volume(p, z0, z1, a / 6.0, 2.0 * a);
  EXPECT_GT(v, M_PI * std::pow(Rc + (std::sqrt(7.0) - 2.0) * a, 2) * H);
  EXPECT_LT(v, M_PI * std::pow(Rc + a, 2) * H);
  EXPECT_LT(envelope_volume(p, z0, z1, a / 6.0, 0.0), v);
}

TEST(Envelope, SkippingInnerGrainsKeepsEveryRay) {
  // envelope_volume covers the grains outermost first and skips those that cannot reach past
  // the envelope found so far. A random packing of 400 grains of two sizes filling a cylinder,
  // against every ray tested against every grain (the same rays: n_theta from the outermost
  // reach, n_z from the height). The two must agree to round-off in the final sum (1e-12): a
  // grain skipped wrongly would lower a ray by up to the cell size.
  ParticleStore p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (p.size() < 400) {
    const double r = u(rng) < 0.5 ? 0.5e-3 : 1e-3;
    const double rho = 8e-3 * std::sqrt(u(rng)), phi = 2.0 * M_PI * u(rng);
    p.add(Vec3(rho * std::cos(phi), rho * std::sin(phi), 20e-3 * u(rng)), r, 2650.0, 0);
  }
  const double z0 = 0.0, z1 = 20e-3, cell = 0.25e-3, ball = 2e-3;
  double r_outer = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    r_outer = std::max(r_outer, std::hypot(p.position[i].x(), p.position[i].y()) + p.radius[i] + ball);
  const long n_theta = static_cast<long>(std::ceil(2.0 * M_PI * r_outer / cell));
  const long n_z = static_cast<long>(std::ceil((z1 - z0) / cell));
  const double d_theta = 2.0 * M_PI / n_theta, d_z = (z1 - z0) / n_z;
  double v = 0.0;
  for (long k = 0; k < n_z; ++k)
    for (long m = 0; m < n_theta; ++m) {
      const double z = z0 + (k + 0.5) * d_z, theta = (m + 0.5) * d_theta;
      double r_ray = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double a = p.radius[i] + ball, dz = z - p.position[i].z();
        if (dz * dz >= a * a) continue;
        const double s2 = a * a - dz * dz, rc = std::hypot(p.position[i].x(), p.position[i].y());
        const double phi = std::atan2(p.position[i].y(), p.position[i].x());
        const double sn = rc * std::sin(theta - phi), disc = s2 - sn * sn;
        if (disc >= 0.0) r_ray = std::max(r_ray, rc * std::cos(theta - phi) + std::sqrt(disc));
      }
      const double r_ball = std::max(0.0, r_ray - ball);
      v += 0.5 * r_ball * r_ball * d_theta * d_z;
    }
  EXPECT_NEAR(envelope_volume(p, z0, z1, cell, ball) / v, 1.0, 1e-12);
}

namespace {
// A vertical column of `count` spheres of radius r on the bottom platen (z = 0), every contact
// overlapping by 2U: grain–grain and grain–platen contacts share one series stiffness kn.
struct Column {
  static constexpr double r = 1e-3, U = 1e-6;
  Material m;
  System sys;
  double kn;
  explicit Column(int count) : sys({m}, LinearSpring{}, settings()), kn(LinearSpring::pair(m, m).kn) {
    for (int k = 0; k < count; ++k) sys.add_particle(Vec3(0, 0, r - 2 * U + k * (2 * r - 2 * U)), r, 0);
  }
  static KernelSettings settings() {
    KernelSettings s;
    s.local_damping = 0.0;
    return s;
  }
};
}  // namespace

TEST(Stress, AverageAndMeasurementSphereOfAUniaxialChain) {
  // A column of 5 touching spheres between two platens pressed with force F: the average
  // stress over the column's bounding volume is F * height / V along z and zero across.
  Column column(5);
  System& sys = column.sys;
  const double r = Column::r, U = Column::U, kn = column.kn;
  PlaneWall bottom, top;
  top.point = Vec3(0, 0, 2 * (r - 2 * U) + 4 * (2 * r - 2 * U));
  top.normal = -Vec3::UnitZ();
  sys.walls().planes = {bottom, top};
  sys.compute_forces();
  const double F = kn * 2.0 * U;
  ASSERT_NEAR(-sys.walls().planes[0].force.z(), F, 1e-9 * F);
  const double H = top.point.z(), V = 1e-6;
  const Mat3 sigma = average_stress(sys, V);
  EXPECT_NEAR(sigma(2, 2), F * H / V, 1e-9 * F * H / V);
  EXPECT_NEAR(sigma(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(coordination_number(sys), 2.0 * 4 / 5, 1e-12);
  // Measurement sphere: one of radius r on the middle particle holds all of it and, of each
  // neighbour (centre 2r - 2U away), the lens of two spheres of radius r: two caps of height U,
  // 2 pi U^2 (3r - U)/3. The middle particle and both neighbours carry V_p sigma_p = 2 (r - U) F.
  const double Vp = 4.0 / 3.0 * M_PI * r * r * r;
  const double lens = 2.0 * M_PI * U * U * (3.0 * r - U) / 3.0;
  const Mat3 by_volume = measurement_sphere_stress(sys, sys.particles().position[2], r);
  const double expected_by_volume = (1.0 + 2.0 * lens / Vp) * 2.0 * (r - U) * F / Vp;
  EXPECT_NEAR(by_volume(2, 2), expected_by_volume, 1e-9 * expected_by_volume);
  EXPECT_NEAR(by_volume(0, 0), 0.0, 1e-12);
  // A sphere holding the whole column: V_S sigma = sum_p V_p sigma_p = V sigma_average, here F H.
  const double Rs = 10.0 * r;
  const Mat3 whole = measurement_sphere_stress(sys, Vec3(0, 0, 0.5 * H), Rs);
  EXPECT_NEAR(whole(2, 2) * 4.0 / 3.0 * M_PI * Rs * Rs * Rs, F * H, 1e-9 * F * H);
  EXPECT_THROW(measurement_sphere_stress(sys, Vec3::Zero(), 0.0), std::invalid_argument);
}

TEST(Stress, BoundaryBallsAreLeftOutOfTheSpecimen) {
  // The column of the test above pressed from the top by a fixed boundary ball (a ball of the
  // bonded-ball membrane) instead of a platen; a second boundary ball overlaps the first and the
  // bottom platen. Boundary balls touch no wall and no other boundary ball; the measurements see
  // five grains, the contact with the ball counting like a wall contact: sigma_zz V = F H with H
  // the height of that contact point, coordination 2 * 4 / 5.
  Column column(6);
  System& sys = column.sys;
  const double r = Column::r, U = Column::U, kn = column.kn;
  const std::size_t ball = 5;
  const std::size_t other = sys.add_particle(Vec3(1.5 * r, 0, 11.5 * r), r, 0);
  const std::size_t low = sys.add_particle(Vec3(5 * r, 0, 0.5 * r), r, 0);
  auto& p = sys.particles();
  for (const std::size_t i : {ball, other, low}) p.flags[i] |= ParticleFlags::boundary;
  p.flags[ball] |= ParticleFlags::fixed;
  PlaneWall bottom;
  sys.walls().planes = {bottom};
  sys.compute_forces();
  EXPECT_EQ(sys.contact_count(), 5u);  // 4 grain–grain, 1 grain–ball
  EXPECT_EQ(sys.wall_contact_count(), 1u);  // the bottom grain only
  const double F = kn * 2.0 * U;
  ASSERT_NEAR(-sys.walls().planes[0].force.z(), F, 1e-9 * F);
  const double H = r - 2 * U + 4 * (2 * r - 2 * U) + r - U, V = 1e-6;
  EXPECT_NEAR(average_stress(sys, V)(2, 2), F * H / V, 1e-9 * F * H / V);
  const double Rs = 10.0 * r;
  const Mat3 whole = measurement_sphere_stress(sys, Vec3(0, 0, 0.5 * H), Rs);
  EXPECT_NEAR(whole(2, 2) * 4.0 / 3.0 * M_PI * Rs * Rs * Rs, F * H, 1e-9 * F * H);
  EXPECT_NEAR(coordination_number(sys), 2.0 * 4 / 5, 1e-12);
  EXPECT_EQ(p.grain_count(), 5u);
  EXPECT_NEAR(solid_volume(p), 5 * 4.0 / 3.0 * M_PI * r * r * r, 1e-20);
  EXPECT_EQ(grading_by_number(p).size(), 5u);
}

TEST(Grading, ByMassAndByNumber) {
  ParticleStore p;
  p.add(Vec3::Zero(), 0.5e-3, 1.0, 0);  // d = 1 mm
  p.add(Vec3::Ones(), 1e-3, 1.0, 0);    // d = 2 mm (8x the volume)
  const auto m = grading_by_mass(p), n = grading_by_number(p);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m[0].diameter, 1e-3);
  EXPECT_NEAR(m[0].fraction_passing, 1.0 / 9.0, 1e-15);
  EXPECT_NEAR(n[0].fraction_passing, 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(m[1].fraction_passing, 1.0);
  EXPECT_NEAR(total_surface_area(p), 4 * M_PI * (0.25e-6 + 1e-6), 1e-18);
}

TEST(InertialNumber, DensityScalingAndTheQuasiStaticSpeed) {
  // Two grains of 1 and 3 mm diameter and a boundary ball (left out): mean diameter 2 mm. With
  // the small grain's inertial mass raised 9 times (density scaling), the inertial density is
  // rho (9 V_1 + V_3)/(V_1 + V_3) = rho (9 + 27)/(1 + 27) = 9/7 rho: exact sums, so 1e-12.
  ParticleStore p;
  const double rho = 2650.0;
  p.add(Vec3(0, 0, 0), 0.5e-3, rho, 0);
  p.add(Vec3(1e-2, 0, 0), 1.5e-3, rho, 0);
  const std::size_t ball = p.add(Vec3(0, 1e-2, 0), 5e-3, 10.0 * rho, 0);
  p.flags[ball] |= ParticleFlags::boundary;
  EXPECT_NEAR(mean_grain_diameter(p), 2e-3, 1e-15);
  EXPECT_NEAR(inertial_density(p), rho, 1e-12 * rho);
  p.set_inertia_scale(0, 9.0);
  EXPECT_NEAR(inertial_density(p), 9.0 / 7.0 * rho, 1e-12 * rho);
  // I = rate d sqrt(rho/p): 1/s, 2 mm, 2650 kg/m^3, 100 kPa gives 2e-3 sqrt(0.0265) = 3.256e-4;
  // the sign of the rate (loading or unloading) does not enter.
  EXPECT_NEAR(inertial_number(-1.0, 2e-3, rho, 1e5), 2e-3 * std::sqrt(rho / 1e5), 1e-15);
  EXPECT_EQ(mean_grain_diameter(ParticleStore()), 0.0);
  EXPECT_EQ(inertial_density(ParticleStore()), 0.0);
}
