#include "dem/specimen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace demfe::dem {

namespace {

double sphere_volume_d(double d) { return M_PI / 6.0 * d * d * d; }

void scale_to_volume(std::vector<double>& d, double target) {
  double v = 0.0;
  for (const double x : d) v += sphere_volume_d(x);
  const double f = std::cbrt(target / v);
  for (auto& x : d) x *= f;
}

void check_voids_ratio(double e) {
  if (!(e > 0.0) || !std::isfinite(e))
    throw std::invalid_argument("voids ratio must be positive, got " + std::to_string(e));
}

}  // namespace

std::vector<double> monodisperse_diameters(double d0, double container_volume, double voids_ratio) {
  check_voids_ratio(voids_ratio);
  const double vs = container_volume / (1.0 + voids_ratio);
  const auto n = static_cast<std::size_t>(std::llround(vs / sphere_volume_d(d0)));
  if (n == 0) throw std::invalid_argument("the container holds no particle of this size");
  std::vector<double> d(n, d0);
  scale_to_volume(d, vs);
  return d;
}

std::vector<double> continuous_grading_diameters(double d_min, double uniformity, double container_volume,
                                                 double voids_ratio, std::mt19937_64& rng) {
  check_voids_ratio(voids_ratio);
  if (!(uniformity >= 1.0))
    throw std::invalid_argument("coefficient of uniformity must be >= 1, got " + std::to_string(uniformity));
  const double vs = container_volume / (1.0 + voids_ratio);
  std::vector<double> d;
  if (uniformity == 1.0) return monodisperse_diameters(d_min, container_volume, voids_ratio);
  const double d_max = d_min * uniformity * uniformity;
  // Inverse CDF of the number density ~ d^-4 on [d_min, d_max]:
  //   F(d) = (d_min^-3 - d^-3)/(d_min^-3 - d_max^-3).
  const double a = std::pow(d_min, -3.0), b = std::pow(d_max, -3.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double v = 0.0;
  while (v < vs) {
    const double x = std::pow(a - u(rng) * (a - b), -1.0 / 3.0);
    // Keep the last particle only if it brings the volume closer to the target.
    if (v + sphere_volume_d(x) > vs && vs - v < v + sphere_volume_d(x) - vs) break;
    d.push_back(x);
    v += sphere_volume_d(x);
  }
  scale_to_volume(d, vs);
  return d;
}

std::vector<double> diameters_from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the size file");
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "d_m") throw std::runtime_error(path + ":1: expected the header 'd_m', found '" + line + "'");
  std::vector<double> d;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    std::istringstream s(line);
    double x;
    std::string extra;
    if (!(s >> x) || (s >> extra) || !(x > 0.0) || !std::isfinite(x))
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected one positive diameter in metres");
    d.push_back(x);
  }
  if (d.empty()) throw std::runtime_error(path + ": no diameters");
  return d;
}

std::uint64_t relax(System& s, double ratio, std::uint64_t max_steps, std::uint64_t min_steps) {
  std::uint64_t k = 0;
  for (; k < max_steps; ++k) {
    s.step();
    if (k + 1 >= min_steps && k % 50 == 0 && s.unbalanced_force_ratio() < ratio) return k + 1;
  }
  return k;
}

RadiusExpansionReport expand_radii(System& s, const std::vector<double>& diameters,
                                   const CylinderRegion& region, int material,
                                   const RadiusExpansionSettings& settings, std::mt19937_64& rng) {
  if (!(settings.initial_fraction > 0.0 && settings.initial_fraction <= 1.0))
    throw std::invalid_argument("initial fraction must be in (0, 1]");
  if (settings.increments == 0) throw std::invalid_argument("expansion needs at least one increment");
  // Largest first: big particles are the hardest to place.
  std::vector<double> final_r(diameters.size());
  for (std::size_t k = 0; k < diameters.size(); ++k) final_r[k] = 0.5 * diameters[k];
  std::sort(final_r.begin(), final_r.end(), std::greater<>());
  const double f0 = settings.initial_fraction;
  const double cell = 2.0 * f0 * final_r.front();
  // Hashed grid of placed (reduced) particles for the overlap test.
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  auto key = [&](long i, long j, long k) {
    return (static_cast<std::uint64_t>(i + (1 << 20)) << 42) | (static_cast<std::uint64_t>(j + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(k + (1 << 20));
  };
  auto cell_of = [&](double x) { return static_cast<long>(std::floor(x / cell)); };
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t first = s.particles().size();
  std::vector<GlobalId> ids;  // global ids: local indices change when the system sorts
  for (const double rf : final_r) {
    const double r = f0 * rf;
    const double rho_max = region.radius - r;
    if (rho_max <= 0.0 || region.z_max - region.z_min <= 2.0 * r)
      throw std::runtime_error("a particle of diameter " + std::to_string(2.0 * rf) +
                               " m does not fit in the container at the initial fraction");
    bool placed = false;
    for (unsigned attempt = 0; attempt < settings.max_placement_attempts && !placed; ++attempt) {
      const double rho = rho_max * std::sqrt(u(rng)), phi = 2.0 * M_PI * u(rng);
      const Vec3 x(rho * std::cos(phi), rho * std::sin(phi),
                   region.z_min + r + (region.z_max - region.z_min - 2.0 * r) * u(rng));
      const long ci = cell_of(x.x()), cj = cell_of(x.y()), ck = cell_of(x.z());
      bool free = true;
      for (long i = ci - 1; i <= ci + 1 && free; ++i)
        for (long j = cj - 1; j <= cj + 1 && free; ++j)
          for (long k = ck - 1; k <= ck + 1 && free; ++k) {
            const auto it = grid.find(key(i, j, k));
            if (it == grid.end()) continue;
            for (const std::size_t q : it->second) {
              const double cut = r + s.particles().radius[q];
              if ((s.particles().position[q] - x).squaredNorm() < cut * cut) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      const std::size_t idx = s.add_particle(x, r, material);
      grid[key(ci, cj, ck)].push_back(idx);
      ids.push_back(s.particles().global_id[idx]);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("could not place particle " + std::to_string(ids.size() + 1) + " of " +
                               std::to_string(final_r.size()) + " after " +
                               std::to_string(settings.max_placement_attempts) +
                               " random tries: lower the initial fraction");
  }
  RadiusExpansionReport rep;
  const std::uint64_t steps0 = s.step_count();
  for (unsigned inc = 1; inc <= settings.increments; ++inc) {
    const double f = f0 + (1.0 - f0) * inc / settings.increments;
    for (std::size_t k = 0; k < ids.size(); ++k) s.set_radius(s.particles().index_of(ids[k]), f * final_r[k]);
    for (unsigned c = 0; c < settings.cycles_per_increment; ++c) s.step();
  }
  relax(s, settings.relaxation_ratio, settings.max_relaxation_steps);
  // The specimen starts at rest: particles rattling in free flight keep their speed (local
  // damping acts on forces only), so their motion is removed here.
  for (const GlobalId id : ids) {
    const std::size_t i = s.particles().index_of(id);
    s.particles().velocity[i].setZero();
    s.particles().angular_velocity[i].setZero();
  }
  rep.particles = s.particles().size() - first;
  rep.steps = s.step_count() - steps0;
  rep.voids_ratio = region.volume() / solid_volume(s.particles()) - 1.0;
  rep.residual_mean_stress = average_stress(s, region.volume()).trace() / 3.0;
  rep.unbalanced_ratio = s.unbalanced_force_ratio();
  return rep;
}

std::vector<PackedSphere> read_packing(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the packing file");
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "x_m,y_m,z_m,r_m")
    throw std::runtime_error(path + ":1: expected the header 'x_m,y_m,z_m,r_m', found '" + line + "'");
  std::vector<PackedSphere> out;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    double x, y, z, r;
    std::string extra;
    if (!(s >> x >> y >> z >> r) || (s >> extra))
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected four numbers x_m,y_m,z_m,r_m");
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !(r > 0.0) || !std::isfinite(r))
      throw std::runtime_error(path + ":" + std::to_string(n) +
                               ": coordinates must be finite and the radius positive");
    out.push_back({Vec3(x, y, z), r});
  }
  if (out.empty()) throw std::runtime_error(path + ": the packing holds no particle");
  return out;
}

void write_packing(const std::string& path, const ParticleStore& p) {
  std::ostringstream s;
  s << "x_m,y_m,z_m,r_m\n" << std::setprecision(17);
  for (std::size_t i = 0; i < p.size(); ++i)
    s << p.position[i].x() << ',' << p.position[i].y() << ',' << p.position[i].z() << ',' << p.radius[i] << '\n';
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open '" + tmp + "' for writing");
    out << s.str();
    if (!out.flush()) throw std::runtime_error("cannot write '" + tmp + "'");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace demfe::dem
