// Axial shortening of a pressurised sleeve by 20 % (issue "FE membrane", stability acceptance):
// a sleeve of R = 19 mm, L = 76 mm, both rings clamped, inflated by 2 kPa, then the top ring moves
// down by 0.2 L in 0.1 s and holds for 0.05 s, with damping 2 omega0 (omega0 the breathing
// frequency sqrt(4 mu/rho)/R). The axial slack puts the sleeve near the rings into compression.
// Tension-field theory (the default) carries no compression there: those triangles are wrinkled.
// The elastic law instead carries a compressive membrane stress a real sleeve cannot (it would
// wrinkle at a vanishing stress), so it misrepresents the sleeve's stiffness.
// Measured, not asserted: the empty sleeve (no grains to support it) overhangs its rings by about
// 5 mm and forms one circumferential crease (32 edges whose triangles' normals differ by more
// than 90 degrees) under either law -- a pure membrane has no bending stiffness to resist it.
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>
#include <memory>

#include "membrane_fe/membrane.h"
#include "membrane_fe/output.h"
#include "membrane_fe/sleeve.h"
#include "tests/unit/sleeve_fixtures.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double mu = 0.467e6;  // [Pa]
constexpr double H = 0.3e-3;    // [m]
constexpr double R = 0.019;     // [m]
constexpr double L = 0.076;     // [m]
constexpr double rho = 1000.0;  // [kg/m^3]

struct ShorteningRun {
  bool collapsed = false;
  double kinetic_at_end_of_shortening = 0.0, kinetic_max_hold = 0.0, kinetic_end = 0.0;
  double min_area_ratio = 1.0;
  unsigned int wrinkled = 0, slack = 0;
  unsigned int folded = 0, folded_at_rings = 0;  // folded edges away from and next to the rings
  double overhang = 0.0;  // largest distance of a node beyond the ring planes [m]
  double min_stress_2 = 0.0;  // most compressive principal Cauchy stress at the end [Pa]
};

ShorteningRun shorten(Wrinkling wrinkling, Bending bending = Bending::none) {
  const SleeveGeometry g = sleeve_with_segments(R, L, 32);
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, g);
  MembraneParameters p;
  p.young_modulus = 3.0 * mu;
  p.thickness = H;
  p.density = rho;
  p.wrinkling = wrinkling;
  p.bending = bending;
  const double omega0 = std::sqrt(4.0 * mu / rho) / R;
  p.damping = 2.0 * omega0;
  Membrane m(tria, p);
  m.clamp_ring(0);
  m.clamp_ring(1);
  const double pressure = -2.0e3, ramp = 20.0 / omega0;
  m.set_pressure([=](double t) { return pressure * std::min(1.0, t / ramp); });
  const double dt = 0.5 * m.stable_time_step();
  const double t_inflated = 2.0 * ramp, t_shorten = 0.1, t_hold = 0.05;
  const dealii::Tensor<1, 3> v({0.0, 0.0, -0.2 * L / t_shorten});
  ShorteningRun run;
  double t = 0.0;
  bool moving = false;
  try {
    while (t < t_inflated + t_shorten + t_hold) {
      if (!moving && t >= t_inflated && t < t_inflated + t_shorten) {
        m.set_ring_velocity(1, v);
        moving = true;
      }
      if (moving && t >= t_inflated + t_shorten) {
        m.set_ring_velocity(1, dealii::Tensor<1, 3>());
        moving = false;
        run.kinetic_at_end_of_shortening = m.energy().kinetic;
      }
      m.step(t, dt);
      t += dt;
      run.min_area_ratio = std::min(run.min_area_ratio, m.min_area_ratio());
      if (t > t_inflated + t_shorten) run.kinetic_max_hold = std::max(run.kinetic_max_hold, m.energy().kinetic);
    }
  } catch (const std::runtime_error&) {
    run.collapsed = true;
  }
  run.kinetic_end = m.energy().kinetic;
  // Folded (an inverted triangle): the unit normals of two triangles sharing an edge differ by
  // more than 90 degrees. (The normals' radial component is no test: the bulge may overhang the
  // rings, a meridian running back in z.)
  std::map<std::pair<unsigned int, unsigned int>, std::vector<Eigen::Vector3d>> edge_normals;
  for (unsigned int k = 0; k < m.triangles().size(); ++k) {
    const TriangleNodes x = m.triangle_positions(k);
    const Eigen::Vector3d n = (x.col(1) - x.col(0)).cross(x.col(2) - x.col(0)).normalized();
    const auto& tri = m.triangles()[k];
    for (unsigned int e = 0; e < 3; ++e)
      edge_normals[std::minmax(tri[e], tri[(e + 1) % 3])].push_back(n);
  }
  // Nodes are numbered row by row, 32 to a row (make_sleeve); a fold next to a clamped ring is
  // the membrane leaving the ring backwards over it (the empty sleeve mushrooms over its ends).
  const unsigned int rows = m.n_nodes() / 32 - 1;
  auto near_ring = [rows](unsigned int node) { return node / 32 <= 1 || node / 32 + 1 >= rows; };
  for (const auto& [edge, normals] : edge_normals)
    if (normals.size() == 2 && normals[0].dot(normals[1]) < 0.0)
      ++(near_ring(edge.first) || near_ring(edge.second) ? run.folded_at_rings : run.folded);
  for (const auto& x : m.positions()) {
    run.overhang = std::max(run.overhang, -x[2]);
    run.overhang = std::max(run.overhang, x[2] - 0.8 * L);
  }
  for (unsigned int k = 0; k < m.triangles().size(); ++k) {
    const TriangleState s = triangle_state(m, k);
    run.wrinkled += s.state == MembraneState::wrinkled;
    run.slack += s.state == MembraneState::slack;
    run.min_stress_2 = std::min(run.min_stress_2, s.stress_2);
  }
  std::printf("[ measured ] shortening, wrinkling %s, bending %s: collapsed %d, folded edges %u (+%u at the rings), overhang %.3g m, min area ratio %.3f, kinetic end of "
              "shortening %.3g J, max in hold %.3g J, end %.3g J, wrinkled %u, slack %u of %zu, min stress_2 %.3g Pa\n",
              wrinkling == Wrinkling::none ? "none" : "tension field",
              bending == Bending::none ? "none" : "discrete hinge", run.collapsed, run.folded, run.folded_at_rings, run.overhang, run.min_area_ratio,
              run.kinetic_at_end_of_shortening, run.kinetic_max_hold, run.kinetic_end, run.wrinkled, run.slack,
              m.triangles().size(), run.min_stress_2);
  return run;
}

}  // namespace

TEST(Shortening, TensionFieldKeepsTheShortenedSleeveStable) {
  const ShorteningRun run = shorten(Wrinkling::tension_field);
  EXPECT_FALSE(run.collapsed);
  EXPECT_GT(run.min_area_ratio, 0.1);
  // No growth of kinetic energy once the ring stops, and the sleeve comes to rest (measured
  // 3e-12 J at the end against 2e-6 J while moving).
  EXPECT_LE(run.kinetic_max_hold, run.kinetic_at_end_of_shortening * (1.0 + 1e-9));
  EXPECT_LT(run.kinetic_end, 1e-4 * run.kinetic_at_end_of_shortening);
  // The remedy at work: wrinkled triangles (measured 192 of 1344), no compressive principal
  // stress beyond round-off of the relaxed law.
  EXPECT_GT(run.wrinkled, 50u);
  EXPECT_GT(run.min_stress_2, -1e-9 * mu);
}

TEST(Shortening, ElasticLawCarriesCompression) {
  // Without relaxation the same run is also damped to rest, but the sleeve carries a compressive
  // principal Cauchy stress of about -0.25 mu (measured -1.2e5 Pa) near the rings.
  const ShorteningRun run = shorten(Wrinkling::none);
  EXPECT_FALSE(run.collapsed);
  EXPECT_GT(run.min_area_ratio, 0.1);
  EXPECT_LT(run.min_stress_2, -0.1 * mu);
}

TEST(Shortening, HingeBendingOfALatexSleeveLeavesTheRemedyToTheTensionField) {
  // With hinges of D = E H^3/9 = 4.2e-6 N m the run stays stable and comes to rest, but at latex
  // thickness (H/R = 0.016) the bending stiffness is too small to change the outcome: the same
  // crease (measured 32 + 32 folded edges) and the same 192 wrinkled triangles as without.
  const ShorteningRun run = shorten(Wrinkling::tension_field, Bending::discrete_hinge);
  EXPECT_FALSE(run.collapsed);
  EXPECT_LE(run.kinetic_max_hold, run.kinetic_at_end_of_shortening * (1.0 + 1e-9));
  EXPECT_LT(run.kinetic_end, 1e-4 * run.kinetic_at_end_of_shortening);
  EXPECT_GT(run.wrinkled, 50u);
}
