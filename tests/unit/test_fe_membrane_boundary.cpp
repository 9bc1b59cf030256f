// The FE membrane as a lateral boundary (coupling/fe_membrane_boundary.*): the platens support the
// sleeve. An empty sleeve under a small cell pressure collapses inward; its top ring then moves
// down by 20 % of the length at 2 m/s, faster than the slack (tension-field) sleeve next to it
// follows, so the ring overtakes the rows below it and, without support, they would end inside
// the platen. With the platens solid no node within the platen radius ever ends a step beyond a
// platen face, and nodes do come to rest on the faces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "coupling/fe_membrane_boundary.h"
#include "dem/particle_store.h"

using namespace demfe;

TEST(FeMembraneBoundary, PlatensSupportTheSleeveWhileItShortens) {
  const double R = 5e-3, L = 10e-3;  // [m]
  membrane_fe::MembraneParameters mp;
  mp.element_size = 1.0e-3;
  mp.damping = 2000.0;
  coupling::SphereMembraneSettings cs;
  cs.normal_stiffness = 1e5;
  coupling::FeMembraneBoundary membrane(mp, cs, R, 0.0, L);
  membrane.set_cell_pressure([](double) { return 2e3; });  // [Pa]
  const double dt = 0.5 * membrane.stable_time_step();
  // Top ring down by 0.2 L over 1 ms (2 m/s), then held for 5 ms.
  const double speed = 0.2 * L / 0.001;
  dem::ParticleStore no_grains;
  double z_top = L, worst = 0.0;
  long resting = 0;  // node-steps on a platen face, off the rings
  const int shorten = static_cast<int>(0.001 / dt), hold = static_cast<int>(0.005 / dt);
  for (int k = 0; k < shorten + hold; ++k) {
    const double v = k < shorten ? -speed : 0.0;
    membrane.follow_platens(0.0, v);
    membrane.contact(no_grains, dt);
    membrane.forces(k * dt);
    membrane.advance(dt);
    z_top += v * dt;
    // Exact: a node beyond a face is put back on it.
    for (const auto& x : membrane.node_positions()) {
      const double r = std::hypot(x[0], x[1]);
      if (r >= R) continue;
      worst = std::max({worst, x[2] - z_top, -x[2]});
      if (r < R - 1e-6 && (std::abs(x[2] - z_top) < 1e-12 || std::abs(x[2]) < 1e-12)) ++resting;
    }
  }
  EXPECT_NEAR(z_top, 0.8 * L, speed * dt);
  EXPECT_LE(worst, 1e-15) << "a node within the platen radius ended a step inside a platen";
  // The support did act: sleeve nodes off the rings came to rest on a platen face.
  EXPECT_GT(resting, 0);
  std::printf("[ measured ] node-steps resting on the platen faces: %ld\n", resting);
}
