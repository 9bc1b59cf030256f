// The FE membrane as a lateral boundary (coupling/fe_membrane_boundary.*): the platens support the
// sleeve. An empty sleeve under a small cell pressure collapses inward; its top ring then moves
// down by 20 % of the length at 2 m/s, faster than the slack (tension-field) sleeve next to it
// follows, so the ring overtakes the rows below it and, without support, they would end inside
// the platen. With the platens solid no node within the platen radius ever ends a step beyond a
// platen face, and nodes do come to rest on the faces.
// Also the platen move of one strain increment of the triaxial shear (load_program.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "coupling/fe_membrane_boundary.h"
#include "coupling/load_program.h"
#include "dem/particle_store.h"
#include "dem/state_archive.h"

using namespace demfe;

TEST(FeMembraneBoundary, PlatensSupportTheSleeveWhileItShortens) {
  const double R = 5e-3, L = 10e-3;  // [m]
  membrane_fe::MembraneParameters mp;
  mp.element_size = 1.0e-3;
  mp.damping = 2000.0;
  mp.extra_length = 0.0;  // rings at the platen faces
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

// A sleeve 20 % longer than the specimen (FE membrane/extra length = 0.2) reaches 0.1 L along
// each platen's side. Unloaded, the specimen volume is the ring polygon's area times L exactly
// (the sleeve between its rings is a prism of that polygon; the platen ends within it are taken
// off). Under a cell pressure with no grains the sleeve between the platen edges collapses
// inward while its overlap lies on the platens' sides: no node ever ends a step inside a platen,
// and the overlap nodes rest on the side at r = R.
TEST(FeMembraneBoundary, ALongerSleeveLiesOnThePlatenSides) {
  const double R = 5e-3, L = 10e-3;  // [m]
  membrane_fe::MembraneParameters mp;
  mp.element_size = 0.5e-3;  // rows within the 1 mm overlap
  mp.damping = 2000.0;
  mp.extra_length = 0.2;
  coupling::SphereMembraneSettings cs;
  cs.normal_stiffness = 1e5;
  coupling::FeMembraneBoundary membrane(mp, cs, R, 0.0, L);
  const double overlap = 0.1 * L;
  double ring_z_min = 1.0, ring_z_max = -1.0;
  for (const auto& x : membrane.node_positions()) {
    ring_z_min = std::min(ring_z_min, x[2]);
    ring_z_max = std::max(ring_z_max, x[2]);
  }
  EXPECT_NEAR(ring_z_min, -overlap, 1e-15);
  EXPECT_NEAR(ring_z_max, L + overlap, 1e-15);
  // Polygon of n segments inscribed in the circle: A = (n/2) R^2 sin(2 pi/n); the node count of
  // a ring is the number of nodes at the bottom height.
  unsigned n = 0;
  for (const auto& x : membrane.node_positions()) n += std::abs(x[2] - ring_z_min) < 1e-12 ? 1 : 0;
  const double polygon = 0.5 * n * R * R * std::sin(2.0 * M_PI / n);
  // Round-off only: the volume is a sum of a few thousand products of lengths ~R.
  EXPECT_NEAR(membrane.volume() / (polygon * L), 1.0, 1e-12);

  membrane.set_cell_pressure([](double) { return 2e3; });  // [Pa]
  const double dt = 0.5 * membrane.stable_time_step();
  dem::ParticleStore no_grains;
  double worst = 0.0;
  long on_side = 0;  // node-steps on a platen side, off the rings
  const int steps = static_cast<int>(0.004 / dt);
  for (int k = 0; k < steps; ++k) {
    membrane.follow_platens(0.0, 0.0);
    membrane.contact(no_grains, dt);
    membrane.forces(k * dt);
    membrane.advance(dt);
    for (const auto& x : membrane.node_positions()) {
      const double depth_side = R - std::hypot(x[0], x[1]);
      const double depth_face = std::max(x[2] - L, -x[2]);
      worst = std::max(worst, std::min(depth_side, depth_face));
      const bool ring = std::abs(x[2] - ring_z_min) < 1e-12 || std::abs(x[2] - ring_z_max) < 1e-12;
      if (!ring && depth_face > 0.0 && std::abs(depth_side) < 1e-12) ++on_side;
    }
  }
  EXPECT_LE(worst, 1e-15) << "a node ended a step inside a platen";
  EXPECT_GT(on_side, 0);
  // The sleeve between the edges has collapsed inward: the specimen volume it encloses fell.
  EXPECT_LT(membrane.volume(), 0.9 * polygon * L);
  std::printf("[ measured ] node-steps on the platen sides: %ld, volume ratio %.3f\n", on_side,
              membrane.volume() / (polygon * L));
}

// FE membrane/axial motion = affine: from begin_shear() on, every free node moves along the axis
// with the platens' affine field v_b + (v_t - v_b)(z - z_b)/H. Stepped by central differences
// with the field taken at the start of each step, z_b + s H_n + dt v_t s = z_b + s H_{n+1}: a
// node's fraction s = (z - z_b)/H of the height stays what it was to round-off, and the sleeve
// along a platen's side keeps its distance to that platen's ring. Radially the nodes stay free:
// under a cell pressure with no grains the sleeve between the platen edges still collapses
// inward. Before begin_shear() the same sleeve's nodes move axially under their forces. A
// checkpoint taken in shear restores the prescribed motion: the resumed sleeve steps
// bit-identically with the uninterrupted one.
TEST(FeMembraneBoundary, AffineAxialMotionShortensTheSleeveEvenly) {
  const double R = 5e-3, L = 10e-3, overlap = 0.1 * L;  // [m]
  membrane_fe::MembraneParameters mp;
  mp.element_size = 0.5e-3;
  mp.damping = 2000.0;
  mp.extra_length = 0.2;
  mp.axial_motion = membrane_fe::AxialMotion::affine;
  coupling::SphereMembraneSettings cs;
  cs.normal_stiffness = 1e5;
  coupling::FeMembraneBoundary membrane(mp, cs, R, 0.0, L);
  membrane.set_cell_pressure([](double) { return 2e3; });  // [Pa]
  const double dt = 0.5 * membrane.stable_time_step();
  dem::ParticleStore no_grains;
  const auto step = [&](coupling::FeMembraneBoundary& m, double v_top, int k) {
    m.follow_platens(0.0, v_top);
    m.contact(no_grains, dt);
    m.forces(k * dt);
    m.advance(dt);
  };
  // Consolidation: axially free, the collapsing sleeve moves its nodes along the axis too.
  const auto x0 = membrane.node_positions();
  const int settle = static_cast<int>(0.001 / dt);
  for (int k = 0; k < settle; ++k) step(membrane, 0.0, k);
  double axial_drift = 0.0;
  for (std::size_t n = 0; n < x0.size(); ++n)
    axial_drift = std::max(axial_drift, std::abs(membrane.node_positions()[n][2] - x0[n][2]));
  EXPECT_GT(axial_drift, 1e-6) << "before shear the nodes should move axially under their forces";

  membrane.begin_shear();
  const auto x1 = membrane.node_positions();
  const double speed = 0.2 * L / 0.001;  // top platen down by 0.2 L over 1 ms [m/s]
  const int shorten = static_cast<int>(0.001 / dt);
  double z_top = L, worst_fraction = 0.0, worst_overlap = 0.0, radial_move = 0.0;
  std::vector<dealii::Point<3>> saved_positions;
  dem::StateWriter checkpoint;
  for (int k = 0; k < shorten; ++k) {
    if (k == shorten / 2) {
      membrane.save(checkpoint);
      saved_positions = membrane.node_positions();
    }
    step(membrane, -speed, settle + k);
    z_top -= speed * dt;
  }
  for (std::size_t n = 0; n < x1.size(); ++n) {
    const auto& x = membrane.node_positions()[n];
    radial_move = std::max(radial_move, std::hypot(x1[n][0], x1[n][1]) - std::hypot(x[0], x[1]));
    if (x1[n][2] > L)  // along the top platen's side: moves with it
      worst_overlap = std::max(worst_overlap, std::abs((x[2] - z_top) - (x1[n][2] - L)));
    else if (x1[n][2] < 0.0)  // along the bottom platen's side, which stands still
      worst_overlap = std::max(worst_overlap, std::abs(x[2] - x1[n][2]));
    else
      worst_fraction = std::max(worst_fraction, std::abs(x[2] / z_top - x1[n][2] / L));
  }
  // Round-off of a few thousand steps of increments ~1e-8 m on heights ~1e-2 m.
  EXPECT_LT(worst_fraction, 1e-12);
  EXPECT_LT(worst_overlap, 1e-15 + 1e-12 * L);
  EXPECT_GT(radial_move, 0.1 * overlap) << "the nodes should stay radially free";

  // Resume from the mid-shear checkpoint into a fresh boundary of the same scene.
  coupling::FeMembraneBoundary resumed(mp, cs, R, 0.0, L);
  resumed.set_cell_pressure([](double) { return 2e3; });
  dem::StateReader in(checkpoint.bytes());
  resumed.load(in);
  ASSERT_EQ(resumed.node_positions().size(), saved_positions.size());
  for (int k = shorten / 2; k < shorten; ++k) step(resumed, -speed, settle + k);
  double difference = 0.0;
  for (std::size_t n = 0; n < x1.size(); ++n)
    difference = std::max(difference, (resumed.node_positions()[n] - membrane.node_positions()[n]).norm());
  EXPECT_EQ(difference, 0.0) << "the resumed sleeve should step bit-identically";
  std::printf("[ measured ] axial drift before shear %.3g m; largest fraction error %.3g; radial move %.3g m\n",
              axial_drift, worst_fraction, radial_move);
}

// The platen move of one strain increment (coupling::increment_platen_speed): simulated step by
// step it arrives on the goal without passing it, never exceeds the speed cap or the
// acceleration bound, and takes the closed-form time of a triangular (short move) or
// trapezoidal (long move) speed profile.
TEST(StrainIncrement, PlatenMoveStopsOnTheGoalInTheClosedFormTime) {
  const double a = 100.0, v_max = 0.05, dt = 2.5e-7;  // [m/s^2], [m/s], [s]
  for (const double s : {1.6e-6, 1e-5, 1e-4}) {       // v_max^2/a = 2.5e-5 m: two short, one long
    double x = 0.0, v = 0.0, dv_max = 0.0, v_peak = 0.0;
    long steps = 0;
    while (s - x > 1e-9 * s && steps < 100000000) {
      const double v_new = coupling::increment_platen_speed(s - x, v, v_max, a, dt);
      dv_max = std::max(dv_max, v_new - v);
      v = v_new;
      v_peak = std::max(v_peak, v);
      x += v * dt;
      ++steps;
    }
    const double t_exact = s < v_max * v_max / a ? 2.0 * std::sqrt(s / a) : s / v_max + v_max / a;
    EXPECT_LE(x, s * (1.0 + 1e-12)) << "passed the goal, move " << s;
    EXPECT_GE(x, s * (1.0 - 1e-9)) << "move " << s;
    EXPECT_LE(v_peak, v_max * (1.0 + 1e-12));
    EXPECT_LE(dv_max, a * dt * (1.0 + 1e-9));
    // The discrete profile lags the continuous one by a few steps at the start and the end
    // (the last approach under sqrt(2 a s) takes a handful of steps): 20 steps allowed.
    EXPECT_NEAR(steps * dt, t_exact, 20.0 * dt) << "move " << s;
    std::printf("[ measured ] move %.3g m: %ld steps, %.6g s (closed form %.6g s)\n", s, steps, steps * dt, t_exact);
  }
  EXPECT_EQ(coupling::increment_platen_speed(0.0, 0.01, v_max, a, dt), 0.0);
  EXPECT_EQ(coupling::increment_platen_speed(-1e-9, 0.01, v_max, a, dt), 0.0);
}
