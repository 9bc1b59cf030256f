// Broad-phase neighbour search with a hierarchical (multi-level) grid (DESIGN §3
// "Neighbour search"; the idea of MercuryDPM's HGrid and LAMMPS' multi bins).
//
// Level l has cubic cells of edge h_l = h_0 2^l, h_0 = 2 r_min + skin. A particle lives in the
// finest level whose cells are at least its diameter plus the skin. A particle searches its own
// level and every coarser level only, so each search touches at most 27 cells per level and the
// cost per particle does not grow with the size ratio, where a single grid sized for the largest
// particle puts thousands of fragments in one cell. Same-level pairs are kept once (j > i);
// a cross-level pair is found only by its smaller member.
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

  // All pairs (i, j), i < j (local indices), with |x_i - x_j| < r_i + r_j + skin, sorted.
  void find_pairs(const ParticleStore& p, double skin,
                  std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs);

  std::size_t level_count() const { return levels_.size(); }

 private:
  struct Level {
    double cell = 0.0;         // cell edge h_l [m]
    double max_radius = 0.0;   // largest radius stored in this level [m]
    std::vector<std::uint64_t> keys;     // sorted cell keys of the occupied cells
    std::vector<std::uint32_t> begin;    // offsets into `members` (size keys.size()+1)
    std::vector<std::uint32_t> members;  // particle indices grouped by cell
  };
  int max_levels_;
  std::vector<Level> levels_;
  std::vector<int> level_of_;
  Vec3 origin_ = Vec3::Zero();
};

// Reference O(N^2) search with the same contract, for tests.
void brute_force_pairs(const ParticleStore& p, double skin,
                       std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs);

}  // namespace demfe::dem
