// Broad-phase neighbour search with a hierarchical (multi-level) grid (DESIGN §3
// "Neighbour search"; the idea of MercuryDPM's HGrid and LAMMPS' multi bins).
//
// Each particle i has a margin a_i (its share of the Verlet skin); the search reports the pairs
// with |x_i - x_j| < (r_i + r_j) + (a_i + a_j), i.e. the overlapping pairs of the spheres of
// reach radius r_i + a_i. Level l has cubic cells of edge h_l = h_0 2^l, h_0 = the smallest
// reach diameter. A particle lives in the finest level whose cells are at least its reach
// diameter. A particle searches its own level and every finer level, so a large grain reads the
// small cells around it, and a fragment does not read the coarse cells of the grains around it,
// each holding several grains it is not near (at d_max/d_min = 250 that halves the candidates).
// The cost per particle does not grow with the size ratio, where a single grid sized for the
// largest particle puts thousands of fragments in one cell. Same-level pairs are kept once
// (j > i); a cross-level pair is found only by its larger member.
//
// Each level is a dense array of cells over the packing's bounding box, filled by a counting
// sort (cells in x, y, z order, z fastest), so the cells z0..z1 of one (x, y) column hold one
// contiguous run of particles: a search reads nine runs per level, with no lookups. The finest
// cell is coarsened until a level has at most max(2^16, 8 N) cells, which bounds the memory
// and the fill cost; a coarser finest level only puts more small particles in a cell.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "dem/particle_store.h"

namespace demfe::dem {

class HierarchicalGrid {
 public:
  // max_levels = 1 makes a single uniform grid sized for the largest particle (the reference
  // the benchmark compares against).
  explicit HierarchicalGrid(int max_levels = 64) : max_levels_(max_levels < 1 ? 1 : max_levels) {}

  // All pairs (i, j), i < j (local indices), with |x_i - x_j| < (r_i + r_j) + (a_i + a_j),
  // sorted; margin[i] = a_i >= 0 [m].
  void find_pairs(const ParticleStore& p, const std::vector<double>& margin,
                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs);
  // The same with one skin for all: |x_i - x_j| < r_i + r_j + skin (a_i = skin/2).
  void find_pairs(const ParticleStore& p, double skin,
                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs);

  std::size_t level_count() const { return levels_.size(); }

 private:
  struct Level {
    double cell = 0.0;         // cell edge h_l [m]
    double max_reach = 0.0;    // largest reach radius r + a stored in this level [m]
    std::int64_t nx = 0, ny = 0, nz = 0;  // cells per axis
    std::size_t count = 0;                // particles in this level
    std::vector<std::uint32_t> begin;     // per cell (x, y, z order), offset into `members`; nx ny nz + 1
    std::vector<std::uint32_t> members;   // particle indices grouped by cell
  };
  int max_levels_;
  std::vector<Level> levels_;
  std::vector<int> level_of_;
  std::vector<std::size_t> cell_of_;  // cell index of each particle in its level
  std::vector<std::size_t> first_count_;  // counting sort of the pairs by their first index
  std::vector<double> uniform_margin_;    // a_i = skin/2 for the one-skin overload
  Vec3 origin_ = Vec3::Zero();
};

// Reference O(N^2) search with the same contract, for tests.
void brute_force_pairs(const ParticleStore& p, double skin,
                       std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs);

}  // namespace demfe::dem
