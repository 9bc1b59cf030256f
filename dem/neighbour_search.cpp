#include "dem/neighbour_search.h"

#include "dem/parallel_loops.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace demfe::dem {

namespace {
// Cell index along one axis of a level, clamped into the grid (a position outside the bounding
// box cannot occur; the clamp keeps a non-finite one from indexing out of range).
inline std::int64_t axis_cell(double coordinate, double cell, std::int64_t cells) {
  const double c = std::floor(coordinate / cell);
  if (!(c >= 0.0)) return 0;
  return c >= static_cast<double>(cells - 1) ? cells - 1 : static_cast<std::int64_t>(c);
}
}  // namespace

void HierarchicalGrid::find_pairs(const ParticleStore& p, double skin,
                                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  // a_i + a_j = skin/2 + skin/2 = skin exactly (halving is exact in binary floating point).
  uniform_margin_.assign(p.size(), 0.5 * skin);
  find_pairs(p, uniform_margin_, pairs);
}

void HierarchicalGrid::find_pairs(const ParticleStore& p, const std::vector<double>& margin,
                                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  pairs.clear();
  const std::size_t n = p.size();
  if (n < 2) return;

  Vec3 lo = p.position[0], hi = p.position[0];
  double min_diameter = 2.0 * p.radius[0] + 2.0 * margin[0];
  double max_diameter = min_diameter;
  bool finite = p.position[0].allFinite() && std::isfinite(min_diameter);
  for (std::size_t i = 1; i < n; ++i) {
    lo = lo.cwiseMin(p.position[i]);
    hi = hi.cwiseMax(p.position[i]);
    const double d = 2.0 * p.radius[i] + 2.0 * margin[i];  // reach diameter
    min_diameter = std::min(min_diameter, d);
    max_diameter = std::max(max_diameter, d);
    finite = finite && p.position[i].allFinite() && std::isfinite(d);
  }
  // A non-finite coordinate (a particle thrown out by an unstable step) would size the grid from
  // infinity or drop out of the bounds unseen (NaN); name the particle instead.
  if (!finite) {
    for (std::size_t i = 0; i < n; ++i)
      if (!p.position[i].allFinite() || !std::isfinite(p.radius[i] + margin[i]))
        throw std::runtime_error("neighbour search: particle " + std::to_string(p.global_id[i]) + " (index " +
                                 std::to_string(i) + ") has a non-finite position or radius; the step was unstable");
  }
  int nlev = 1;
  double h0 = min_diameter;
  while (h0 * std::ldexp(1.0, nlev - 1) < max_diameter) ++nlev;
  if (nlev > max_levels_) {
    // Fewer levels than the size range asks for: the finest one starts coarser.
    h0 = max_diameter / std::ldexp(1.0, max_levels_ - 1);
    nlev = max_levels_;
  }
  // The grid spans the bounding box with a margin of one coarsest cell on each side.
  const double box_margin = max_diameter;
  origin_ = lo - Vec3::Constant(box_margin);
  const Vec3 span = hi - lo + Vec3::Constant(2.0 * box_margin);
  // A particle flung far away (an unstable step) would overflow the cell indices: 2^40 cells of
  // the finest size along an axis is more than any packing needs by far.
  if (span.maxCoeff() / h0 > std::ldexp(1.0, 40)) {
    std::size_t far = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (p.position[i].cwiseAbs().maxCoeff() > p.position[far].cwiseAbs().maxCoeff()) far = i;
    throw std::runtime_error("neighbour search: the particles span " + std::to_string(span.maxCoeff()) +
                             " m, over 2^40 cells of " + std::to_string(h0) + " m; particle " +
                             std::to_string(p.global_id[far]) + " (index " + std::to_string(far) +
                             ") lies farthest out: the step was unstable");
  }
  auto cells_along = [](double length, double cell) {
    return static_cast<std::int64_t>(std::floor(length / cell)) + 1;
  };
  auto cell_count = [&](double cell) {
    return static_cast<double>(cells_along(span.x(), cell)) * static_cast<double>(cells_along(span.y(), cell)) *
           static_cast<double>(cells_along(span.z(), cell));
  };
  const double max_cells = std::max(65536.0, 8.0 * static_cast<double>(n));
  double h_first = h0;
  while (cell_count(h_first) > max_cells) h_first *= 2.0;

  levels_.resize(static_cast<std::size_t>(nlev));  // keeps the arrays' capacity between rebuilds
  for (int l = 0; l < nlev; ++l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    L.max_reach = 0.0;
    L.count = 0;
    L.cell = std::max(h_first, h0 * std::ldexp(1.0, l));
    L.nx = cells_along(span.x(), L.cell);
    L.ny = cells_along(span.y(), L.cell);
    L.nz = cells_along(span.z(), L.cell);
  }

  // Counting sort of the particles into the cells of their levels.
  level_of_.resize(n);
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int l = 0;
    while (levels_[static_cast<std::size_t>(l)].cell < 2.0 * p.radius[i] + 2.0 * margin[i] && l + 1 < nlev) ++l;
    level_of_[i] = l;
    Level& L = levels_[static_cast<std::size_t>(l)];
    L.max_reach = std::max(L.max_reach, p.radius[i] + margin[i]);
    ++L.count;
    const Vec3 c = p.position[i] - origin_;
    cell_of_[i] = static_cast<std::size_t>(
        (axis_cell(c.x(), L.cell, L.nx) * L.ny + axis_cell(c.y(), L.cell, L.ny)) * L.nz + axis_cell(c.z(), L.cell, L.nz));
  }
  for (auto& L : levels_) {
    if (L.count == 0) {
      L.begin.clear();
      continue;
    }
    L.begin.assign(static_cast<std::size_t>(L.nx * L.ny * L.nz) + 1, 0);
    L.members.resize(L.count);
  }
  for (std::size_t i = 0; i < n; ++i) ++levels_[static_cast<std::size_t>(level_of_[i])].begin[cell_of_[i] + 1];
  for (auto& L : levels_)
    for (std::size_t c = 1; c < L.begin.size(); ++c) L.begin[c] += L.begin[c - 1];
  // Particles enter their cells in index order, so each cell lists them ascending.
  for (std::size_t i = 0; i < n; ++i) {
    Level& L = levels_[static_cast<std::size_t>(level_of_[i])];
    L.members[L.begin[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }
  for (auto& L : levels_) {  // the fill moved each offset to its cell's end: shift back
    for (std::size_t c = L.begin.size(); c-- > 1;) L.begin[c] = L.begin[c - 1];
    if (!L.begin.empty()) L.begin[0] = 0;
  }

  int nthreads = 1;
#ifdef _OPENMP
  nthreads = omp_get_max_threads();
#endif
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> local(
      static_cast<std::size_t>(nthreads));
  // Particle i's candidate pairs with the particles of levels 0 to its own (of its own level,
  // those with j > i), appended to `out`.
  auto find_partners = [&](std::size_t i, std::vector<std::pair<std::uint32_t, std::uint32_t>>& out) {
    const Vec3& xi = p.position[i];
    const double ri = p.radius[i];
    const double ai = margin[i];
    const int li = level_of_[i];
    for (int l = 0; l <= li; ++l) {
      const Level& L = levels_[static_cast<std::size_t>(l)];
      if (L.count == 0) continue;
      const double reach = ri + ai + L.max_reach;
      const Vec3 a = xi - Vec3::Constant(reach) - origin_;
      const Vec3 b = xi + Vec3::Constant(reach) - origin_;
      const std::int64_t x0 = axis_cell(a.x(), L.cell, L.nx), x1 = axis_cell(b.x(), L.cell, L.nx);
      const std::int64_t y0 = axis_cell(a.y(), L.cell, L.ny), y1 = axis_cell(b.y(), L.cell, L.ny);
      const std::int64_t z0 = axis_cell(a.z(), L.cell, L.nz), z1 = axis_cell(b.z(), L.cell, L.nz);
      for (std::int64_t ix = x0; ix <= x1; ++ix)
        for (std::int64_t iy = y0; iy <= y1; ++iy) {
          // Cells z0..z1 of the column (ix, iy) are consecutive: one run of members.
          const std::size_t column = static_cast<std::size_t>((ix * L.ny + iy) * L.nz);
          const std::uint32_t m_end = L.begin[column + static_cast<std::size_t>(z1) + 1];
          for (std::uint32_t m = L.begin[column + static_cast<std::size_t>(z0)]; m < m_end; ++m) {
            const std::uint32_t j = L.members[m];
            if (l == li && j <= i) continue;
            const double cut = (ri + p.radius[j]) + (ai + margin[j]);
            if ((p.position[j] - xi).squaredNorm() < cut * cut) {
              const auto ii = static_cast<std::uint32_t>(i);
              out.emplace_back(std::min(ii, j), std::max(ii, j));
            }
          }
        }
    }
  };
  if (!share_among_threads(n)) {
    for (std::size_t i = 0; i < n; ++i) find_partners(i, local[0]);
  } else {
#ifdef _OPENMP
#pragma omp parallel
    {
      auto& out = local[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) find_partners(i, out);
    }
#endif
  }
  // Sorted by (i, j): a counting sort on i, then each particle's few partners in order.
  first_count_.assign(n + 1, 0);
  std::size_t total = 0;
  for (const auto& v : local) {
    total += v.size();
    for (const auto& pr : v) ++first_count_[pr.first + 1];
  }
  for (std::size_t i = 1; i <= n; ++i) first_count_[i] += first_count_[i - 1];
  pairs.resize(total);
  for (const auto& v : local)
    for (const auto& pr : v) pairs[first_count_[pr.first]++] = pr;
  std::size_t start = 0;
  for (std::size_t i = 0; i < n; ++i) {  // first_count_[i] is now the end of particle i's run
    std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(start), pairs.begin() + static_cast<std::ptrdiff_t>(first_count_[i]));
    start = first_count_[i];
  }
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
