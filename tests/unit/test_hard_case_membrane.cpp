// Hard case with the FE membrane (issue "Robustness"): a grain held between a rigid wall and the
// membrane splits into four fragments with the largest overlap a split makes, released over
// 2000 steps. The fragments push the membrane out and fly apart inside the sleeve: no sphere
// crosses the membrane, no triangle folds, no guard fires, and the kinetic energy never exceeds
// the elastic energy the overlaps hold. (No cell pressure: an otherwise empty sleeve under
// pressure would collapse around the single grain, and nothing holds the fragments still.)
#include <gtest/gtest.h>

#include <cstdio>

#include "coupling/fe_membrane_boundary.h"
#include "dem/breakage.h"
#include "dem/guards.h"
#include "dem/system.h"

using namespace demfe;
using dem::Vec3;

TEST(HardCase, SplitWithLargestOverlapNextToTheMembrane) {
  // Sleeve of radius 5 mm and height 6 mm; a grain of 1 mm radius touching a rigid wall (plane
  // x = 3 mm, normal +x) and pressing 1 um into the membrane.
  dem::Material g;
  g.friction = 0.5;
  dem::KernelSettings ks;
  ks.local_damping = 0.7;
  dem::System sys({g}, dem::LinearSpring{}, ks);
  sys.add_particle(Vec3(4.001e-3, 0.0, 3e-3), 1e-3, 0);
  dem::PlaneWall wall;
  wall.name = "inner wall";
  wall.point = Vec3(3e-3, 0, 0);
  wall.normal = Vec3::UnitX();
  sys.walls().planes.push_back(wall);
  membrane_fe::MembraneParameters mp;
  mp.element_size = 1.0e-3;
  mp.damping = 2000.0;
  coupling::SphereMembraneSettings cs;
  cs.normal_stiffness = 1e5;  // [N/m], the automatic value for 100 kPa on 2 mm grains
  coupling::FeMembraneBoundary membrane(mp, cs, 5e-3, 0.0, 6e-3);
  const double dt_membrane = 0.5 * std::min(membrane.stable_time_step(), membrane.contact_time_step());
  sys.settings().max_time_step = dt_membrane;
  sys.update_time_step();
  auto step = [&] {
    sys.update_time_step_if_due();
    sys.update_neighbours();
    sys.compute_forces();
    membrane.contact(sys.particles(), sys.time_step());
    membrane.forces(sys.time());
    sys.integrate();
    membrane.advance(sys.time_step());
    sys.move_walls();
  };
  auto run_checked = [&](int steps, double* kinetic_max) {
    for (int k = 0; k < steps; ++k) {
      step();  // throws MembranePenetration if a sphere crosses the membrane
      if (kinetic_max) *kinetic_max = std::max(*kinetic_max, sys.kinetic_energy());
      if (k % 10 == 0) {
        if (const auto r = dem::check_guards(sys, dem::GuardLimits{})) return r->message(sys.step_count());
        if (membrane.inverted_triangles() > 0) return std::string("inverted membrane");
      }
    }
    return std::string();
  };
  ASSERT_EQ(run_checked(5000, nullptr), "");  // the grain settles against the wall
  sys.particles().enable_breakage_arrays();
  dem::Mat3 directions;
  directions.col(0) = Vec3::UnitZ();  // major: along the sleeve
  directions.col(1) = Vec3::UnitY();
  directions.col(2) = Vec3::UnitX();  // minor: towards the membrane
  dem::split_particle(sys, 0, directions, 4, 2000);
  // Elastic energy of the fragments' mutual overlaps once released: sum over the six pairs of
  // k U^2 / 2 with the series stiffness k_n / 2 of two equal linear springs.
  const auto& p = sys.particles();
  double stored = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double u = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
      if (u > 0.0) stored += 0.25 * g.normal_stiffness * u * u;
    }
  double kinetic_max = 0.0;
  std::string failure;
  ASSERT_NO_THROW(failure = run_checked(30000, &kinetic_max));
  EXPECT_EQ(failure, "");
  double r_max = 0.0;
  for (const Vec3& x : sys.particles().position) r_max = std::max(r_max, std::hypot(x.x(), x.y()));
  std::printf("[ measured ] split next to the membrane: overlap energy %.3g J, largest kinetic %.3g J, at the end "
              "%.3g J, outermost centre at r = %.4g mm, smallest area ratio %.3f\n",
              stored, kinetic_max, sys.kinetic_energy(), 1e3 * r_max, membrane.min_area_ratio());
  EXPECT_EQ(sys.particles().size(), 4u);
  EXPECT_LT(kinetic_max, stored);
  EXPECT_LT(r_max, 5e-3) << "a fragment centre left the sleeve";
  EXPECT_GT(membrane.min_area_ratio(), 0.5);
}
