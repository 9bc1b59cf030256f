// Material properties of particles and walls (SI units).
#pragma once

#include <string>

namespace demfe::dem {

struct Material {
  std::string name = "default";
  double density = 2650.0;          // [kg/m^3]
  double normal_stiffness = 1.0e7;  // [N/m], linear law, per body (combined in series)
  double shear_stiffness = 1.0e7;   // [N/m], linear law, per body (combined in series)
  double shear_modulus = 28.0e9;    // [Pa], Hertz–Mindlin
  double poisson_ratio = 0.25;      // [-], Hertz–Mindlin
  double friction = 0.5;            // [-], Coulomb coefficient; a contact uses the pair minimum
};

}  // namespace demfe::dem
