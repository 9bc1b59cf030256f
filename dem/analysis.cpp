#include "dem/analysis.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

namespace demfe::dem {
namespace {

// Relative spread of an exact fragment size class d0 n^(-k/3) after round-off: far above the few
// ulps that different multiplication orders give, far below any physical size difference.
constexpr double size_class_tolerance = 1e-9;

// Throws std::invalid_argument "where: parts..." with numbers to 10 significant digits.
template <class... Parts>
[[noreturn]] void fail(const std::string& where, const Parts&... parts) {
  std::ostringstream message;
  message.precision(10);
  message << where << ": ";
  (message << ... << parts);
  throw std::invalid_argument(message.str());
}

void require_equal_lengths(const std::string& where, const std::string& x_name,
                           const std::vector<double>& x, const std::string& y_name,
                           const std::vector<double>& y) {
  if (x.empty()) fail(where, x_name, " is empty; expected at least one value");
  if (x.size() != y.size())
    fail(where, x_name, " has ", x.size(), " values and ", y_name, " has ", y.size(),
         "; expected equal lengths");
}

// Values that are logged or cubed must be finite and positive.
void require_positive(const std::string& where, const std::string& name,
                      const std::vector<double>& v, const std::string& unit) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(std::isfinite(v[i]) && v[i] > 0.0))
      fail(where, name, "[", i, "] = ", v[i], unit, "; expected a finite value > 0");
}

void require_non_negative(const std::string& where, const std::string& name, double v,
                          const std::string& unit, const std::string& zero_means) {
  if (!(std::isfinite(v) && v >= 0.0))
    fail(where, name, " = ", v, unit, "; expected a finite value >= 0 (0: ", zero_means, ")");
}

std::vector<double> log10_of(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(), [](double x) { return std::log10(x); });
  return out;
}

LineFit fit_line_of(const std::vector<double>& x, const std::vector<double>& y,
                    const std::string& where, const std::string& x_name,
                    const std::string& y_name) {
  require_equal_lengths(where, x_name, x, y_name, y);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      fail(where, "(", x_name, ", ", y_name, ")[", i, "] = (", x[i], ", ", y[i],
           "); expected finite values");
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  if (*lo == *hi)
    fail(where, x_name, " holds one distinct value (", *lo, ") in ", x.size(),
         " points; expected at least 2 distinct values");
  // Centred sums: slope = S_xy / S_xx, intercept = mean_y - slope mean_x, free of the
  // cancellation of the raw-moment formula when x is far from 0 (log10 of stresses ~ 7).
  const double n = static_cast<double>(x.size());
  const double mean_x = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double mean_y = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double s_xx = 0.0, s_xy = 0.0, s_yy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    s_xx += (x[i] - mean_x) * (x[i] - mean_x);
    s_xy += (x[i] - mean_x) * (y[i] - mean_y);
    s_yy += (y[i] - mean_y) * (y[i] - mean_y);
  }
  LineFit fit;
  fit.slope = s_xy / s_xx;
  fit.intercept = mean_y - fit.slope * mean_x;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (fit.slope * x[i] + fit.intercept);
    ss_res += r * r;
  }
  // Every y equal: the horizontal line is exact, while round-off in mean_y can leave S_yy and
  // SS_res both ~1e-35 with a meaningless ratio.
  const auto [y_lo, y_hi] = std::minmax_element(y.begin(), y.end());
  fit.r2 = *y_lo == *y_hi ? 1.0 : 1.0 - ss_res / s_yy;
  fit.points = x.size();
  fit.x_min = *lo;
  fit.x_max = *hi;
  return fit;
}

double determinant(const double m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Sum of squared residuals of the least-squares continuous two-segment line bending at x = bend,
// y = c0 + c1 min(x - bend, 0) + c2 max(x - bend, 0), from its 3x3 normal equations by Cramer's
// rule (nonsingular for increasing x and a bend in [x_1, x_{n-2}]: the basis columns are then
// independent).
double bent_line_residual(const std::vector<double>& x, const std::vector<double>& y, double bend) {
  double normal[3][3] = {}, rhs[3] = {};
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f[3] = {1.0, std::min(x[i] - bend, 0.0), std::max(x[i] - bend, 0.0)};
    for (int r = 0; r < 3; ++r) {
      rhs[r] += f[r] * y[i];
      for (int c = 0; c < 3; ++c) normal[r][c] += f[r] * f[c];
    }
  }
  const double det = determinant(normal);
  double coef[3];
  for (int k = 0; k < 3; ++k) {
    double m[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[r][c] = c == k ? rhs[r] : normal[r][c];
    coef[k] = determinant(m) / det;
  }
  double ssr = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double fit =
        coef[0] + coef[1] * std::min(x[i] - bend, 0.0) + coef[2] * std::max(x[i] - bend, 0.0);
    ssr += (y[i] - fit) * (y[i] - fit);
  }
  return ssr;
}

struct Minimum {
  double x, value;
};

// Golden-section search on [lo, hi] to a bracket of 1e-10 (in log10 sigma: a relative 2e-10 in
// sigma). The bent-line residual is smooth between neighbouring points, where no point changes
// segment, so each gap is searched on its own.
template <class Function>
Minimum golden_section_minimum(const Function& f, double lo, double hi) {
  const double shrink = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  Minimum left{b - shrink * (b - a), 0.0}, right{a + shrink * (b - a), 0.0};
  left.value = f(left.x);
  right.value = f(right.x);
  while (b - a > 1e-10) {
    if (left.value <= right.value) {
      b = right.x;
      right = left;
      left.x = b - shrink * (b - a);
      left.value = f(left.x);
    } else {
      a = left.x;
      left = right;
      right.x = a + shrink * (b - a);
      right.value = f(right.x);
    }
  }
  return left.value <= right.value ? left : right;
}

// Size classes of diameters [m], increasing: a class takes every diameter within
// size_class_tolerance of its smallest member and is named by its largest.
struct SizeClass {
  double diameter;  // [m]
  std::size_t count;
  double volume_sum;  // sum of d^3 [m^3], proportional to the class mass at equal density
};

std::vector<SizeClass> size_classes(const std::vector<double>& diameters,
                                    const std::string& where) {
  if (diameters.empty()) fail(where, "diameters is empty; expected at least one diameter");
  require_positive(where, "diameters", diameters, " m");
  std::vector<double> sorted = diameters;
  std::sort(sorted.begin(), sorted.end());
  std::vector<SizeClass> classes;
  double smallest_in_class = 0.0;
  for (const double d : sorted) {
    if (classes.empty() || d - smallest_in_class > size_class_tolerance * d) {
      classes.push_back({d, 0, 0.0});
      smallest_in_class = d;
    }
    classes.back().diameter = d;
    ++classes.back().count;
    classes.back().volume_sum += d * d * d;
  }
  return classes;
}

void require_network(const std::vector<double>& radii, const ContactPairs& contacts,
                     double relative_tolerance, const std::string& where) {
  if (radii.empty()) fail(where, "radii is empty; expected at least one radius");
  require_positive(where, "radii", radii, " m");
  if (!(std::isfinite(relative_tolerance) && relative_tolerance >= 0.0))
    fail(where, "relative_tolerance = ", relative_tolerance, "; expected a finite value >= 0");
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto [a, b] = contacts[k];
    if (a >= radii.size() || b >= radii.size())
      fail(where, "contacts[", k, "] = (", a, ", ", b, "); expected indices below the ",
           radii.size(), " radii");
    if (a == b)
      fail(where, "contacts[", k, "] = (", a, ", ", b, "); expected two distinct particles");
  }
}

bool same_size(double r_a, double r_b, double relative_tolerance) {
  return std::abs(r_a - r_b) <= relative_tolerance * std::max(r_a, r_b);
}

}  // namespace

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  return fit_line_of(x, y, "fit_line", "x", "y");
}

CompressionAnalysis analyse_compression(const std::vector<double>& sigma,
                                        const std::vector<double>& e, double fit_from_stress) {
  const std::string where = "analyse_compression";
  require_equal_lengths(where, "sigma", sigma, "e", e);
  if (sigma.size() < 4)
    fail(where, "sigma has ", sigma.size(),
         " points; expected at least 4 (2 per segment of the bent line)");
  require_positive(where, "sigma", sigma, " Pa");
  require_positive(where, "e", e, "");
  for (std::size_t i = 1; i < sigma.size(); ++i)
    if (!(sigma[i] > sigma[i - 1]))
      fail(where, "sigma[", i, "] = ", sigma[i], " Pa after ", sigma[i - 1],
           " Pa; expected strictly increasing stresses (the loading branch)");
  require_non_negative(where, "fit_from_stress", fit_from_stress, " Pa", "from the yield stress");

  const std::vector<double> log_sigma = log10_of(sigma), log_e = log10_of(e);
  const auto residual = [&](double bend) { return bent_line_residual(log_sigma, log_e, bend); };
  // The bend lies in [x_1, x_{n-2}] so that each segment holds at least 2 points; data points
  // are tried first, so a bend exactly at a point (residual 0 up to round-off) is found there.
  const std::size_t n = sigma.size();
  Minimum best{log_sigma[1], residual(log_sigma[1])};
  for (std::size_t i = 1; i + 2 < n; ++i) {
    const Minimum at_point{log_sigma[i + 1], residual(log_sigma[i + 1])};
    if (at_point.value < best.value) best = at_point;
  }
  for (std::size_t i = 1; i + 2 < n; ++i) {
    const Minimum inside = golden_section_minimum(residual, log_sigma[i], log_sigma[i + 1]);
    if (inside.value < best.value) best = inside;
  }

  CompressionAnalysis out;
  out.yield_stress = std::pow(10.0, best.x);
  // The relative 1e-6 keeps a point at the bend whichever side round-off puts the bend (even
  // 10^log10(sigma_i) can come back an ulp above sigma_i): far above the search's 2e-10, far
  // below any load step.
  const double threshold = std::max(out.yield_stress, fit_from_stress) * (1.0 - 1e-6);
  const auto first = static_cast<std::size_t>(
      std::lower_bound(sigma.begin(), sigma.end(), threshold) - sigma.begin());
  if (n - first < 2)
    fail(where, "fit_from_stress = ", fit_from_stress, " Pa with yield stress ", out.yield_stress,
         " Pa leaves ", n - first, " points at or above both; expected at least 2");
  const std::vector<double> x(log_sigma.begin() + first, log_sigma.end());
  out.e_log10_sigma =
      fit_line_of(x, std::vector<double>(e.begin() + first, e.end()), where, "log10 sigma", "e");
  out.log_e_log_sigma = fit_line_of(x, std::vector<double>(log_e.begin() + first, log_e.end()),
                                    where, "log10 sigma", "log10 e");
  out.fit_sigma_min = sigma[first];
  out.fit_sigma_max = sigma.back();
  return out;
}

std::vector<SizeFraction> grading_by_mass(const std::vector<double>& diameters) {
  const std::vector<SizeClass> classes = size_classes(diameters, "grading_by_mass");
  std::vector<SizeFraction> out;
  double finer = 0.0;
  for (const SizeClass& c : classes) {
    finer += c.volume_sum;
    out.push_back({c.diameter, finer});
  }
  // Dividing by the last running sum makes the last fraction exactly 1.
  for (SizeFraction& p : out) p.fraction /= finer;
  return out;
}

std::vector<SizeCount> number_larger_than(const std::vector<double>& diameters) {
  const std::vector<SizeClass> classes = size_classes(diameters, "number_larger_than");
  std::vector<SizeCount> out(classes.size());
  std::size_t larger = 0;
  for (std::size_t k = classes.size(); k-- > 0;) {
    out[k] = {classes[k].diameter, larger};
    larger += classes[k].count;
  }
  return out;
}

FractalFit fractal_dimension(const std::vector<double>& diameters, double d_lo, double d_hi,
                             std::size_t min_class_count) {
  const std::string where = "fractal_dimension";
  const std::vector<SizeClass> classes = size_classes(diameters, where);
  const bool automatic = d_lo == 0.0 && d_hi == 0.0;
  if (automatic) {
    // Fragmentation fills the size classes from the top down: the classes finer than the most
    // populous one are still filling (their parents have not broken often enough) and fall
    // below the power law. The range starts at the most populous class (the finest on a tie).
    auto peak = classes.begin();
    for (auto c = classes.begin(); c != classes.end(); ++c)
      if (c->count > peak->count) peak = c;
    if (peak->count < min_class_count)
      fail(where, "no size class holds min_class_count = ", min_class_count,
           " particles; expected one to start the automatic range");
    d_lo = peak->diameter;
    // Below the largest class; with one class the range is empty and fails below.
    d_hi = classes.size() >= 2 ? classes[classes.size() - 2].diameter : 0.0;
  } else if (!(std::isfinite(d_lo) && std::isfinite(d_hi) && d_lo > 0.0 && d_hi > d_lo)) {
    fail(where, "d_lo = ", d_lo, " m, d_hi = ", d_hi,
         " m; expected 0 < d_lo < d_hi, or both 0 for the automatic range");
  }

  std::vector<double> log_d, log_count;
  FractalFit out;
  std::size_t at_least = 0;  // N(L >= d), counted from the largest class down
  for (std::size_t k = classes.size(); k-- > 0;) {
    at_least += classes[k].count;
    const double d = classes[k].diameter;
    if (d < d_lo * (1.0 - size_class_tolerance) || d > d_hi * (1.0 + size_class_tolerance))
      continue;
    if (log_d.empty()) out.d_hi = d;
    out.d_lo = d;
    log_d.push_back(std::log10(d));
    log_count.push_back(std::log10(static_cast<double>(at_least)));
  }
  if (log_d.size() < 2)
    fail(where, log_d.size(), " size classes in [", d_lo, ", ", d_hi, "] m",
         automatic ? " (automatic range)" : "", "; expected at least 2");
  out.fit = fit_line_of(log_d, log_count, where, "log10 d", "log10 N");
  out.dimension = -out.fit.slope;
  return out;
}

double same_size_neighbour_fraction(const std::vector<double>& radii, const ContactPairs& contacts,
                                    double relative_tolerance) {
  const std::string where = "same_size_neighbour_fraction";
  require_network(radii, contacts, relative_tolerance, where);
  if (contacts.empty()) fail(where, "contacts is empty; expected at least one contact");
  std::vector<bool> touching(radii.size(), false), same_size_neighbour(radii.size(), false);
  for (const auto& [a, b] : contacts) {
    touching[a] = touching[b] = true;
    if (same_size(radii[a], radii[b], relative_tolerance))
      same_size_neighbour[a] = same_size_neighbour[b] = true;
  }
  const auto with_contacts = std::count(touching.begin(), touching.end(), true);
  const auto with_same = std::count(same_size_neighbour.begin(), same_size_neighbour.end(), true);
  return static_cast<double>(with_same) / static_cast<double>(with_contacts);
}

std::vector<SizeRankContacts> contacts_per_size_rank(const std::vector<double>& radii,
                                                     const ContactPairs& contacts,
                                                     double relative_tolerance) {
  require_network(radii, contacts, relative_tolerance, "contacts_per_size_rank");
  std::vector<std::size_t> by_size(radii.size());
  std::iota(by_size.begin(), by_size.end(), 0);
  std::stable_sort(by_size.begin(), by_size.end(),
                   [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });
  std::vector<SizeRankContacts> ranks;
  std::vector<std::size_t> rank_of(radii.size());
  double largest_in_class = 0.0;
  for (const std::size_t i : by_size) {
    if (ranks.empty() || largest_in_class - radii[i] > relative_tolerance * largest_in_class) {
      ranks.push_back({ranks.size(), 2.0 * radii[i], 0, 0.0, 0.0});
      largest_in_class = radii[i];
    }
    rank_of[i] = ranks.size() - 1;
    ++ranks.back().particles;
  }
  const auto equal_or_larger = [&](std::size_t neighbour, std::size_t self) {
    return radii[neighbour] >= radii[self] ||
           same_size(radii[neighbour], radii[self], relative_tolerance);
  };
  // The means hold sums over the class's particles until the division below.
  for (const auto& [a, b] : contacts) {
    ranks[rank_of[a]].mean_all += 1.0;
    ranks[rank_of[b]].mean_all += 1.0;
    if (equal_or_larger(b, a)) ranks[rank_of[a]].mean_equal_or_larger += 1.0;
    if (equal_or_larger(a, b)) ranks[rank_of[b]].mean_equal_or_larger += 1.0;
  }
  for (SizeRankContacts& r : ranks) {
    r.mean_all /= static_cast<double>(r.particles);
    r.mean_equal_or_larger /= static_cast<double>(r.particles);
  }
  return ranks;
}

LineFit creep_slope(const std::vector<double>& t, const std::vector<double>& e, double t_from) {
  const std::string where = "creep_slope";
  require_equal_lengths(where, "t", t, "e", e);
  require_positive(where, "t", t, " s");
  require_positive(where, "e", e, "");
  require_non_negative(where, "t_from", t_from, " s", "all points");
  std::vector<double> log_t, log_e;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t_from) continue;
    log_t.push_back(std::log10(t[i]));
    log_e.push_back(std::log10(e[i]));
  }
  if (log_t.size() < 2)
    fail(where, "t_from = ", t_from, " s leaves ", log_t.size(),
         " points with t >= t_from; expected at least 2");
  return fit_line_of(log_t, log_e, where, "log10 t", "log10 e");
}

DestructuringFit fit_destructuring(const std::vector<double>& sigma_c, const std::vector<double>& e_c,
                                   const std::vector<double>& sigma_u, const std::vector<double>& e_u,
                                   double yield_stress) {
  const std::string where = "fit_destructuring";
  require_equal_lengths(where, "sigma_c", sigma_c, "e_c", e_c);
  require_equal_lengths(where, "sigma_u", sigma_u, "e_u", e_u);
  require_positive(where, "sigma_c", sigma_c, " Pa");
  require_positive(where, "sigma_u", sigma_u, " Pa");
  if (sigma_u.size() < 2) fail(where, "sigma_u has ", sigma_u.size(), " points; expected at least 2");
  for (std::size_t i = 1; i < sigma_u.size(); ++i)
    if (!(sigma_u[i] > sigma_u[i - 1]))
      fail(where, "sigma_u[", i, "] = ", sigma_u[i], " Pa after ", sigma_u[i - 1],
           " Pa; expected strictly increasing stresses (the loading branch)");
  if (!(yield_stress > 1e3) || !std::isfinite(yield_stress))
    fail(where, "yield_stress = ", yield_stress, " Pa; expected a finite stress above 1 kPa");
  const std::vector<double> log_u = log10_of(sigma_u);
  std::vector<double> x, y;
  for (std::size_t k = 0; k < sigma_c.size(); ++k) {
    if (sigma_c[k] < yield_stress * (1.0 - 1e-6) || sigma_c[k] < sigma_u.front() || sigma_c[k] > sigma_u.back())
      continue;
    const double ls = std::log10(sigma_c[k]);
    const auto hi = static_cast<std::size_t>(
        std::max<std::ptrdiff_t>(1, std::lower_bound(log_u.begin(), log_u.end(), ls) - log_u.begin()));
    const double w = (ls - log_u[hi - 1]) / (log_u[hi] - log_u[hi - 1]);
    const double delta = e_c[k] - ((1.0 - w) * e_u[hi - 1] + w * e_u[hi]);
    if (!(delta > 0.0)) continue;
    x.push_back(std::log10(yield_stress / sigma_c[k]));
    y.push_back(std::log10(delta));
  }
  if (x.size() < 2)
    fail(where, "only ", x.size(), " cemented points at or above the yield stress ", yield_stress,
         " Pa lie above the uncemented line within its range; expected at least 2");
  DestructuringFit out;
  out.yield_stress = yield_stress;
  out.fit = fit_line_of(x, y, where, "log10(sigma_y / sigma)", "log10 delta_e");
  out.beta = out.fit.slope;
  out.additional_voids_at_yield = std::pow(10.0, out.fit.intercept);
  out.structure_index = out.additional_voids_at_yield / std::log10(yield_stress / 1e3);
  return out;
}

}  // namespace demfe::dem
