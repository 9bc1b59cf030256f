// Hoop-tension relief (Membrane::relieve_hoop_tension, judged by the stretch, and
// relieve_hoop_tension_by_force, judged by the tension): a sleeve widened uniformly carries a hoop
// tension that the relief removes step by step, leaving its axial state and its local stretches
// alone, and a checkpointed membrane rebuilds its grown reference exactly; the pressure correction
// takes that tension out of the loading instead, and its membrane-tension form all the sleeve's
// tension, the meridional part over a bulge included.
#include <gtest/gtest.h>

#include <deal.II/grid/tria.h>

#include <cmath>
#include <vector>

#include "membrane_fe/membrane.h"
#include "membrane_fe/sleeve.h"
#include "tests/unit/sleeve_fixtures.h"

using namespace demfe::membrane_fe;

namespace {

constexpr double R = 0.008, L = 0.016;  // [m]

std::unique_ptr<Membrane> sleeve() {
  dealii::Triangulation<2, 3> tria;
  make_sleeve(tria, sleeve_with_segments(R, L, 32));
  MembraneParameters p;
  p.young_modulus = 1.4e7;
  p.wrinkling = Wrinkling::none;  // the elastic law, so that a relieved hoop shows as compression
  return std::make_unique<Membrane>(tria, p);
}

// The sleeve widened radially by `lambda` (hoop stretch lambda, axial stretch 1).
void widen(Membrane& m, double lambda) {
  std::vector<dealii::Point<3>> x = m.reference_positions();
  for (auto& p : x) p = dealii::Point<3>(lambda * p[0], lambda * p[1], p[2]);
  m.set_positions(x);
}

// Net radial force of the nodal forces (internal and pressure) on the nodes at heights in
// [z_low, z_high] [N] (inward when the hoop is in tension).
double radial_internal_force(Membrane& m, double z_low = -1.0, double z_high = 1.0) {
  m.compute_forces(0.0);
  double f = 0.0;
  for (unsigned int a = 0; a < m.n_nodes(); ++a) {
    const auto& x = m.positions()[a];
    if (x[2] < z_low || x[2] > z_high) continue;
    const double r = std::hypot(x[0], x[1]);
    f += (m.forces()[a][0] * x[0] + m.forces()[a][1] * x[1]) / r;
  }
  return f;
}

}  // namespace

TEST(HoopRelief, GrowsTheBandsUntilTheHoopStretchIsWithinTheThreshold) {
  // Stretch 1.03, threshold 1 %, increments of 0.5 %: the k-th relief leaves 1.03/1.005^k, which
  // first falls below 1.01 at k = 4 (1.0097); every band grows together (uniform widening).
  auto m = sleeve();
  widen(*m, 1.03);
  const double band = 2.0 * M_PI * R / 32.0;
  const double f0 = radial_internal_force(*m);
  EXPECT_LT(f0, 0.0);  // hoop tension pulls the nodes in
  unsigned int reliefs = 0;
  while (m->relieve_hoop_tension(0.01, 0.005, band) > 0) ++reliefs;
  EXPECT_EQ(reliefs, 4u);
  for (const double g : m->hoop_growth()) EXPECT_NEAR(g, std::pow(1.005, 4), 1e-12);
  // What is left of the hoop tension: an incompressible neo-Hookean sleeve at hoop stretch l
  // (axial 1) carries the hoop force per axial length N = mu H (l^2 - l^-2)/l (Cauchy stress
  // mu (l^2 - l^-2) times the current thickness H/l); grown by g it is the same at the elastic
  // stretch l/g. The net radial pull 2 pi L N scales with N, so the ratio is N(l_e)/N(l).
  // 1 %: the polygonal sleeve's chords and the hoop direction taken at the centroids.
  const double le = 1.03 / std::pow(1.005, 4);
  auto tension = [](double l) { return (l * l - 1.0 / (l * l)) / l; };
  const double expected = tension(le) / tension(1.03);
  EXPECT_NEAR(radial_internal_force(*m) / f0, expected, 0.01 * expected);
  EXPECT_LT(radial_internal_force(*m) / f0, 0.4);
}

TEST(HoopRelief, LeavesUnstretchedBandsAndTheAxialStateAlone) {
  // Only the lower half widened (nodes below L/2 at stretch 1.03, the rest at rest): the upper
  // bands do not grow; an axial stretch alone grows nothing.
  auto m = sleeve();
  std::vector<dealii::Point<3>> x = m->reference_positions();
  for (auto& p : x)
    if (p[2] < 0.5 * L - 1e-9) p = dealii::Point<3>(1.03 * p[0], 1.03 * p[1], p[2]);
  m->set_positions(x);
  const double band = 2.0 * M_PI * R / 32.0;
  EXPECT_GT(m->relieve_hoop_tension(0.01, 0.005, band), 0u);
  for (unsigned int t = 0; t < m->triangles().size(); ++t) {
    double zc = 0.0;
    for (const unsigned int a : m->triangles()[t]) zc += m->reference_positions()[a][2] / 3.0;
    if (zc > 0.5 * L + band) {
      EXPECT_EQ(m->hoop_growth()[t], 1.0) << "triangle " << t;
    }
  }
  auto axial = sleeve();
  std::vector<dealii::Point<3>> y = axial->reference_positions();
  for (auto& p : y) p = dealii::Point<3>(p[0], p[1], 1.2 * p[2]);
  axial->set_positions(y);
  EXPECT_EQ(axial->relieve_hoop_tension(0.01, 0.005, band), 0u);
}

TEST(HoopRelief, StateRoundTripRebuildsTheGrownReference) {
  auto m = sleeve();
  widen(*m, 1.03);
  const double band = 2.0 * M_PI * R / 32.0;
  m->relieve_hoop_tension(0.01, 0.005, band);
  m->relieve_hoop_tension(0.01, 0.005, band);
  m->compute_forces(0.0);
  const MembraneRunState s = m->state();
  auto fresh = sleeve();
  fresh->set_state(s);
  fresh->compute_forces(0.0);
  for (unsigned int a = 0; a < m->n_nodes(); ++a)
    for (int i = 0; i < 3; ++i) EXPECT_EQ(fresh->forces()[a][i], m->forces()[a][i]);
  MembraneRunState bad = s;
  bad.hoop_growth.pop_back();
  EXPECT_THROW(fresh->set_state(bad), std::invalid_argument);
}

// The relief judged by the hoop tension (Membrane::relieve_hoop_tension_by_force). The sleeve
// widened by 1.03 carries the hoop force per length N(l) = mu H (l^2 - l^-2)/l at the elastic hoop
// stretch l (above); after k reliefs of 0.5 % l_k = 1.03/1.005^k. With the pressure set so that
// the tolerance 0.01 p r lies halfway between N(l_2) and N(l_3) (r = 1.03 R, the nodes do not
// move), the bands grow exactly three times: N(l_2) is 14 % above that level and N(l_3) 14 %
// below, far beyond the 1 % by which the polygonal sleeve's tension differs from N. At zero
// pressure nothing grows, and only the widened half of a half-widened sleeve grows.
TEST(HoopRelief, ByForceGrowsTheBandsUntilTheirTensionIsWithinTheToleranceOfThePressure) {
  auto m = sleeve();
  widen(*m, 1.03);
  const double band = 2.0 * M_PI * R / 32.0, tolerance = 0.01;
  const double mu = m->material().shear_modulus(), H = m->parameters().thickness;
  auto force = [&](double l) { return mu * H * (l * l - 1.0 / (l * l)) / l; };  // [N/m]
  const double l2 = 1.03 / std::pow(1.005, 2), l3 = 1.03 / std::pow(1.005, 3);
  const double p = 0.5 * (force(l2) + force(l3)) / (tolerance * 1.03 * R);  // [Pa]
  EXPECT_EQ(m->relieve_hoop_tension_by_force(tolerance, 0.005, band, 0.0), 0u);
  EXPECT_EQ(m->relieve_hoop_tension_by_force(tolerance, 0.005, band, -p), 0u);
  unsigned int reliefs = 0;
  while (m->relieve_hoop_tension_by_force(tolerance, 0.005, band, p) > 0 && reliefs < 100) ++reliefs;
  EXPECT_EQ(reliefs, 3u);
  for (const double g : m->hoop_growth()) EXPECT_NEAR(g, std::pow(1.005, 3), 1e-12);

  auto half = sleeve();
  std::vector<dealii::Point<3>> x = half->reference_positions();
  for (auto& q : x)
    if (q[2] < 0.5 * L - 1e-9) q = dealii::Point<3>(1.03 * q[0], 1.03 * q[1], q[2]);
  half->set_positions(x);
  EXPECT_GT(half->relieve_hoop_tension_by_force(tolerance, 0.005, band, p), 0u);
  unsigned int grown_below = 0;
  for (unsigned int t = 0; t < half->triangles().size(); ++t) {
    double zc = 0.0;
    for (const unsigned int a : half->triangles()[t]) zc += half->reference_positions()[a][2] / 3.0;
    if (zc > 0.5 * L + band) {
      EXPECT_EQ(half->hoop_growth()[t], 1.0) << "triangle " << t;
    }
    if (zc < 0.5 * L - band && half->hoop_growth()[t] > 1.0) ++grown_below;
  }
  EXPECT_GT(grown_below, 0u);
}

// The membrane correction of the pressure (Membrane::correct_pressure_for_hoop_tension). The
// sleeve widened by 1.03 carries N = mu H (l^2 - l^-2)/l [N/m] at l = 1.03 (above), so every band
// gets about the correction T/r = N/(1.03 R): within 2 %, the 32-sided polygon's hoop force
// differing from N by about 1 %. Loaded with p, the nodes carry the pressure's radial force P(p)
// and the internal hoop force I (both inward), which grains inside would have to balance:
// P(p) + I without the correction, P(p - I/P) + I with it. The invariant: with the correction the
// grains carry the bare pressure, P(p - I/P) + I = P(p), exact but for round-off (1e-9).
TEST(PressureCorrection, TakesTheSleevesHoopTensionOutOfThePressure) {
  const double band = 2.0 * M_PI * R / 32.0;
  auto at_rest = sleeve();
  EXPECT_NEAR(at_rest->correct_pressure_for_hoop_tension(band), 0.0, 1e-6);  // no stretch: round-off [Pa]

  auto m = sleeve();
  widen(*m, 1.03);
  const double mu = m->material().shear_modulus(), H = m->parameters().thickness, l = 1.03;
  const double N = mu * H * (l * l - 1.0 / (l * l)) / l;  // [N/m]
  const double expected = N / (l * R);                       // [Pa]
  const double internal = radial_internal_force(*m);         // I, no pressure yet [N]
  EXPECT_LT(internal, 0.0);
  const double p = 3.0 * expected;
  m->set_pressure([p](double) { return p; });
  const double uncorrected = radial_internal_force(*m);  // P(p) + I
  const double largest = m->correct_pressure_for_hoop_tension(band);
  EXPECT_NEAR(largest, expected, 0.02 * expected);
  ASSERT_EQ(m->pressure_corrections().size(), 3 * m->triangles().size());  // per corner
  for (unsigned int t = 0; t < m->triangles().size(); ++t) {
    EXPECT_NEAR(m->pressure_corrections()[3 * t], largest, 1e-9 * largest) << "triangle " << t;
    EXPECT_EQ(m->pressure_corrections()[3 * t + 1], m->pressure_corrections()[3 * t]);  // a band is uniform
    EXPECT_EQ(m->pressure_corrections()[3 * t + 2], m->pressure_corrections()[3 * t]);
    EXPECT_DOUBLE_EQ(m->triangle_pressure(t, 0.0), p - m->pressure_corrections()[3 * t]);
  }
  const double corrected = radial_internal_force(*m);  // P(p - I/P) + I
  const double bare = uncorrected - internal;          // P(p)
  EXPECT_NEAR(corrected, bare, 1e-9 * std::abs(bare));
  EXPECT_GT(std::abs(uncorrected - bare), 0.9 * std::abs(internal));  // the case is not trivial

  // Never a negative pressure; inflation (p < 0) and no pressure are left alone.
  m->set_pressure([&](double) { return 0.5 * expected; });
  for (unsigned int t = 0; t < m->triangles().size(); ++t) EXPECT_EQ(m->triangle_pressure(t, 0.0), 0.0);
  m->set_pressure([&](double) { return -p; });
  EXPECT_EQ(m->triangle_pressure(0, 0.0), -p);

  // Checkpointed with the state; a state of the wrong size is refused.
  m->set_pressure([p](double) { return p; });
  const MembraneRunState s = m->state();
  auto fresh = sleeve();
  fresh->set_pressure([p](double) { return p; });
  fresh->set_state(s);
  EXPECT_EQ(fresh->pressure_corrections(), m->pressure_corrections());
  EXPECT_EQ(radial_internal_force(*fresh), corrected);
  MembraneRunState bad = s;
  bad.pressure_corrections.pop_back();
  EXPECT_THROW(fresh->set_state(bad), std::invalid_argument);
}

// Membrane::correct_pressure_for_membrane_tension on a barrel: the sleeve widened by 3 % at its
// ends and 9 % at mid-height (a bulge) and stretched axially by 2 %, so that besides the hoop
// tension its meridional tension over the curved bulge pulls the nodes in. The grains between
// z_low and z_high would carry the nodes' net radial load there. The invariant: with the
// correction they carry the bare pressure's load P(p) exactly (round-off, 1e-9), the band's hoop
// part and the even rest together taking I out of the nodes' shares; nodes outside the range
// keep the bare pressure. The band-wise hoop correction alone does not achieve it here: the
// meridional part (about 2 % of P(p) for this curvature, N_m kappa against p) is left.
TEST(PressureCorrection, MembraneTensionTakesAllTheSleevesTensionOutOfThePressure) {
  const double band = 2.0 * M_PI * R / 32.0;
  const double z_low = 0.25 * L, z_high = 0.75 * L;  // [m], current heights (the sleeve is stretched 2 %)
  auto barrel = [&](Membrane& m) {
    std::vector<dealii::Point<3>> x = m.reference_positions();
    for (auto& q : x) {
      const double l = 1.03 + 0.06 * std::sin(M_PI * q[2] / L);
      q = dealii::Point<3>(l * q[0], l * q[1], 1.02 * q[2]);
    }
    m.set_positions(x);
  };
  auto m = sleeve();
  barrel(*m);
  const double internal = radial_internal_force(*m, z_low, z_high);  // I, no pressure yet [N]
  const double largest = m->correct_pressure_for_membrane_tension(band, z_low, z_high);
  EXPECT_GT(largest, 0.0);
  const double p = 3.0 * largest;  // no corner's load reaches the clamp at 0 or 2p
  m->set_pressure([p](double) { return p; });
  m->clear_external_forces();
  // P(p): the bare pressure's load, from an uncorrected copy.
  auto bare_sleeve = sleeve();
  barrel(*bare_sleeve);
  bare_sleeve->set_pressure([p](double) { return p; });
  const double bare = radial_internal_force(*bare_sleeve, z_low, z_high) - internal;
  EXPECT_LT(internal, -0.02 * std::abs(bare));  // the case is not trivial: I is over 2 % of P(p)
  // The correction was made without pressure; the internal forces are the same with it.
  EXPECT_EQ(m->correct_pressure_for_membrane_tension(band, z_low, z_high), largest);
  ASSERT_EQ(m->pressure_corrections().size(), 3 * m->triangles().size());
  EXPECT_NEAR(radial_internal_force(*m, z_low, z_high), bare, 1e-9 * std::abs(bare));
  // Outside the range every node keeps the bare pressure.
  bare_sleeve->compute_forces(0.0);
  for (unsigned int a = 0; a < m->n_nodes(); ++a) {
    const double z = m->positions()[a][2];
    if (z >= z_low && z <= z_high) continue;
    EXPECT_EQ(m->forces()[a], bare_sleeve->forces()[a]) << "node " << a;
  }
  // The hoop correction leaves the meridional part.
  auto hoop = sleeve();
  barrel(*hoop);
  hoop->correct_pressure_for_hoop_tension(band);
  hoop->set_pressure([p](double) { return p; });
  EXPECT_GT(std::abs(radial_internal_force(*hoop, z_low, z_high) - bare), 0.01 * std::abs(bare));

  // The load stays within [0, 2p] whatever the correction.
  const double small = 0.2 * largest;
  m->set_pressure([small](double) { return small; });
  for (unsigned int t = 0; t < m->triangles().size(); ++t) {
    EXPECT_GE(m->triangle_pressure(t, 0.0), 0.0);
    EXPECT_LE(m->triangle_pressure(t, 0.0), 2.0 * small);
  }
  EXPECT_THROW(m->correct_pressure_for_membrane_tension(0.0, z_low, z_high), std::invalid_argument);
}
