#include "membrane_fe/parameters.h"

#include "membrane_fe/format_number.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace demfe::membrane_fe {

namespace {

void require_positive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("FE membrane: ") + name + " must be positive, got " +
                                format_number(value));
}

}  // namespace

void MembraneParameters::validate() const {
  require_positive("Young modulus", young_modulus);
  require_positive("thickness", thickness);
  require_positive("density", density);
  require_positive("element size", element_size);
  if (!(extra_length >= 0.0 && extra_length <= 1.0))
    throw std::invalid_argument("FE membrane: extra length must be in [0, 1] (a fraction of the specimen height), got " +
                                format_number(extra_length));
  if (!(damping >= 0.0) || !std::isfinite(damping))
    throw std::invalid_argument("FE membrane: damping must be non-negative, got " + format_number(damping));
  if (!(hoop_relief_stretch >= 0.0) || !std::isfinite(hoop_relief_stretch))
    throw std::invalid_argument("FE membrane: hoop relief stretch must be non-negative (0 = off), got " +
                                format_number(hoop_relief_stretch));
  if (!(hoop_relief_tension >= 0.0 && hoop_relief_tension < 1.0))
    throw std::invalid_argument("FE membrane: hoop relief tension must be in [0, 1) (a fraction of the cell pressure, 0 = off), got " +
                                format_number(hoop_relief_tension));
  if (hoop_relief_stretch > 0.0 && hoop_relief_tension > 0.0)
    throw std::invalid_argument("FE membrane: hoop relief stretch = " + format_number(hoop_relief_stretch) +
                                " and hoop relief tension = " + format_number(hoop_relief_tension) +
                                " exclude each other: the relief is judged by one of them, set the other to 0");
  if (!(hoop_relief_increment > 0.0 && hoop_relief_increment <= 0.1))
    throw std::invalid_argument("FE membrane: hoop relief increment must be in (0, 0.1], got " +
                                format_number(hoop_relief_increment));
  if (hoop_relief_interval == 0)
    throw std::invalid_argument("FE membrane: hoop relief interval must be at least 1 step, got 0");
}

void MembraneParameters::declare(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  using dealii::Patterns::Selection;
  prm.enter_subsection("FE membrane");
  prm.declare_entry("Young modulus", "1.4e6", Double(0.0),
                    "Young modulus E of the sleeve [Pa]; incompressible neo-Hookean, shear modulus E/3.");
  prm.declare_entry("thickness", "3e-4", Double(0.0),
                    "Reference (unstretched) thickness of the sleeve [m].");
  prm.declare_entry("density", "1000", Double(0.0), "Mass density of the sleeve [kg/m^3].");
  prm.declare_entry("element size", "2.5e-3", Double(0.0),
                    "Target edge length of the triangles of the sleeve mesh [m]; an accuracy knob "
                    "(the polygonal sleeve of radius R errs in hoop force by about (h/2R)^2/2).");
  prm.declare_entry("extra length", "0.2", Double(0.0, 1.0),
                    "How much longer the sleeve is than the specimen, as a fraction of the specimen height "
                    "[-]: half of the extra length lies on each platen's side, whose o-ring clamps the end "
                    "ring there, so the sleeve turns round the platen edge instead of ending at it (with "
                    "the rings at the faces, 0, the 100 kPa main job folds at 14 % axial strain). A mesh "
                    "file must span the longer sleeve.");
  prm.declare_entry("mesh file", "", dealii::Patterns::Anything(),
                    "Gmsh mesh (.msh, format 2 or 4, ASCII) of the sleeve's triangles, its nodes on the "
                    "specimen's cylinder and its two boundary loops where the rings are clamped (at the "
                    "platen faces for extra length 0); relative to the scene file. Empty: the sleeve is "
                    "generated with 'element size'.");
  prm.declare_entry("damping", "0", Double(0.0),
                    "Mass-proportional damping coefficient alpha of the explicit dynamics [1/s]: "
                    "nodal force -alpha m v; alpha = 2 omega damps the mode omega critically.");
  prm.declare_entry("bending", "none", Selection("none|discrete hinge"),
                    "Bending stiffness of the sleeve: none (pure membrane) or discrete hinge (rotation-free "
                    "hinges on the interior edges, plate stiffness D = E t^3/9 [N m] for nu = 1/2).");
  prm.declare_entry("wrinkling", "tension field", Selection("none|tension field"),
                    "Treatment of in-plane compression: none (elastic law carries it) or tension field "
                    "(wrinkled and slack regions carry no compressive principal stress).");
  prm.declare_entry("hoop relief stretch", "0", Double(0.0),
                    "Hoop-tension relief as the reference study's membrane had it [-]: a band of the sleeve "
                    "(one element high) whose mean hoop stretch exceeds 1 + this value grows its reference "
                    "circumference by 'hoop relief increment', so the sleeve's hoop tension stops adding to "
                    "sigma3 as the specimen bulges. 0: off (the elastic sleeve). The study used 0.01.");
  prm.declare_entry("hoop relief tension", "0", Double(0.0, 1.0),
                    "Hoop-tension relief judged by the sleeve's tension [-]: a band (one element high) "
                    "grows its reference circumference by 'hoop relief increment' when its mean hoop "
                    "tension T [N/m] exceeds this value times the cell pressure times the band's radius, "
                    "so T/r, what the hoop tension adds to the radial stress on the grains, stays below "
                    "this fraction of sigma3. 0: off. Excludes 'hoop relief stretch'.");
  prm.declare_entry("hoop relief increment", "0.005", Double(0.0, 0.1),
                    "Relative growth of a band's reference circumference per relief [-] (the study: 0.005).");
  prm.declare_entry("hoop relief interval", "1000", dealii::Patterns::Integer(1),
                    "Steps between two hoop-relief checks and pressure corrections [-].");
  prm.declare_entry("pressure correction", "none", Selection("none|hoop tension|membrane tension"),
                    "Membrane correction of the cell pressure: none (the grains feel the pressure plus "
                    "T/r, T [N/m] the sleeve's hoop tension and r [m] its radius) or hoop tension (each "
                    "band of the sleeve, one element high, is loaded with p - I/P [Pa], I [N] the inward "
                    "radial resultant of its internal forces and P [m^2] its radially projected area, "
                    "T/r on a smooth sleeve; updated every 'hoop relief interval' steps, so the grains "
                    "feel the cell pressure p; the sleeve keeps its stiffness and its bridging of the voids), "
                    "or membrane tension (each band's hoop part, and the rest of the sleeve's net inward "
                    "radial load on the grains between the platen faces, the pull of its spans from the "
                    "platens' edges and of its meridional tension over a bulge, spread evenly over them, "
                    "so that they carry p P; the load kept within [0, 2p]). "
                    "Combines with either hoop relief.");
  prm.declare_entry("axial motion", "free", Selection("free|affine"),
                    "How the sleeve's nodes move along the specimen axis: free (under the membrane's "
                    "stresses, the pressure and the grains' friction) or affine (with the platens, each "
                    "node at v_b + (v_t - v_b)(z - z_b)/H, so the sleeve shortens evenly with the "
                    "specimen; radially and around the nodes stay free).");
  prm.declare_entry("pressure load", "follower", Selection("follower|dead"),
                    "Cell pressure on the current surface (follower) or on the reference surface (dead, "
                    "for verification only).");
  prm.leave_subsection();
}

MembraneParameters MembraneParameters::parse(dealii::ParameterHandler& prm) {
  MembraneParameters p;
  prm.enter_subsection("FE membrane");
  p.young_modulus = prm.get_double("Young modulus");
  p.thickness = prm.get_double("thickness");
  p.density = prm.get_double("density");
  p.element_size = prm.get_double("element size");
  p.damping = prm.get_double("damping");
  p.extra_length = prm.get_double("extra length");
  p.mesh_file = prm.get("mesh file");
  p.bending = prm.get("bending") == "discrete hinge" ? Bending::discrete_hinge : Bending::none;
  p.wrinkling = prm.get("wrinkling") == "tension field" ? Wrinkling::tension_field : Wrinkling::none;
  p.pressure_load = prm.get("pressure load") == "dead" ? PressureLoad::dead : PressureLoad::follower;
  p.axial_motion = prm.get("axial motion") == "affine" ? AxialMotion::affine : AxialMotion::free;
  p.hoop_relief_stretch = prm.get_double("hoop relief stretch");
  p.hoop_relief_tension = prm.get_double("hoop relief tension");
  p.hoop_relief_increment = prm.get_double("hoop relief increment");
  p.hoop_relief_interval = static_cast<unsigned int>(prm.get_integer("hoop relief interval"));
  const std::string correction = prm.get("pressure correction");
  p.pressure_correction = correction == "hoop tension"       ? PressureCorrection::hoop_tension
                          : correction == "membrane tension" ? PressureCorrection::membrane_tension
                                                             : PressureCorrection::none;
  prm.leave_subsection();
  p.validate();
  return p;
}

}  // namespace demfe::membrane_fe
