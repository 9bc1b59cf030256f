// Basic numeric types shared by the DEM kernel (Eigen only).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

namespace demfe::dem {

using Vec3 = Eigen::Vector3d;

// Stable identifier of a particle over its whole life (never reused within a run).
using GlobalId = std::uint32_t;

// Key of an unordered pair of global ids: the smaller id in the high word.
inline std::uint64_t pair_key(GlobalId a, GlobalId b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

}  // namespace demfe::dem
