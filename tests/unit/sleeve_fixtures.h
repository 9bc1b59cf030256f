// Sleeve geometries of the membrane tests, given by the number of elements round the sleeve.
#pragma once

#include <cmath>

#include "membrane_fe/sleeve.h"

namespace demfe::membrane_fe {

// A sleeve of radius R and length L from z = 0 with `around` elements round its circumference:
// the element size 2 pi R / around, raised by 1e-9 so that the rounding in make_sleeve cannot
// add a segment [m].
inline SleeveGeometry sleeve_with_segments(double R, double L, unsigned int around) {
  SleeveGeometry g;
  g.radius = R;
  g.length = L;
  g.z_bottom = 0.0;
  g.element_size = 2.0 * M_PI * R / around * (1.0 + 1e-9);
  return g;
}

}  // namespace demfe::membrane_fe
