#include "dem/measurements.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace demfe::dem {

// Every measurement here is of the specimen: boundary balls (ParticleFlags::boundary) are left out.

double solid_volume(const ParticleStore& p) {
  double v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) v += 4.0 / 3.0 * M_PI * p.radius[i] * p.radius[i] * p.radius[i];
  return v;
}

double total_surface_area(const ParticleStore& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) a += 4.0 * M_PI * p.radius[i] * p.radius[i];
  return a;
}

double mean_grain_diameter(const ParticleStore& p) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) {
      sum += 2.0 * p.radius[i];
      ++n;
    }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

double inertial_density(const ParticleStore& p) {
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) mass += 1.0 / p.inv_inertial_mass[i];
  const double v = solid_volume(p);
  return v > 0.0 ? mass / v : 0.0;
}

double inertial_number(double strain_rate, double d, double rho, double p) {
  return std::abs(strain_rate) * d * std::sqrt(rho / p);
}

double CylinderRegion::volume() const { return M_PI * radius * radius * (z_max - z_min); }

namespace {
// First and last index in [lo, hi] of the run of indices where `inside` holds, from an estimate
// `guess` of its first index: the estimate is moved by the exact test, so the run is the one a
// test of every index gives (inside is true on one run of consecutive indices). hi < lo: none.
template <class Inside>
std::pair<long, long> run_of_indices(long lo, long hi, long guess_first, long guess_last, const Inside& inside) {
  if (hi < lo) return {lo, hi};
  long a = std::clamp(guess_first, lo, hi), b = std::clamp(guess_last, lo, hi);
  while (a > lo && inside(a - 1)) --a;
  while (a <= b && !inside(a)) ++a;
  while (b < hi && inside(b + 1)) ++b;
  while (b >= a && !inside(b)) --b;
  return {a, b};
}
}  // namespace

VoxelCount voxel_count(const ParticleStore& p, const CylinderRegion& region, double cell) {
  if (!(cell > 0.0)) throw std::invalid_argument("voxel_count: cell size must be positive");
  if (!(region.radius > 0.0) || !(region.z_max > region.z_min))
    throw std::invalid_argument("voxel_count: empty region");
  VoxelCount out;
  out.cell = cell;
  const long nxy = static_cast<long>(std::ceil(2.0 * region.radius / cell));
  const long nz = static_cast<long>(std::ceil((region.z_max - region.z_min) / cell));
  const double x0 = -region.radius, z0 = region.z_min;
  auto centre = [&](long i, double origin) { return origin + (static_cast<double>(i) + 0.5) * cell; };
  // The cells of a row whose centre lies within distance^2 `reach2` of coordinate c along it, in
  // exact arithmetic (run_of_indices settles the ends by the floating-point test).
  const double inv_cell = 1.0 / cell;  // an estimate only: a product is cheaper than a quotient
  auto estimate = [&](double c, double reach2) {
    const double h = std::sqrt(std::max(0.0, reach2));
    return std::pair<long, long>(static_cast<long>(std::ceil((c - h - x0) * inv_cell - 0.5)),
                                 static_cast<long>(std::floor((c + h - x0) * inv_cell - 0.5)));
  };
  // The region's cells of each row j: those whose centre lies in the disc of radius R; layers
  // whose centre lies above z_max are not the region's.
  const double R2 = region.radius * region.radius;
  std::vector<std::pair<long, long>> disc_row(static_cast<std::size_t>(nxy));
  for (long j = 0; j < nxy; ++j) {
    const double cy = centre(j, x0);
    auto inside = [&](long i) {
      const double cx = centre(i, x0);
      return cx * cx + cy * cy <= R2;
    };
    const auto [guess_a, guess_b] = estimate(0.0, R2 - cy * cy);
    disc_row[static_cast<std::size_t>(j)] = run_of_indices(0, nxy - 1, guess_a, guess_b, inside);
  }
  long layers = nz;
  while (layers > 0 && centre(layers - 1, z0) > region.z_max) --layers;
  std::vector<std::uint8_t> solid(static_cast<std::size_t>(nxy * nxy * layers), 0);
  auto index = [&](long i, long j, long k) { return static_cast<std::size_t>((k * nxy + j) * nxy + i); };
  // Each sphere marks, row by row, the run of the region's cells whose centre it holds: in row
  // (j, k) those with dx^2 + dy^2 + dz^2 <= r^2, found at the ends of the run instead of cell by
  // cell. A cell is counted when it is first marked, so overlapping volume counts once.
  for (std::size_t q = 0; q < p.size(); ++q) {
    if (!p.is_grain(q)) continue;
    const Vec3& x = p.position[q];
    const double r = p.radius[q], r2 = r * r;
    const long i0 = std::max(0L, static_cast<long>(std::floor((x.x() - r - x0) / cell)));
    const long i1 = std::min(nxy - 1, static_cast<long>(std::floor((x.x() + r - x0) / cell)));
    const long j0 = std::max(0L, static_cast<long>(std::floor((x.y() - r - x0) / cell)));
    const long j1 = std::min(nxy - 1, static_cast<long>(std::floor((x.y() + r - x0) / cell)));
    const long k0 = std::max(0L, static_cast<long>(std::floor((x.z() - r - z0) / cell)));
    const long k1 = std::min(layers - 1, static_cast<long>(std::floor((x.z() + r - z0) / cell)));
    for (long k = k0; k <= k1; ++k) {
      const double dz = centre(k, z0) - x.z();
      for (long j = j0; j <= j1; ++j) {
        const double dy = centre(j, x0) - x.y();
        auto inside = [&](long i) {
          const double dx = centre(i, x0) - x.x();
          return dx * dx + dy * dy + dz * dz <= r2;
        };
        const auto [guess_a, guess_b] = estimate(x.x(), r2 - dy * dy - dz * dz);
        auto [a, b] = run_of_indices(i0, i1, guess_a, guess_b, inside);
        a = std::max(a, disc_row[static_cast<std::size_t>(j)].first);
        b = std::min(b, disc_row[static_cast<std::size_t>(j)].second);
        if (a > b) continue;
        const auto first = solid.begin() + static_cast<std::ptrdiff_t>(index(a, j, k));
        const auto last = first + (b - a + 1);
        out.solid_cells += static_cast<std::size_t>(std::count(first, last, std::uint8_t{0}));
        std::fill(first, last, std::uint8_t{1});
      }
    }
  }
  out.region_volume = region.volume();
  return out;
}

namespace {
Mat3 symmetric(const Mat3& m) { return 0.5 * (m + m.transpose()); }
}  // namespace

Mat3 average_stress(const System& s, double volume) {
  if (!(volume > 0.0)) throw std::invalid_argument("average_stress: volume must be positive");
  const ParticleStore& p = s.particles();
  Mat3 sum = Mat3::Zero();
  const auto& pairs = s.pair_list();
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const Vec3& f = s.pair_force(c);
    if (f.squaredNorm() == 0.0) continue;
    const std::uint32_t i = pairs[c].i, j = pairs[c].j;
    if (p.is_grain(i) && p.is_grain(j)) {
      sum += f * (p.position[j] - p.position[i]).transpose();
      continue;
    }
    // A grain against a boundary ball: like a wall contact, the grain's force times the branch
    // from the contact point to its centre (the sum over both ends of a grain pair is f (x) l).
    const Vec3 d = p.position[j] - p.position[i];
    const double dist = d.norm();
    const Vec3 xc = p.position[i] + (p.radius[i] - 0.5 * (p.radius[i] + p.radius[j] - dist)) * (d / dist);
    if (p.is_grain(j)) sum += f * (p.position[j] - xc).transpose();
    else sum += (-f) * (p.position[i] - xc).transpose();
  }
  for (const auto& wc : s.wall_contacts()) {
    if (wc.force_on_particle.squaredNorm() == 0.0) continue;
    sum += wc.force_on_particle * (-wc.arm).transpose();
  }
  s.bonds().for_each_load(p, [&](std::size_t ia, std::size_t ib, const Vec3&, const Vec3& f) {
    sum += f * (p.position[ib] - p.position[ia]).transpose();
  });
  return symmetric(sum / volume);
}

namespace {
// Volume [m^3] a sphere of radius a at distance d from the centre of a sphere of radius R has
// inside it: the lens of the two (e.g. Weisstein, "Sphere-Sphere Intersection"),
// V = pi (R + a - d)^2 (d^2 + 2 d a - 3 a^2 + 2 d R + 6 a R - 3 R^2) / (12 d).
double lens_volume(double R, double a, double d) {
  if (d >= R + a) return 0.0;
  if (d <= std::abs(R - a)) {  // one sphere inside the other
    const double s = std::min(R, a);
    return 4.0 / 3.0 * M_PI * s * s * s;
  }
  const double g = R + a - d;
  return M_PI * g * g * (d * d + 2.0 * d * a - 3.0 * a * a + 2.0 * d * R + 6.0 * a * R - 3.0 * R * R) / (12.0 * d);
}
}  // namespace

Mat3 measurement_sphere_stress(const System& s, const Vec3& centre, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("measurement sphere radius must be positive");
  const ParticleStore& p = s.particles();
  std::vector<double> inside(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = p.radius[i];
    if (!p.is_grain(i)) continue;  // a boundary ball holds no specimen stress
    inside[i] = lens_volume(radius, a, (p.position[i] - centre).norm()) / (4.0 / 3.0 * M_PI * a * a * a);
  }
  Mat3 sum = Mat3::Zero();
  const auto& pairs = s.pair_list();
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const Vec3& f = s.pair_force(c);  // on j; -f on i
    const std::uint32_t i = pairs[c].i, j = pairs[c].j;
    if (f.squaredNorm() == 0.0 || inside[i] + inside[j] == 0.0) continue;
    const Vec3 d = p.position[j] - p.position[i];
    const double dist = d.norm();
    const Vec3 n = d / dist;
    const double overlap = p.radius[i] + p.radius[j] - dist;
    const Vec3 xc = p.position[i] + (p.radius[i] - 0.5 * overlap) * n;
    sum += inside[i] * (xc - p.position[i]) * (-f).transpose() + inside[j] * (xc - p.position[j]) * f.transpose();
  }
  for (const auto& wc : s.wall_contacts())
    if (wc.force_on_particle.squaredNorm() > 0.0) sum += inside[wc.particle] * wc.arm * wc.force_on_particle.transpose();
  s.bonds().for_each_load(p, [&](std::size_t ia, std::size_t ib, const Vec3& xc, const Vec3& f) {
    sum += inside[ia] * (xc - p.position[ia]) * (-f).transpose() + inside[ib] * (xc - p.position[ib]) * f.transpose();
  });
  return symmetric(-sum / (4.0 / 3.0 * M_PI * radius * radius * radius));
}

double envelope_volume(const ParticleStore& p, double z_min, double z_max, double cell, double ball) {
  if (!(cell > 0.0)) throw std::invalid_argument("envelope_volume: cell size must be positive");
  if (!(z_max > z_min)) throw std::invalid_argument("envelope_volume: empty height range");
  if (!(ball >= 0.0)) throw std::invalid_argument("envelope_volume: ball radius must not be negative");
  // Each grain's reach: how far from the axis it extends, dilated by the ball.
  std::vector<std::size_t> order;
  std::vector<double> reach(p.size(), 0.0);
  double r_outer = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) {
      reach[i] = std::hypot(p.position[i].x(), p.position[i].y()) + p.radius[i] + ball;
      r_outer = std::max(r_outer, reach[i]);
      order.push_back(i);
    }
  if (r_outer == 0.0) return 0.0;
  const long n_theta = std::max(8L, static_cast<long>(std::ceil(2.0 * M_PI * r_outer / cell)));
  const long n_z = std::max(1L, static_cast<long>(std::ceil((z_max - z_min) / cell)));
  const double d_theta = 2.0 * M_PI / static_cast<double>(n_theta);
  const double d_z = (z_max - z_min) / static_cast<double>(n_z);
  std::vector<double> r_env(static_cast<std::size_t>(n_theta * n_z), 0.0);
  // Raises each ray's envelope radius to where it leaves grain i dilated by the ball.
  auto cover = [&](std::size_t i) {
    const Vec3& x = p.position[i];
    const double a = p.radius[i] + ball;  // the grain dilated by the ball
    const double rc = std::hypot(x.x(), x.y());
    const double phi = std::atan2(x.y(), x.x());
    const long k0 = std::max(0L, static_cast<long>(std::floor((x.z() - a - z_min) / d_z)));
    const long k1 = std::min(n_z - 1, static_cast<long>(std::floor((x.z() + a - z_min) / d_z)));
    for (long k = k0; k <= k1; ++k) {
      const double dz = z_min + (static_cast<double>(k) + 0.5) * d_z - x.z();
      if (dz * dz >= a * a) continue;
      const double s = std::sqrt(a * a - dz * dz);  // radius of the sphere's cut at this height
      // Rays theta within asin(s/rc) of phi meet the cut; all rays do when it covers the axis.
      const bool covers_axis = rc <= s;
      const double half = covers_axis ? M_PI : std::asin(s / rc);
      const long m0 = covers_axis ? 0 : static_cast<long>(std::floor((phi - half) / d_theta - 0.5));
      const long m1 = covers_axis ? n_theta - 1 : static_cast<long>(std::ceil((phi + half) / d_theta - 0.5));
      for (long m = m0; m <= m1; ++m) {
        const double theta = (static_cast<double>(m) + 0.5) * d_theta;
        // Far intersection of the ray with the cut: t = rc cos(theta - phi) + sqrt(s^2 - rc^2 sin^2(theta - phi)).
        const double sn = rc * std::sin(theta - phi);
        const double disc = s * s - sn * sn;
        if (disc < 0.0) continue;
        const double t = rc * std::cos(theta - phi) + std::sqrt(disc);
        const long mm = ((m % n_theta) + n_theta) % n_theta;
        double& r = r_env[static_cast<std::size_t>(k * n_theta + mm)];
        r = std::max(r, t);
      }
    }
  };
  // The grains in order of their reach rc + a from the axis, the outermost first: a ray
  // leaves a dilated grain at most at its reach, so a grain that reaches no further than the
  // lowest envelope radius of every row it spans changes nothing and is skipped. Those lowest
  // radii are brought up to date after every twentieth of the grains. Each ray's radius is a
  // maximum, so neither the order nor the skipping changes it. In the 7003-grain reference
  // specimen only the outermost grains are covered: 3.5 s to 0.33 s per call, the same volume
  // to the bit (measured 2026-12-24).
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return reach[i] > reach[j]; });
  std::vector<double> row_min(static_cast<std::size_t>(n_z), 0.0);
  const std::size_t chunk = std::max<std::size_t>(1, order.size() / 20);
  for (std::size_t q = 0; q < order.size(); ++q) {
    if (q > 0 && q % chunk == 0)
      for (long k = 0; k < n_z; ++k)
        row_min[static_cast<std::size_t>(k)] =
            *std::min_element(r_env.begin() + k * n_theta, r_env.begin() + (k + 1) * n_theta);
    const std::size_t i = order[q];
    const double z = p.position[i].z(), a = p.radius[i] + ball;
    const long k0 = std::max(0L, static_cast<long>(std::floor((z - a - z_min) / d_z)));
    const long k1 = std::min(n_z - 1, static_cast<long>(std::floor((z + a - z_min) / d_z)));
    double lowest = std::numeric_limits<double>::infinity();
    for (long k = k0; k <= k1; ++k) lowest = std::min(lowest, row_min[static_cast<std::size_t>(k)]);
    if (reach[i] > lowest) cover(i);
  }
  double v = 0.0;
  for (double r : r_env) {
    r = std::max(0.0, r - ball);  // back from the dilated surface to where the ball touches
    v += 0.5 * r * r * d_theta * d_z;
  }
  return v;
}

double coordination_number(const System& s) {
  const ParticleStore& p = s.particles();
  const std::size_t n = p.grain_count();
  if (n == 0) return 0.0;
  if (n == p.size()) return 2.0 * static_cast<double>(s.contact_count()) / static_cast<double>(n);
  std::size_t contacts = 0;  // grain–grain contacts carrying force
  const auto& pairs = s.pair_list();
  for (std::size_t c = 0; c < pairs.size(); ++c)
    contacts += p.is_grain(pairs[c].i) && p.is_grain(pairs[c].j) && s.pair_force(c).squaredNorm() > 0.0;
  return 2.0 * static_cast<double>(contacts) / static_cast<double>(n);
}

namespace {
std::vector<GradingPoint> grading(const ParticleStore& p, bool by_mass) {
  std::vector<double> d;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) d.push_back(2.0 * p.radius[i]);
  std::sort(d.begin(), d.end());
  double total = 0.0;
  for (const double x : d) total += by_mass ? x * x * x : 1.0;
  std::vector<GradingPoint> out;
  double cum = 0.0;
  for (const double x : d) {
    cum += by_mass ? x * x * x : 1.0;
    out.push_back({x, cum / total});
  }
  return out;
}
}  // namespace

std::vector<GradingPoint> grading_by_mass(const ParticleStore& p) { return grading(p, true); }
std::vector<GradingPoint> grading_by_number(const ParticleStore& p) { return grading(p, false); }

}  // namespace demfe::dem
