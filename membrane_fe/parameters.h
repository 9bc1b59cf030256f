// Parameters of the finite-element membrane, ParameterHandler subsection "FE membrane".
#pragma once

#include <deal.II/base/parameter_handler.h>

#include <string>

#include "membrane_fe/neo_hookean.h"

namespace demfe::membrane_fe {

// Bending stiffness of the sleeve: none (pure membrane, the default: a latex sleeve of
// t/R ~ 0.015 has a bending stiffness E t^3/12(1-nu^2) negligible against its membrane stiffness
// except within wrinkles, which tension-field theory resolves without it) or discrete hinges on
// the interior edges with D = E t^3/9 (hinge_bending.h).
enum class Bending { none, discrete_hinge };

// How the pressure load acts: on the current surface (follower, the physical load) or on the
// reference surface (dead, for verification only).
enum class PressureLoad { follower, dead };

// How the sleeve's free nodes move along the specimen axis: under their forces (free), or with
// the platens' affine field v_b + (v_t - v_b)(z - z_b)/H (affine; the coupling prescribes it), so
// the sleeve shortens evenly with the specimen while its nodes stay free radially and around.
enum class AxialMotion { free, affine };

// What the cell pressure on the sleeve leaves out: nothing (none: the grains feel p + T/r, the
// sleeve's hoop tension T adding to the pressure), the sleeve's own hoop tension (hoop tension:
// each band is loaded with p - I/P, its internal forces' inward radial resultant I over its
// radially projected area P, Membrane::correct_pressure_for_hoop_tension), or all the sleeve's
// tension on the specimen between the platen faces (membrane tension: the band's hoop part, and
// the rest of the sleeve's net radial load, the pull of its spans to the platens' edges, evenly,
// Membrane::correct_pressure_for_membrane_tension).
enum class PressureCorrection { none, hoop_tension, membrane_tension };

struct MembraneParameters {
  double young_modulus = 1.4e6;   // E [Pa]; mu = E/3
  double thickness = 3.0e-4;      // reference thickness H [m]
  double density = 1000.0;        // [kg/m^3]
  double element_size = 2.5e-3;   // target edge length of the sleeve mesh [m]
  // How much longer the sleeve is than the specimen, as a fraction of the specimen height [-]:
  // half of it lies on each platen's side, where the end ring is clamped (DESIGN §4: 20 %).
  double extra_length = 0.2;
  std::string mesh_file;          // Gmsh file of the sleeve (read_sleeve); empty: make_sleeve
  double damping = 0.0;           // mass-proportional damping coefficient alpha [1/s]
  Bending bending = Bending::none;
  Wrinkling wrinkling = Wrinkling::tension_field;
  PressureLoad pressure_load = PressureLoad::follower;
  AxialMotion axial_motion = AxialMotion::free;
  // Hoop-tension relief (Membrane::relieve_hoop_tension): checked every `hoop_relief_interval`
  // steps; a band of the sleeve whose mean hoop stretch exceeds 1 + hoop_relief_stretch grows its
  // reference circumference by the factor 1 + hoop_relief_increment. 0 stretch: off.
  double hoop_relief_stretch = 0.0;     // [-]
  // The same relief judged by the band's hoop tension T (relieve_hoop_tension_by_force): a band
  // grows when T/r exceeds hoop_relief_tension times the cell pressure. 0: off. At most one of
  // the two criteria is on.
  double hoop_relief_tension = 0.0;     // [-]
  double hoop_relief_increment = 0.005;  // [-]
  unsigned int hoop_relief_interval = 1000;  // [steps]
  // Membrane correction of the loading, updated every hoop_relief_interval steps.
  PressureCorrection pressure_correction = PressureCorrection::none;

  // Plate bending stiffness D = E H^3 / (12 (1 - nu^2)) with nu = 1/2 (incompressible) [N m].
  double bending_stiffness() const { return young_modulus * thickness * thickness * thickness / 9.0; }

  // Throws std::invalid_argument naming the first bad entry and its value.
  void validate() const;

  // Declares the subsection "FE membrane" with validators, defaults and units.
  static void declare(dealii::ParameterHandler& prm);
  // Reads the subsection "FE membrane" declared by declare(); validates.
  static MembraneParameters parse(dealii::ParameterHandler& prm);
};

}  // namespace demfe::membrane_fe
