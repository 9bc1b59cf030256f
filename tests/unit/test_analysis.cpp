// Analyses (DESIGN §6) against closed forms: line fits, the normal compression line, gradings and
// the fractal dimension, contact topology by size, the creep slope, and every rejected input.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "dem/analysis.h"

using namespace demfe::dem;

namespace {

// The call throws std::invalid_argument whose message contains every fragment (the argument's
// name, the value, what was expected).
void expect_invalid(const std::function<void()>& call, const std::vector<std::string>& fragments) {
  try {
    call();
    ADD_FAILURE() << "no std::invalid_argument thrown";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    for (const std::string& fragment : fragments)
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "'" << fragment << "' missing from: " << message;
  }
}

}  // namespace

// Runs `call` and expects std::invalid_argument naming every fragment that follows.
#define EXPECT_INVALID(call, ...) expect_invalid([&] { call; }, {__VA_ARGS__})

// ---------------------------------------------------------------------------------------------
// fit_line

TEST(FitLine, RecoversAnExactLine) {
  // y = 3.5 x - 2 exactly: only round-off of a few operations on O(10) values remains, 1e-12.
  const std::vector<double> x{-1.0, 0.0, 2.0, 5.5, 7.25};
  std::vector<double> y;
  for (const double xi : x) y.push_back(3.5 * xi - 2.0);
  const LineFit fit = fit_line(x, y);
  EXPECT_NEAR(fit.slope, 3.5, 1e-12);
  EXPECT_NEAR(fit.intercept, -2.0, 1e-12);
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
  EXPECT_EQ(fit.points, 5u);
  EXPECT_EQ(fit.x_min, -1.0);
  EXPECT_EQ(fit.x_max, 7.25);
}

TEST(FitLine, HandComputedNoisySet) {
  // x = 0..3, y = (0, 1, 1, 3): mean_x = 1.5, mean_y = 1.25, S_xx = 5, S_xy = 4.5, S_yy = 4.75,
  // so slope = 0.9, intercept = 1.25 - 0.9 1.5 = -0.1, r2 = S_xy^2 / (S_xx S_yy) = 81/95.
  // Exact decimals through a handful of operations: 1e-14.
  const LineFit fit = fit_line({0.0, 1.0, 2.0, 3.0}, {0.0, 1.0, 1.0, 3.0});
  EXPECT_NEAR(fit.slope, 0.9, 1e-14);
  EXPECT_NEAR(fit.intercept, -0.1, 1e-14);
  EXPECT_NEAR(fit.r2, 81.0 / 95.0, 1e-14);
}

TEST(FitLine, ConstantYIsAnExactHorizontalLine) {
  // S_tot = 0: the horizontal line explains everything, r2 is defined as 1.
  // 0.1 is inexact in binary, so mean_y carries round-off; slope and intercept only that, 1e-15.
  const LineFit fit = fit_line({1.0, 2.0, 4.0}, {0.1, 0.1, 0.1});
  EXPECT_NEAR(fit.slope, 0.0, 1e-15);
  EXPECT_NEAR(fit.intercept, 0.1, 1e-15);
  EXPECT_EQ(fit.r2, 1.0);
}

TEST(FitLine, RejectsBadInput) {
  EXPECT_INVALID(fit_line({}, {}), "fit_line", "x is empty");
  EXPECT_INVALID(fit_line({1.0, 2.0}, {1.0}), "x has 2 values", "y has 1", "equal");
  EXPECT_INVALID(fit_line({2.0, 2.0, 2.0}, {1.0, 2.0, 3.0}), "x holds one distinct value (2)",
                 "at least 2 distinct");
  EXPECT_INVALID(fit_line({1.0, std::nan(""), 3.0}, {1.0, 2.0, 3.0}), "(x, y)[1]", "nan", "finite");
}

// ---------------------------------------------------------------------------------------------
// analyse_compression

namespace {

constexpr double e_yield = 0.85;
constexpr double post_yield_slope = 0.55;  // k = 1/(2b) in log e = log e_y - k log(sigma/sigma_y)
constexpr double pre_yield_slope = 0.01;   // nearly flat elastic branch

// Synthetic normal compression curve: e = e_y (sigma/sigma_y)^(-k) above sigma_y [Pa] and
// e_y (sigma/sigma_y)^(-0.01) below, continuous at sigma_y.
double synthetic_e(double sigma, double sigma_y) {
  const double k = sigma >= sigma_y ? post_yield_slope : pre_yield_slope;
  return e_yield * std::pow(sigma / sigma_y, -k);
}

struct Curve {
  std::vector<double> sigma, e;
};

// Equilibrium points at 1 MPa steps, 1..30 MPa, as an oedometer with 1 MPa stages gives them.
Curve synthetic_curve(double sigma_y) {
  Curve c;
  for (int i = 1; i <= 30; ++i) {
    c.sigma.push_back(i * 1e6);
    c.e.push_back(synthetic_e(i * 1e6, sigma_y));
  }
  return c;
}

}  // namespace

TEST(Compression, YieldStressAtTheBend) {
  // 5 % is the required accuracy; the data is exactly bilinear in log e–log sigma, so the bend
  // is in fact found at the 8 MPa point, and that point opens the post-yield fit.
  const Curve c = synthetic_curve(8e6);
  const CompressionAnalysis a = analyse_compression(c.sigma, c.e);
  EXPECT_NEAR(a.yield_stress, 8e6, 0.05 * 8e6);
  EXPECT_EQ(a.fit_sigma_min, 8e6);
  EXPECT_EQ(a.fit_sigma_max, 30e6);
  EXPECT_EQ(a.log_e_log_sigma.points, 23u);
}

TEST(Compression, RefinesABendBetweenPoints) {
  // Bend at 8.5 MPa, between the 8 and 9 MPa points: the two-segment residual is exactly 0
  // there and grows quadratically away from it, and golden-section search brackets it to a
  // relative 2e-10 in sigma; 1e-6 leaves room for round-off in the residual near its minimum.
  const Curve c = synthetic_curve(8.5e6);
  const CompressionAnalysis a = analyse_compression(c.sigma, c.e);
  EXPECT_NEAR(a.yield_stress / 8.5e6, 1.0, 1e-6);
  EXPECT_EQ(a.fit_sigma_min, 9e6);
}

TEST(Compression, BendKeepsTwoPointsPerSegment) {
  // Bends at 1.5 and 29.5 MPa would leave one point on a segment: the search stops at the
  // second and the second-last points (2 and 29 MPa), a relative 1e-9 for round-off in 10^x.
  const Curve early = synthetic_curve(1.5e6);
  EXPECT_GE(analyse_compression(early.sigma, early.e).yield_stress, 2e6 * (1.0 - 1e-9));
  const Curve late = synthetic_curve(29.5e6);
  const CompressionAnalysis a = analyse_compression(late.sigma, late.e);
  EXPECT_LE(a.yield_stress, 29e6 * (1.0 + 1e-9));
  EXPECT_EQ(a.log_e_log_sigma.points, 2u);
}

TEST(Compression, LogSlopePastTheBend) {
  // From 10 MPa every point is on log10 e = log10 e_y - 0.55 log10(sigma/sigma_y): the fit is
  // exact up to round-off of log10 (1e-16 over a lever arm of 0.5 decade), well inside 1e-10,
  // itself tighter than the required 1e-6.
  const Curve c = synthetic_curve(8e6);
  const CompressionAnalysis a = analyse_compression(c.sigma, c.e, 10e6);
  EXPECT_NEAR(a.log_e_log_sigma.slope, -post_yield_slope, 1e-10);
  EXPECT_NEAR(a.log_e_log_sigma.r2, 1.0, 1e-12);
  EXPECT_EQ(a.log_e_log_sigma.points, 21u);
  EXPECT_EQ(a.fit_sigma_min, 10e6);
  EXPECT_EQ(a.fit_sigma_max, 30e6);
  // From the yield stress (fit_from_stress = 0) the bend point is on the post-yield law too.
  const CompressionAnalysis from_yield = analyse_compression(c.sigma, c.e);
  EXPECT_NEAR(from_yield.log_e_log_sigma.slope, -post_yield_slope, 1e-10);
}

TEST(Compression, CompressionIndexIsTheWeightedMeanOfChordSlopes) {
  // e against x = log10 sigma is curved (e = e_y 10^(-k (x - x_y))), so C_c depends on the
  // points fitted. The least-squares slope equals the mean of all chord slopes
  //   s_ij = (e(sigma_j) - e(sigma_i)) / (x_j - x_i)
  // weighted by (x_j - x_i)^2 (the sum over i < j of (x_j - x_i)(e_j - e_i) is n S_xe, and
  // likewise n S_xx); the chords come from the closed-form curve, not from the fit's sums.
  const Curve c = synthetic_curve(8e6);
  const double from = 10e6;
  const CompressionAnalysis a = analyse_compression(c.sigma, c.e, from);
  double weighted = 0.0, weights = 0.0;
  for (double si = from; si <= 30e6; si += 1e6)
    for (double sj = si + 1e6; sj <= 30e6; sj += 1e6) {
      const double dx = std::log10(sj / si);
      weighted += dx * dx * (synthetic_e(sj, 8e6) - synthetic_e(si, 8e6)) / dx;
      weights += dx * dx;
    }
  const double c_c = -a.e_log10_sigma.slope;
  // Two sums of 210 terms of one sign against centred sums: round-off below 1e-12 relative.
  EXPECT_NEAR(c_c / (-weighted / weights), 1.0, 1e-10);
  // The curve is convex, so every chord, hence C_c, lies between the tangent slopes at the ends
  // of the range: -de/dx = k ln(10) e(sigma).
  EXPECT_LT(c_c, post_yield_slope * std::log(10.0) * synthetic_e(from, 8e6));
  EXPECT_GT(c_c, post_yield_slope * std::log(10.0) * synthetic_e(30e6, 8e6));
  // With the last two points only, C_c is the single chord; 1e-10 allows for the difference of
  // two e values 2 % apart divided by log10(30/29) = 0.015.
  const CompressionAnalysis last_two = analyse_compression(c.sigma, c.e, 29e6);
  const double chord =
      e_yield *
      (std::pow(29.0 / 8.0, -post_yield_slope) - std::pow(30.0 / 8.0, -post_yield_slope)) /
      std::log10(30.0 / 29.0);
  EXPECT_EQ(last_two.e_log10_sigma.points, 2u);
  EXPECT_NEAR(-last_two.e_log10_sigma.slope / chord, 1.0, 1e-10);
}

TEST(Compression, RejectsBadInput) {
  const Curve c = synthetic_curve(8e6);
  EXPECT_INVALID(analyse_compression({1e6, 2e6, 3e6}, {0.8, 0.7, 0.6}), "sigma has 3 points",
                 "at least 4");
  EXPECT_INVALID(analyse_compression({1e6, 2e6, 3e6, 4e6}, {0.8, 0.7, 0.6}), "sigma has 4 values",
                 "e has 3");
  EXPECT_INVALID(analyse_compression({1e6, 0.0, 3e6, 4e6}, {0.8, 0.7, 0.6, 0.5}), "sigma[1] = 0 Pa",
                 "> 0");
  EXPECT_INVALID(analyse_compression({1e6, 2e6, 3e6, 4e6}, {0.8, 0.7, -0.6, 0.5}), "e[2] = -0.6",
                 "> 0");
  EXPECT_INVALID(analyse_compression({1e6, 3e6, 2e6, 4e6}, {0.8, 0.7, 0.6, 0.5}),
                 "sigma[2] = 2000000 Pa after 3000000 Pa", "strictly increasing");
  EXPECT_INVALID(analyse_compression(c.sigma, c.e, -1.0), "fit_from_stress = -1 Pa", ">= 0");
  EXPECT_INVALID(analyse_compression(c.sigma, c.e, 30e6), "fit_from_stress = 30000000 Pa",
                 "leaves 1 points", "at least 2");
}

// ---------------------------------------------------------------------------------------------
// Gradings

TEST(Grading, ByMassHandExample) {
  // Diameters 1, 2, 2, 3 mm: d^3 sums 1 + 8 + 8 + 27 = 44 (mm^3), so 1/44, 17/44, 44/44.
  // Ratios of sums of four cubes: round-off 1e-15.
  const std::vector<SizeFraction> g = grading_by_mass({2e-3, 1e-3, 3e-3, 2e-3});
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].diameter, 1e-3);
  EXPECT_EQ(g[1].diameter, 2e-3);
  EXPECT_EQ(g[2].diameter, 3e-3);
  EXPECT_NEAR(g[0].fraction, 1.0 / 44.0, 1e-15);
  EXPECT_NEAR(g[1].fraction, 17.0 / 44.0, 1e-15);
  EXPECT_EQ(g[2].fraction, 1.0);
}

TEST(Grading, ByMassOfAParentAndItsTwoFragments) {
  // Splitting conserves mass: 2 (d 2^(-1/3))^3 = d^3, so half the mass is finer than the parent.
  const double d0 = 2e-3, fragment = d0 * std::pow(2.0, -1.0 / 3.0);
  const std::vector<SizeFraction> g = grading_by_mass({d0, fragment, fragment});
  ASSERT_EQ(g.size(), 2u);
  EXPECT_NEAR(g[0].fraction, 0.5, 1e-15);
}

TEST(Grading, NumberLargerThanOnFragmentClasses) {
  // One parent d0, 2 halves d0 2^(-1/3), 3 thirds d0 3^(-1/3), 4 quarters d0 2^(-2/3) made as
  // halves of halves, one of them an ulp off: four classes, with N(L > d) = 6, 3, 1, 0 from the
  // finest up.
  const double d0 = 2e-3, half = d0 * std::pow(2.0, -1.0 / 3.0);
  const double third = d0 * std::pow(3.0, -1.0 / 3.0), quarter = half * std::pow(2.0, -1.0 / 3.0);
  const std::vector<SizeCount> n =
      number_larger_than({d0, half, half, third, third, third, quarter, quarter, quarter,
                          std::nextafter(quarter, 1.0)});
  ASSERT_EQ(n.size(), 4u);
  // The class of quarters is named by its largest member, one ulp above the rest, which is
  // d0 2^(-2/3) but for an ulp or two of round-off.
  EXPECT_EQ(n[0].diameter, std::nextafter(quarter, 1.0));
  EXPECT_NEAR(n[0].diameter / (d0 * std::pow(2.0, -2.0 / 3.0)), 1.0, 1e-15);
  EXPECT_EQ(n[1].diameter, third);
  EXPECT_EQ(n[2].diameter, half);
  EXPECT_EQ(n[3].diameter, d0);
  EXPECT_EQ(n[0].count, 6u);
  EXPECT_EQ(n[1].count, 3u);
  EXPECT_EQ(n[2].count, 1u);
  EXPECT_EQ(n[3].count, 0u);
}

TEST(Grading, RejectsBadDiameters) {
  EXPECT_INVALID(grading_by_mass({}), "grading_by_mass", "diameters is empty");
  EXPECT_INVALID(grading_by_mass({1e-3, 0.0}), "diameters[1] = 0 m", "> 0");
  EXPECT_INVALID(number_larger_than({-1e-3}), "number_larger_than", "diameters[0] = -0.001 m",
                 "> 0");
  EXPECT_INVALID(number_larger_than({std::numeric_limits<double>::infinity()}),
                 "diameters[0] = inf m", "finite");
}

// ---------------------------------------------------------------------------------------------
// fractal_dimension

namespace {

constexpr double fractal_d = 2.5;
constexpr double d0 = 2e-3;

double class_diameter(int k) { return d0 * std::pow(2.0, -k / 3.0); }

// class_count[k] particles of diameter d0 2^(-k/3) each.
std::vector<double> diameters_of(const std::vector<long>& class_count) {
  std::vector<double> d;
  for (std::size_t k = 0; k < class_count.size(); ++k)
    d.insert(d.end(), class_count[k], class_diameter(static_cast<int>(k)));
  return d;
}

// Class k = 0..K holds round(N0 2^(k D/3)) particles: the count per class follows d^(-D).
std::vector<long> geometric_class_counts(int K, double n0) {
  std::vector<long> n;
  for (int k = 0; k <= K; ++k) n.push_back(std::lround(n0 * std::pow(2.0, k * fractal_d / 3.0)));
  return n;
}

}  // namespace

TEST(Fractal, RecoversDOfGeometricClassCounts) {
  // With ratio r = 2^(D/3) between classes, N(L >= d_k) = N0 (r^(k+1) - 1)/(r - 1): a power law
  // of exponent D times (1 - r^(-(k+1))), which is 10 % short at k = 3 and 0.1 % at k = 12. The
  // coarse classes, where that factor varies fastest, are left out: over k = 3..12 its tilt
  // raises the fitted D by 1.5 % (the closed form with these rounded counts gives 2.537),
  // inside the required 2 %.
  const std::vector<double> d = diameters_of(geometric_class_counts(12, 10.0));
  const FractalFit f = fractal_dimension(d, class_diameter(12), class_diameter(3));
  EXPECT_NEAR(f.dimension / fractal_d, 1.0, 0.02);
  EXPECT_EQ(f.fit.points, 10u);
  EXPECT_EQ(f.d_lo, class_diameter(12));
  EXPECT_EQ(f.d_hi, class_diameter(3));
  EXPECT_GT(f.fit.r2, 0.999);
}

TEST(Fractal, ExplicitRangeIsRespected) {
  // Bounds between classes select classes 4..8 only, and the fit is that of N(L >= d) summed
  // here by hand over those classes (same arithmetic, 1e-12).
  const std::vector<long> counts = geometric_class_counts(12, 10.0);
  const FractalFit f =
      fractal_dimension(diameters_of(counts), 0.99 * class_diameter(8), 1.01 * class_diameter(4));
  EXPECT_EQ(f.fit.points, 5u);
  EXPECT_EQ(f.d_lo, class_diameter(8));
  EXPECT_EQ(f.d_hi, class_diameter(4));
  EXPECT_NEAR(f.fit.x_min, std::log10(class_diameter(8)), 1e-15);
  EXPECT_NEAR(f.fit.x_max, std::log10(class_diameter(4)), 1e-15);
  std::vector<double> log_d, log_n;
  long at_least = 0;
  for (int k = 0; k <= 8; ++k) {
    at_least += counts[k];
    if (k < 4) continue;
    log_d.push_back(std::log10(class_diameter(k)));
    log_n.push_back(std::log10(static_cast<double>(at_least)));
  }
  EXPECT_NEAR(f.dimension, -fit_line(log_d, log_n).slope, 1e-12);
}

TEST(Fractal, AutomaticRange) {
  // The parent class holds the share a power law puts above d1, N0 r/(r - 1) = 22.8 -> 23, so
  // N(L >= d_k) = N0 r^(k+1)/(r - 1) exactly but for rounding. A finest class of 5 particles is
  // added. Automatic range: from the most populous class (k = 10; the sparse k = 11 is still
  // filling and is left out) to the class below the parent (k = 1). Rounding of the coarse
  // counts (~1 %) moves D by 0.2 %: 0.5 %.
  const double r = std::pow(2.0, fractal_d / 3.0), n0 = 10.0;
  std::vector<long> counts = geometric_class_counts(10, n0);
  counts[0] = std::lround(n0 * r / (r - 1.0));
  counts.push_back(5);
  const std::vector<double> d = diameters_of(counts);
  const FractalFit f = fractal_dimension(d);
  EXPECT_EQ(f.d_lo, class_diameter(10));
  EXPECT_EQ(f.d_hi, class_diameter(1));
  EXPECT_EQ(f.fit.points, 10u);
  EXPECT_NEAR(f.dimension / fractal_d, 1.0, 0.005);
  // A longer tail of filling classes (counts falling towards the fine end, as in a specimen
  // part-way through crushing) stays out of the range as well.
  std::vector<long> tailed = counts;
  tailed.back() = counts[10] / 2;
  tailed.push_back(counts[10] / 4);
  tailed.push_back(12);
  const FractalFit t = fractal_dimension(diameters_of(tailed));
  EXPECT_EQ(t.d_lo, class_diameter(10));
  EXPECT_NEAR(t.dimension / fractal_d, 1.0, 0.005);
}

TEST(Fractal, RejectsBadRanges) {
  const std::vector<double> d = diameters_of(geometric_class_counts(6, 10.0));
  EXPECT_INVALID(fractal_dimension(d, 0.9 * class_diameter(3), 1.1 * class_diameter(3)),
                 "fractal_dimension", "1 size classes in", "at least 2");
  EXPECT_INVALID(fractal_dimension(d, 0.0, 1e-3), "d_lo = 0 m, d_hi = 0.001 m", "0 < d_lo < d_hi",
                 "both 0");
  EXPECT_INVALID(fractal_dimension(d, 1e-3, 1e-3), "d_lo = 0.001 m", "0 < d_lo < d_hi");
  EXPECT_INVALID(fractal_dimension(d, -1e-3, 1e-3), "d_lo = -0.001 m");
  EXPECT_INVALID(fractal_dimension(d, 0.0, 0.0, 1000),
                 "no size class holds min_class_count = 1000");
  // Unbroken specimen: one class, nothing below the original size.
  EXPECT_INVALID(fractal_dimension(std::vector<double>(50, 1e-3)), "0 size classes",
                 "automatic range", "at least 2");
  EXPECT_INVALID(fractal_dimension({}), "diameters is empty");
}

// ---------------------------------------------------------------------------------------------
// Contact topology

namespace {

// Hand-drawn network. Radii [m]: 0, 1 and 5 of 1 mm; 2 of 0.5 mm and 3 of 0.5025 mm (0.5 %
// apart: the same size at the 1 % tolerance); 4 of 0.25 mm; 5 touches nothing.
//
//      0 ---- 1          contacts: 0-1 (large, large)     2-3 (medium, medium)
//      |       \                   0-2 (large, medium)    3-4 (medium, small)
//      2 ---- 3 \                                         1-4 (large, small)
//              \ |
//               4        5
const std::vector<double> network_radii{1e-3, 1e-3, 0.5e-3, 0.5025e-3, 0.25e-3, 1e-3};
const ContactPairs network_contacts{{0, 1}, {0, 2}, {2, 3}, {3, 4}, {1, 4}};

}  // namespace

TEST(Topology, SameSizeNeighbourFractionOnAHandDrawnNetwork) {
  // Particles with contacts: 0..4 (5 is a rattler). Same-size neighbours: 0 and 1 (each other),
  // 2 and 3 (each other at 1 %); 4 has none: 4/5. With tolerance 0, 2 and 3 differ: 2/5.
  EXPECT_DOUBLE_EQ(same_size_neighbour_fraction(network_radii, network_contacts), 0.8);
  EXPECT_DOUBLE_EQ(same_size_neighbour_fraction(network_radii, network_contacts, 0.0), 0.4);
}

TEST(Topology, ContactsPerSizeRankOnAHandDrawnNetwork) {
  // Rank 0: particles 0, 1, 5 (d = 2 mm); contacts 2, 2, 0; same or larger: 0 and 1 one each
  //         (one another): means 2/3 and 4/3.
  // Rank 1: particles 3 (names the class, d = 1.005 mm) and 2; contacts 2, 2; same or larger:
  //         2 has 0 and 3 (both larger), 3 has 2 (0.5 % smaller, within 1 %): means 3/2 and 2.
  // Rank 2: particle 4 (d = 0.5 mm); contacts 3 and 1, both larger: means 2 and 2.
  const std::vector<SizeRankContacts> ranks =
      contacts_per_size_rank(network_radii, network_contacts);
  ASSERT_EQ(ranks.size(), 3u);
  const double expected[3][4] = {
      {2e-3, 3, 2.0 / 3.0, 4.0 / 3.0}, {1.005e-3, 2, 1.5, 2.0}, {0.5e-3, 1, 2.0, 2.0}};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(ranks[k].rank, k);
    EXPECT_DOUBLE_EQ(ranks[k].diameter, expected[k][0]);
    EXPECT_EQ(ranks[k].particles, static_cast<std::size_t>(expected[k][1]));
    EXPECT_DOUBLE_EQ(ranks[k].mean_equal_or_larger, expected[k][2]);
    EXPECT_DOUBLE_EQ(ranks[k].mean_all, expected[k][3]);
  }
  // Without contacts every mean is 0 (a loose packing is a valid state).
  const std::vector<SizeRankContacts> loose = contacts_per_size_rank(network_radii, {});
  ASSERT_EQ(loose.size(), 3u);
  EXPECT_EQ(loose[0].mean_all, 0.0);
}

TEST(Topology, RejectsBadNetworks) {
  EXPECT_INVALID(same_size_neighbour_fraction(network_radii, {}), "same_size_neighbour_fraction",
                 "contacts is empty");
  EXPECT_INVALID(same_size_neighbour_fraction({}, {{0, 1}}), "radii is empty");
  EXPECT_INVALID(same_size_neighbour_fraction({1e-3, 0.0}, {{0, 1}}), "radii[1] = 0 m", "> 0");
  EXPECT_INVALID(contacts_per_size_rank(network_radii, {{0, 6}}), "contacts_per_size_rank",
                 "contacts[0] = (0, 6)", "below the 6 radii");
  EXPECT_INVALID(contacts_per_size_rank(network_radii, {{0, 1}, {2, 2}}), "contacts[1] = (2, 2)",
                 "two distinct");
  EXPECT_INVALID(contacts_per_size_rank(network_radii, network_contacts, -0.01),
                 "relative_tolerance = -0.01", ">= 0");
}

// ---------------------------------------------------------------------------------------------
// creep_slope

namespace {

// e = 0.7 (t / 1 s)^(-1/(2 b n)) with b = 0.9 and n = 5: slope -1/9.
constexpr double creep_exponent = 1.0 / (2.0 * 0.9 * 5.0);

}  // namespace

TEST(Creep, RecoversAnExactPowerLaw) {
  // Exact power law over 4 decades: round-off of log10 only, 1e-12.
  std::vector<double> t, e;
  for (int i = 0; i <= 16; ++i) {
    t.push_back(std::pow(10.0, 0.25 * i));
    e.push_back(0.7 * std::pow(t.back(), -creep_exponent));
  }
  const LineFit all = creep_slope(t, e);
  EXPECT_NEAR(all.slope, -creep_exponent, 1e-12);
  EXPECT_NEAR(all.intercept, std::log10(0.7), 1e-12);
  EXPECT_EQ(all.points, 17u);
  // An early transient (points before 100 s three times steeper) is cut off by t_from.
  for (int i = 0; i < 8; ++i)
    e[i] = 0.7 * std::pow(t[i] / 100.0, -3.0 * creep_exponent) * std::pow(100.0, -creep_exponent);
  const LineFit late = creep_slope(t, e, 100.0);
  EXPECT_NEAR(late.slope, -creep_exponent, 1e-12);
  EXPECT_EQ(late.points, 9u);
  EXPECT_NEAR(late.x_min, 2.0, 1e-15);
  EXPECT_LT(creep_slope(t, e).slope, -creep_exponent - 0.01);  // the transient shows without it
}

TEST(Creep, RejectsBadInput) {
  EXPECT_INVALID(creep_slope({}, {}), "creep_slope", "t is empty");
  EXPECT_INVALID(creep_slope({1.0, 2.0}, {0.5}), "t has 2 values", "e has 1");
  EXPECT_INVALID(creep_slope({0.0, 2.0}, {0.5, 0.4}), "t[0] = 0 s", "> 0");
  EXPECT_INVALID(creep_slope({1.0, 2.0}, {0.5, 0.0}), "e[1] = 0", "> 0");
  EXPECT_INVALID(creep_slope({1.0, 2.0}, {0.5, 0.4}, -1.0), "t_from = -1 s", ">= 0");
  EXPECT_INVALID(creep_slope({1.0, 2.0, 3.0}, {0.5, 0.4, 0.3}, 2.5),
                 "t_from = 2.5 s leaves 1 points", "at least 2");
  EXPECT_INVALID(creep_slope({5.0, 5.0}, {0.5, 0.4}), "log10 t holds one distinct value",
                 "at least 2 distinct");
}

TEST(Destructuring, RecoversBetaAndTheStructureIndexOfAnExactLiuCarterLine) {
  // Uncemented line e_u = 1.2 - 0.5 log10(sigma / 1 MPa); cemented line above it with
  // delta_e = 0.15 (sigma_y / sigma)^0.8 from sigma_y = 4 MPa on, both on their own stresses
  // (the cemented ones fall between the uncemented points: interpolation in log sigma is exact
  // for this line).
  const double sy = 4e6, beta = 0.8, dey = 0.15;
  auto eu = [](double s) { return 1.2 - 0.5 * std::log10(s / 1e6); };
  std::vector<double> su, e_u, sc, e_c;
  for (int k = 0; k <= 20; ++k) {
    su.push_back(1e6 * (1 + k));
    e_u.push_back(eu(su.back()));
  }
  for (int k = 0; k < 30; ++k) {
    const double s = 1.3e6 + 0.6e6 * k;
    sc.push_back(s);
    e_c.push_back(s < sy ? eu(sy) + dey : eu(s) + dey * std::pow(sy / s, beta));
  }
  const DestructuringFit f = fit_destructuring(sc, e_c, su, e_u, sy);
  // Exact data: only the interpolation of the straight uncemented line (exact) and round-off.
  EXPECT_NEAR(f.beta, beta, 1e-9);
  EXPECT_NEAR(f.additional_voids_at_yield, dey, 1e-9);
  EXPECT_NEAR(f.structure_index, dey / std::log10(4000.0), 1e-9);
  // The points fitted: 4.3 .. 18.7 MPa, the 25 cemented points at or above the yield stress.
  EXPECT_EQ(f.fit.points, 25u);
  // Points beyond the uncemented range (up to 21 MPa) are left out, not extrapolated.
  const std::vector<double> longer_c = {4e6, 8e6, 30e6}, longer_e = {eu(4e6) + 0.15, eu(8e6) + 0.1, 0.9};
  EXPECT_EQ(fit_destructuring(longer_c, longer_e, su, e_u, sy).fit.points, 2u);
}

TEST(Destructuring, RejectsBadInput) {
  const std::vector<double> s = {1e6, 2e6, 3e6}, e = {1.0, 0.9, 0.8};
  EXPECT_INVALID(fit_destructuring(s, e, {1e6}, {1.0}, 1e6), "sigma_u has 1 points", "at least 2");
  EXPECT_INVALID(fit_destructuring(s, e, {2e6, 1e6}, {1.0, 0.9}, 1e6), "sigma_u[1] = 1000000 Pa", "increasing");
  EXPECT_INVALID(fit_destructuring(s, e, s, e, 10.0), "yield_stress = 10 Pa", "above 1 kPa");
  // Identical lines: no additional voids anywhere.
  EXPECT_INVALID(fit_destructuring(s, e, s, e, 1e6), "only 0 cemented points", "at least 2");
}
