#include "dem/neighbour_search.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace demfe::dem {

namespace {
// 21 bits per axis: up to 2^21 cells per direction per level.
constexpr std::int64_t kAxisBits = 21;
constexpr std::int64_t kAxisMax = (std::int64_t{1} << kAxisBits) - 1;

inline std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  return (static_cast<std::uint64_t>(ix) << (2 * kAxisBits)) |
         (static_cast<std::uint64_t>(iy) << kAxisBits) | static_cast<std::uint64_t>(iz);
}
}  // namespace

void HierarchicalGrid::find_pairs(const ParticleStore& p, double skin,
                                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  pairs.clear();
  const std::size_t n = p.size();
  if (n < 2) return;

  Vec3 lo = p.position[0], hi = p.position[0];
  for (std::size_t i = 1; i < n; ++i) {
    lo = lo.cwiseMin(p.position[i]);
    hi = hi.cwiseMax(p.position[i]);
  }
  const double r_min = p.min_radius();
  const double r_max = p.max_radius();
  int nlev = 1;
  double h0 = 2.0 * r_min + skin;
  while (h0 * std::ldexp(1.0, nlev - 1) < 2.0 * r_max + skin) ++nlev;
  if (nlev > max_levels_) {
    // Fewer levels than the size range asks for: the finest one starts coarser.
    h0 = (2.0 * r_max + skin) / std::ldexp(1.0, max_levels_ - 1);
    nlev = max_levels_;
  }
  // Keep every level addressable in 21 bits per axis: coarsen the finest cell if the domain is
  // huge compared with the smallest particle (cost grows, correctness does not change).
  const double extent = (hi - lo).maxCoeff() + 2.0 * (2.0 * r_max + skin);
  double h_first = h0;
  while (extent / h_first > static_cast<double>(kAxisMax - 4)) h_first *= 2.0;

  levels_.assign(static_cast<std::size_t>(nlev), Level{});
  for (int l = 0; l < nlev; ++l) levels_[l].cell = std::max(h_first, h0 * std::ldexp(1.0, l));
  origin_ = lo - Vec3::Constant(2.0 * r_max + skin);

  level_of_.resize(n);
  std::vector<std::vector<std::pair<std::uint64_t, std::uint32_t>>> entries(levels_.size());
  for (std::size_t i = 0; i < n; ++i) {
    int l = 0;
    while (levels_[l].cell < 2.0 * p.radius[i] + skin && l + 1 < nlev) ++l;
    level_of_[i] = l;
    Level& L = levels_[l];
    L.max_radius = std::max(L.max_radius, p.radius[i]);
    const Vec3 c = (p.position[i] - origin_) / L.cell;
    entries[l].emplace_back(cell_key(static_cast<std::int64_t>(c.x()), static_cast<std::int64_t>(c.y()),
                                     static_cast<std::int64_t>(c.z())),
                            static_cast<std::uint32_t>(i));
  }
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    auto& e = entries[l];
    std::sort(e.begin(), e.end());
    Level& L = levels_[l];
    L.members.resize(e.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
      if (k == 0 || e[k].first != e[k - 1].first) {
        L.keys.push_back(e[k].first);
        L.begin.push_back(static_cast<std::uint32_t>(k));
      }
      L.members[k] = e[k].second;
    }
    L.begin.push_back(static_cast<std::uint32_t>(e.size()));
  }

  int nthreads = 1;
#ifdef _OPENMP
  nthreads = omp_get_max_threads();
#endif
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> local(
      static_cast<std::size_t>(nthreads));
#pragma omp parallel if (n > 4096)
  {
    int t = 0;
#ifdef _OPENMP
    t = omp_get_thread_num();
#endif
    auto& out = local[static_cast<std::size_t>(t)];
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& xi = p.position[i];
      const double ri = p.radius[i];
      const int li = level_of_[i];
      for (int l = li; l < nlev; ++l) {
        const Level& L = levels_[l];
        if (L.keys.empty()) continue;
        const double reach = ri + L.max_radius + skin;
        const Vec3 a = (xi - Vec3::Constant(reach) - origin_) / L.cell;
        const Vec3 b = (xi + Vec3::Constant(reach) - origin_) / L.cell;
        const std::int64_t x0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(a.x())));
        const std::int64_t y0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(a.y())));
        const std::int64_t z0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(a.z())));
        const std::int64_t x1 = std::min<std::int64_t>(kAxisMax, static_cast<std::int64_t>(b.x()));
        const std::int64_t y1 = std::min<std::int64_t>(kAxisMax, static_cast<std::int64_t>(b.y()));
        const std::int64_t z1 = std::min<std::int64_t>(kAxisMax, static_cast<std::int64_t>(b.z()));
        for (std::int64_t ix = x0; ix <= x1; ++ix)
          for (std::int64_t iy = y0; iy <= y1; ++iy) {
            // Cells along z with fixed (ix, iy) are contiguous in key order.
            const std::uint64_t k0 = cell_key(ix, iy, z0), k1 = cell_key(ix, iy, z1);
            auto it = std::lower_bound(L.keys.begin(), L.keys.end(), k0);
            for (; it != L.keys.end() && *it <= k1; ++it) {
              const std::size_t c = static_cast<std::size_t>(it - L.keys.begin());
              for (std::uint32_t m = L.begin[c]; m < L.begin[c + 1]; ++m) {
                const std::uint32_t j = L.members[m];
                if (l == li && j <= i) continue;
                const double cut = ri + p.radius[j] + skin;
                if ((p.position[j] - xi).squaredNorm() < cut * cut) {
                  const auto ii = static_cast<std::uint32_t>(i);
                  out.emplace_back(std::min(ii, j), std::max(ii, j));
                }
              }
            }
          }
      }
    }
  }
  std::size_t total = 0;
  for (const auto& v : local) total += v.size();
  pairs.reserve(total);
  for (const auto& v : local) pairs.insert(pairs.end(), v.begin(), v.end());
  std::sort(pairs.begin(), pairs.end());
}

void brute_force_pairs(const ParticleStore& p, double skin,
                       std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  pairs.clear();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if ((p.position[j] - p.position[i]).squaredNorm() < cut * cut)
        pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
    }
}

}  // namespace demfe::dem
