// Analyses of test results (DESIGN §6 "Analyses"): straight-line fits, the normal compression
// line (yield stress, C_c, log e–log sigma slope), gradings and their fractal dimension, contact
// topology by size, and the creep slope. Pure functions of plain vectors, so apps, docs and tests
// share them without a System. Units are SI: diameters and radii [m], stresses [Pa], times [s];
// voids ratios, fractions and slopes are dimensionless.
//
// Bad input throws std::invalid_argument with a message naming the function, the argument, the
// value and what was expected.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace demfe::dem {

// Ordinary least squares y = slope x + intercept; r2 = 1 - SS_res/SS_tot is the coefficient of
// determination (1 when every y is equal: the horizontal line is then exact), x_min and x_max the
// range of x used. Units of slope and intercept follow those of x and y.
struct LineFit {
  double slope = 0, intercept = 0, r2 = 0;
  std::size_t points = 0;
  double x_min = 0, x_max = 0;
};
// Needs equal lengths, finite values and at least 2 distinct x.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// Normal compression from oedometer equilibrium points of the loading branch.
struct CompressionAnalysis {
  double yield_stress = 0;  // [Pa]
  LineFit e_log10_sigma;    // e against log10(sigma / 1 Pa) after yield; C_c = -slope
  LineFit log_e_log_sigma;  // log10 e against log10(sigma / 1 Pa), same points; theory -1/(2b)
  double fit_sigma_min = 0, fit_sigma_max = 0;  // [Pa] the stresses actually fitted
};
// sigma [Pa] > 0 strictly increasing, e > 0, at least 4 points. The yield stress is the
// breakpoint of the continuous two-segment line through (log10 sigma, log10 e) of least total
// squared residual, searched over [sigma_1, sigma_{n-2}] (0-based) so that each segment holds at
// least 2 points, refined between neighbouring points by golden-section search. The post-yield
// fits use the points with sigma >= max(yield_stress, fit_from_stress) [Pa] (0: from the yield
// stress), where a point within a relative 1e-6 of that threshold counts as on it; at least 2
// such points are needed.
CompressionAnalysis analyse_compression(const std::vector<double>& sigma,
                                        const std::vector<double>& e, double fit_from_stress = 0.0);

// Gradings. Diameters [m] > 0 are grouped into size classes: sorted, a class takes every diameter
// within a relative 1e-9 of its smallest member (fragments come in exact classes d0 n^(-k/3) that
// round-off spreads by a few ulps) and is named by its largest member.
// (dem/measurements.h has the per-particle grading of a ParticleStore.)
struct SizeFraction {
  double diameter;  // [m]
  double fraction;  // 0..1
};
// Fraction finer by mass (volume: equal density) at each size class, increasing diameter:
// sum of d_i^3 over d_i <= diameter, over the sum of all d_i^3. The last point has fraction 1.
std::vector<SizeFraction> grading_by_mass(const std::vector<double>& diameters);

struct SizeCount {
  double diameter;    // [m]
  std::size_t count;  // particles
};
// N(L > d): the number of particles in larger size classes, at each size class, increasing
// diameter. The largest class has count 0.
std::vector<SizeCount> number_larger_than(const std::vector<double>& diameters);

// Fractal dimension of the number-based grading N(L >= d) ∝ d^(-D) (DESIGN §1: D ≈ 2.5).
struct FractalFit {
  double dimension = 0;       // D = -slope
  LineFit fit;                // log10 N(L >= d) against log10(d / 1 m) over the classes fitted
  double d_lo = 0, d_hi = 0;  // [m] smallest and largest class diameter fitted
};
// Least squares over the size classes with d_lo <= d <= d_hi [m] (relative 1e-9 slack, so bounds
// computed as d0 n^(-k/3) select their class); N(L >= d) counts the class itself, so the largest
// class has a nonzero count. With d_lo = d_hi = 0 the range is automatic: from the most populous
// class (the finest on a tie; finer classes are still filling and fall below the law), which must
// hold at least min_class_count particles, up to the largest class strictly below the largest
// diameter present (the original, unbroken size, whose count is not set by fragmentation).
// Throws if fewer than 2 classes fall in the range.
FractalFit fractal_dimension(const std::vector<double>& diameters, double d_lo = 0.0,
                             double d_hi = 0.0, std::size_t min_class_count = 10);

// Contact topology by size. radii [m] > 0; each contact is a pair of distinct indices into radii,
// listed once. Two particles have the same size when |r_a - r_b| <= relative_tolerance
// max(r_a, r_b) (relative_tolerance >= 0, dimensionless).
using ContactPairs = std::vector<std::pair<std::size_t, std::size_t>>;

// Among particles with at least one contact, the fraction that touch at least one particle of
// the same size. Throws on an empty contact list (the fraction is then undefined).
double same_size_neighbour_fraction(const std::vector<double>& radii, const ContactPairs& contacts,
                                    double relative_tolerance = 0.01);

struct SizeRankContacts {
  std::size_t rank;             // 0 for the largest class
  double diameter;              // [m] of the class's largest particle
  std::size_t particles;        // in the class, with or without contacts
  double mean_equal_or_larger;  // contacts per particle with neighbours of the same or larger size
  double mean_all;              // contacts per particle
};
// Size classes ranked from the largest down: sorted by decreasing radius, a class takes every
// radius within relative_tolerance of its largest member. "Same or larger" uses the pairwise rule
// above, so a neighbour just below a particle's radius, within the tolerance, counts.
std::vector<SizeRankContacts> contacts_per_size_rank(const std::vector<double>& radii,
                                                     const ContactPairs& contacts,
                                                     double relative_tolerance = 0.01);

// Creep slope: log10 e against log10(t / 1 s) over the points with t >= t_from [s] (0: all);
// t [s] > 0, e > 0. Theory (DESIGN §3): after yield e ∝ (sigma/sigma_y)^(-1/(2b)) with sigma_y
// ∝ strength, and strength ∝ t^(-1/n) at the held sigma, so e ∝ t^(-1/(2 b n)): slope -1/(2 b n).
LineFit creep_slope(const std::vector<double>& t, const std::vector<double>& e,
                    double t_from = 0.0);

// Destructuring of a cemented compression line (Liu & Carter 1999, "Virgin compression of
// structured soils", Géotechnique 49(1)): after the cemented sample yields at sigma_y, its
// additional voids ratio over the uncemented line at the same stress decays as
//   delta_e = e_cemented - e_uncemented(sigma) = delta_e_y (sigma_y / sigma)^beta
// with beta the destructuring index. The structure index S writes the same law as the
// reference study does, delta_e = S (sigma_y / sigma)^beta log10(sigma_y / 1 kPa).
struct DestructuringFit {
  double yield_stress = 0;               // sigma_y [Pa] (given)
  double additional_voids_at_yield = 0;  // delta_e_y [-] of the fit
  double beta = 0;                       // destructuring index [-]
  double structure_index = 0;            // S [-]
  LineFit fit;                           // log10 delta_e against log10(sigma_y / sigma)
};
// Cemented points (sigma_c [Pa], e_c) and the uncemented line (sigma_u [Pa] strictly
// increasing, e_u), both loading branches. The uncemented e is interpolated linearly in
// log10 sigma; cemented points with sigma >= sigma_y inside the uncemented range and
// delta_e > 0 are fitted (at least 2). yield_stress [Pa] > 1 kPa (e.g. from
// analyse_compression of the cemented line).
DestructuringFit fit_destructuring(const std::vector<double>& sigma_c, const std::vector<double>& e_c,
                                   const std::vector<double>& sigma_u, const std::vector<double>& e_u,
                                   double yield_stress);

}  // namespace demfe::dem
