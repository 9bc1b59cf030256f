// Specimen sizes and radius expansion.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "dem/specimen.h"

using namespace demfe::dem;

TEST(Sizes, MonodisperseHitsTheVoidsRatio) {
  const CylinderRegion oedometer{0.015, 0.0, 0.007};
  const auto d = monodisperse_diameters(0.002, oedometer.volume(), 0.90);
  EXPECT_EQ(d.size(), 622u);  // the reference study's 620 spheres of 2 mm at e_0 = 0.90
  double vs = 0.0;
  for (const double x : d) vs += M_PI / 6 * x * x * x;
  EXPECT_NEAR(oedometer.volume() / vs - 1.0, 0.90, 1e-12);
}

TEST(Sizes, ContinuousGradingFollowsTheLogLine) {
  // C_u = 2, d_min = 2 mm: d_max = 8 mm, d50 = 4 mm by mass (reference study: d50 = 4.00 mm).
  const CylinderRegion triaxial{0.025, 0.0, 0.1};
  std::mt19937_64 rng(11);
  const auto d = continuous_grading_diameters(0.002, 2.0, triaxial.volume(), 0.55, rng);
  ParticleStore p;
  for (const double x : d) p.add(Vec3::Zero(), 0.5 * x, 2650.0, 0);
  EXPECT_NEAR(triaxial.volume() / solid_volume(p) - 1.0, 0.55, 1e-12);
  // The study reports 6759 particles; the count of a random draw varies by a few percent.
  EXPECT_NEAR(static_cast<double>(d.size()), 6759.0, 0.08 * 6759.0);
  const auto g = grading_by_mass(p);
  auto passing = [&](double x) {
    double f = 0.0;
    for (const auto& q : g)
      if (q.diameter <= x) f = q.fraction_passing;
    return f;
  };
  // Passing by mass P(d) = 0.1 + 0.5 ln(d/d10)/ln 2, d10 = 2 mm * 2^0.2; sampling noise of a
  // few thousand particles: 0.02.
  for (const double x : {0.0025, 0.004, 0.006})
    EXPECT_NEAR(passing(x), 0.1 + 0.5 * std::log(x / (0.002 * std::pow(2.0, 0.2))) / std::log(2.0), 0.02) << x;
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 0.002 * 0.99);
  EXPECT_LE(*std::max_element(d.begin(), d.end()), 0.008 * 1.01);
}

TEST(Packing, FileRoundTrip) {
  ParticleStore p;
  p.add(Vec3(0.1, -0.2, 0.3), 1e-3, 1.0, 0);
  p.add(Vec3(1.0 / 3.0, 2e-9, 7.0), 2.5e-4, 1.0, 0);
  write_packing("roundtrip.csv", p);
  const auto q = read_packing("roundtrip.csv");
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[1].position, p.position[1]);  // 17 digits: exact
  EXPECT_EQ(q[1].radius, p.radius[1]);
  EXPECT_FALSE(std::filesystem::exists("roundtrip.csv.tmp"));
  EXPECT_THROW(read_packing("no_such_packing.csv"), std::runtime_error);
}

TEST(RadiusExpansion, OedometerSpecimenAtTheTargetWithoutLockedInStress) {
  Material g;
  g.friction = 0.0;  // frictionless generation
  System sys({g, g}, HertzMindlin{}, KernelSettings{});
  const CylinderRegion region{0.015, 0.0, 0.007};
  make_cylinder_container(sys.walls(), region.z_min, region.z_max, region.radius, 1);
  std::mt19937_64 rng(4);
  const auto d = monodisperse_diameters(0.002, region.volume(), 0.90);
  const RadiusExpansionReport rep = expand_radii(sys, d, region, 0, RadiusExpansionSettings{}, rng);
  EXPECT_EQ(rep.particles, d.size());
  EXPECT_NEAR(rep.voids_ratio, 0.90, 0.005);  // the bound
  // Residual mean stress below 1 % of the first load step (1 MPa).
  EXPECT_LT(std::abs(rep.residual_mean_stress), 1e4);
  // Every particle inside the container, overlaps small.
  const auto& p = sys.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LE(std::hypot(p.position[i].x(), p.position[i].y()) + p.radius[i], region.radius + 0.01 * p.radius[i]);
    EXPECT_GE(p.position[i].z() - p.radius[i], -0.01 * p.radius[i]);
    EXPECT_LE(p.position[i].z() + p.radius[i], region.z_max + 0.01 * p.radius[i]);
  }
}
