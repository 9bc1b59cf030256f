#include "coupling/scene_parameters.h"

#include <deal.II/base/utilities.h>

namespace demfe::coupling {

using dealii::Patterns::Bool;
using dealii::Patterns::Double;
using dealii::Patterns::Anything;
using dealii::Patterns::Integer;
using dealii::Patterns::Selection;

void SceneSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Scene");
  prm.declare_entry("name", "", Anything(),
                    "Run name, used for the default output directory runs/<name>. "
                    "Empty: the scene file's name without extension.");
  prm.declare_entry("procedure", "platen compression", Selection("platen compression|oedometer|creep|triaxial"),
                    "Load program. 'platen compression': the top platen moves down at a "
                    "prescribed speed until a target axial strain. 'oedometer': one-dimensional "
                    "compression in stress increments by a servo-controlled top platen, each held "
                    "to equilibrium, then optional unloading (subsection Oedometer). 'creep': the "
                    "oedometer loading to its maximum stress, then held there while strengths "
                    "degrade with creep time (subsections Creep, Breakage). 'triaxial': "
                    "isotropic consolidation to the cell pressure, then shear by the top platen "
                    "(subsection Triaxial; needs Container/lateral boundary = fe membrane).");
  prm.declare_entry("seed", "1", Integer(0), "Seed of every random choice of the scene [-].");
  prm.declare_entry("threads", "0", Integer(0, 1024),
                    "Number of threads of the force and integration loops [-]; 0 = all cores.");
  prm.leave_subsection();
}

void SceneSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Scene");
  name = prm.get("name");
  procedure = prm.get("procedure");
  seed = static_cast<unsigned int>(prm.get_integer("seed"));
  threads = static_cast<unsigned int>(prm.get_integer("threads"));
  prm.leave_subsection();
}

void SpecimenSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Specimen");
  prm.declare_entry("generation", "lattice", Selection("lattice|radius expansion|file"),
                    "How the particles are created. 'lattice': layers of a square lattice "
                    "filling the container, sizes drawn uniformly around the mean diameter and "
                    "positions jittered; 'radius expansion': sizes from 'grading' for the target "
                    "'voids ratio', created at random positions at 'initial fraction' of their "
                    "size and expanded in the container (height required); 'file': positions and "
                    "radii read from 'packing file'.");
  prm.declare_entry("grading", "monodisperse", Selection("monodisperse|continuous|file"),
                    "Sizes for radius expansion: 'monodisperse' (diameter = particle diameter), "
                    "'continuous' (by mass a straight line in log d through d10 and d60 = C_u d10, "
                    "from d_min to d_min C_u^2), or 'file' (diameters from 'sizes file').");
  prm.declare_entry("voids ratio", "0.9", Double(0.01, 10.0),
                    "Target voids ratio e_0 of radius expansion [-]; the particle count follows "
                    "from it and the container volume.");
  prm.declare_entry("minimum diameter", "0.002", Double(1e-9), "d_min of the continuous grading [m].");
  prm.declare_entry("uniformity coefficient", "2.0", Double(1.0, 100.0),
                    "C_u = d60/d10 of the continuous grading [-].");
  prm.declare_entry("sizes file", "", Anything(),
                    "Diameters for grading = file: text with header 'd_m', one diameter per line "
                    "[m], used as given.");
  prm.declare_entry("initial fraction", "0.2", Double(0.01, 1.0),
                    "Radius expansion: particles are created at this fraction of their size [-].");
  prm.declare_entry("expansion increments", "100", Integer(1),
                    "Radius expansion: increments from the initial to the final size [-].");
  prm.declare_entry("cycles per increment", "50", Integer(0),
                    "Radius expansion: steps cycled after each increment [-].");
  prm.declare_entry("generation friction", "0.0", Double(0.0, 10.0),
                    "Grain friction during radius expansion [-] (low friction packs densely); the "
                    "grains' own friction applies afterwards.");
  prm.declare_entry("relaxation ratio", "1e-3", Double(0.0, 1.0),
                    "Radius expansion ends by cycling until the unbalanced-force ratio is below "
                    "this [-] (or 'max relaxation steps').");
  prm.declare_entry("max relaxation steps", "20000", Integer(0),
                    "Upper bound of the final relaxation [-].");
  prm.declare_entry("residual stress limit", "1e4", Double(0.0),
                    "Largest mean stress allowed to remain after radius expansion [Pa]; above it "
                    "the target is too dense and the densest achievable voids ratio is reported.");
  prm.declare_entry("particle diameter", "0.002", Double(1e-9),
                    "Mean particle diameter d_0 [m].");
  prm.declare_entry("diameter spread", "0.0", Double(0.0, 0.9),
                    "Relative half-width of the uniform size distribution around d_0 [-] "
                    "(0 = monodisperse).");
  prm.declare_entry("particle count", "500", Integer(1),
                    "Number of particles created by the lattice generation [-].");
  prm.declare_entry("lattice gap", "0.02", Double(0.0, 1.0),
                    "Gap between lattice sites as a fraction of the largest diameter [-].");
  prm.declare_entry("jitter", "0.5", Double(0.0, 1.0),
                    "Random displacement of each lattice site, per axis, as a fraction of the "
                    "free room between two largest neighbours [-]; at most 1, so no two "
                    "particles overlap.");
  prm.declare_entry("packing file", "", Anything(),
                    "Packing to load when generation = file: CSV with header 'x_m,y_m,z_m,r_m' "
                    "(one particle per line, SI units).");
  prm.leave_subsection();
}

void SpecimenSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Specimen");
  generation = prm.get("generation");
  grading = prm.get("grading");
  voids_ratio = prm.get_double("voids ratio");
  d_min = prm.get_double("minimum diameter");
  uniformity = prm.get_double("uniformity coefficient");
  sizes_file = prm.get("sizes file");
  initial_fraction = prm.get_double("initial fraction");
  increments = static_cast<unsigned int>(prm.get_integer("expansion increments"));
  cycles_per_increment = static_cast<unsigned int>(prm.get_integer("cycles per increment"));
  generation_friction = prm.get_double("generation friction");
  relaxation_ratio = prm.get_double("relaxation ratio");
  max_relaxation_steps = static_cast<unsigned int>(prm.get_integer("max relaxation steps"));
  residual_stress_limit = prm.get_double("residual stress limit");
  particle_diameter = prm.get_double("particle diameter");
  diameter_spread = prm.get_double("diameter spread");
  particle_count = static_cast<unsigned int>(prm.get_integer("particle count"));
  lattice_gap = prm.get_double("lattice gap");
  jitter = prm.get_double("jitter");
  packing_file = prm.get("packing file");
  prm.leave_subsection();
}

void ContainerSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Container");
  prm.declare_entry("diameter", "0.03", Double(1e-6), "Inner diameter of the container [m].");
  prm.declare_entry("height", "0", Double(0.0),
                    "Initial distance between the platens [m]; 0 = just above the specimen.");
  prm.declare_entry("wall friction", "0.0", Double(0.0, 10.0),
                    "Coulomb friction coefficient of platens and cylinder [-].");
  prm.declare_entry("wall normal stiffness", "1e8", Double(1.0),
                    "Normal stiffness of the walls for the linear law [N/m] "
                    "(in series with the grain's).");
  prm.declare_entry("wall shear stiffness", "1e8", Double(1.0),
                    "Shear stiffness of the walls for the linear law [N/m].");
  prm.declare_entry("lateral boundary", "rigid cylinder",
                    Selection("none|rigid cylinder|servo cylinder|bonded-ball membrane|fe membrane"),
                    "What confines the specimen laterally: nothing, a rigid cylinder of fixed "
                    "diameter, a rigid cylinder whose radius is servo-controlled to the cell "
                    "pressure (triaxial; its speed cap below, its gain and acceleration cap those "
                    "of subsection Oedometer), the bonded-ball "
                    "membrane of the reference study, or the finite-element membrane (triaxial).");
  prm.declare_entry("servo integral steps", "1000", Double(0.0),
                    "Integral time of the servo cylinder's controller, in steps [-]: the summed "
                    "stress error removes the lag a proportional servo keeps while the specimen "
                    "dilates (dem/servo.h); 0 gives the proportional PFC3D servo. Only with "
                    "lateral boundary = servo cylinder.");
  prm.declare_entry("servo cylinder max speed", "0.1", Double(1e-9, 100.0),
                    "Speed cap of the servo cylinder's radius [m/s]. It must exceed the radial "
                    "speed at which the specimen dilates in shear, about the radius times the "
                    "axial strain rate; kept apart from Oedometer/max platen speed so that a "
                    "slow platen servo does not hold the cylinder back. Only with lateral "
                    "boundary = servo cylinder.");
  prm.leave_subsection();
}

void ContainerSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Container");
  diameter = prm.get_double("diameter");
  height = prm.get_double("height");
  wall_friction = prm.get_double("wall friction");
  wall_normal_stiffness = prm.get_double("wall normal stiffness");
  wall_shear_stiffness = prm.get_double("wall shear stiffness");
  lateral_boundary = prm.get("lateral boundary");
  servo_integral_steps = prm.get_double("servo integral steps");
  servo_cylinder_max_speed = prm.get_double("servo cylinder max speed");
  prm.leave_subsection();
}

void GrainSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Grains");
  prm.declare_entry("density", "2650", Double(1e-3), "Solid density of the grains [kg/m^3].");
  prm.declare_entry("friction", "0.5", Double(0.0, 10.0),
                    "Coulomb friction coefficient between grains [-].");
  prm.leave_subsection();
}

void GrainSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Grains");
  density = prm.get_double("density");
  friction = prm.get_double("friction");
  prm.leave_subsection();
}

void ContactSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Contact law");
  prm.declare_entry("model", "hertz_mindlin", Selection("linear|hertz_mindlin"),
                    "Contact law of grain–grain and grain–wall contacts.");
  prm.enter_subsection("Linear");
  prm.declare_entry("normal stiffness", "1e7", Double(1e-6),
                    "Normal stiffness k_n of one grain [N/m]; a contact uses k_nA k_nB/(k_nA+k_nB).");
  prm.declare_entry("shear stiffness", "1e7", Double(1e-6),
                    "Shear stiffness k_s of one grain [N/m]; combined in series like k_n.");
  prm.leave_subsection();
  prm.enter_subsection("Hertz-Mindlin");
  prm.declare_entry("shear modulus", "28e9", Double(1.0), "Shear modulus G of the grains [Pa].");
  prm.declare_entry("poisson ratio", "0.25", Double(0.0, 0.4999),
                    "Poisson's ratio nu of the grains [-].");
  prm.leave_subsection();
  prm.leave_subsection();
}

void ContactSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Contact law");
  model = prm.get("model");
  prm.enter_subsection("Linear");
  normal_stiffness = prm.get_double("normal stiffness");
  shear_stiffness = prm.get_double("shear stiffness");
  prm.leave_subsection();
  prm.enter_subsection("Hertz-Mindlin");
  shear_modulus = prm.get_double("shear modulus");
  poisson_ratio = prm.get_double("poisson ratio");
  prm.leave_subsection();
  prm.leave_subsection();
}

void NumericsSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Numerics");
  prm.declare_entry("local damping", "0.7", Double(0.0, 0.99),
                    "Coefficient alpha of local non-viscous damping F_d = -alpha |F| sign(v) "
                    "[-] (PFC3D 3.x used 0.7). Accuracy knob: measure its effect.");
  prm.declare_entry("viscous damping", "0.0", Double(0.0, 1.0),
                    "Critical damping ratio of viscous dashpots at every contact [-].");
  prm.declare_entry("time step safety", "0.8", Double(1e-3, 1.0),
                    "Fraction of the PFC critical time step min(sqrt(m/k_tran), sqrt(I/k_rot)) "
                    "used as the step [-]. Accuracy knob.");
  prm.declare_entry("time step update interval", "50", Integer(1),
                    "Steps between re-evaluations of the critical time step [-].");
  prm.declare_entry("fixed time step", "0", Double(0.0),
                    "Time step [s]; 0 = automatic (safety fraction of the critical step).");
  prm.declare_entry("density scaling step", "0", Double(0.0),
                    "Target time step of density scaling [s]; 0 = off. Inertial masses are raised "
                    "per particle so that this step is stable (gravity keeps the real mass). "
                    "Accuracy knob: watch inertial_number and kinetic_to_work in history.csv.");
  prm.declare_entry("skin fraction", "0.1", Double(1e-3, 2.0),
                    "Verlet skin of the neighbour lists as a fraction of the smallest radius [-]; "
                    "lists are rebuilt when a particle has moved half the skin. The sphere-membrane contact "
                    "keeps its candidate triangles with the same skin, until particles and membrane nodes "
                    "have moved a skin together.");
  prm.declare_entry("moving skin steps", "20", Double(0.0, 1e6),
                    "Steps of motion a fast particle's share of the Verlet skin covers [-]: at a "
                    "rebuild each particle gets max(skin/2, |v| dt x this), at most the mean radius, "
                    "so that a few fragments flying at metres per second do not force a rebuild every "
                    "step; 0 = one skin for all. A speed knob only: the lists stay exact, results "
                    "change by round-off at most (docs/performance.md).");
  prm.declare_entry("spatial sort interval", "0", Integer(0),
                    "Neighbour-list rebuilds between spatial sorts of the particles (Z-order of "
                    "cells of the smallest diameter, so that neighbours in space are neighbours in "
                    "memory) [-]; 0 = never. A speed knob only: it changes the order of sums "
                    "(round-off), not the physics. Worth it from about 10000 grains, whose arrays "
                    "outgrow the processor caches (docs/performance.md); 10 is a good value.");
  prm.declare_entry("gravity", "0", Double(0.0, 1e4),
                    "Gravitational acceleration acting along -z [m/s^2].");
  prm.declare_entry("guard interval", "10", Integer(1),
                    "Steps between the stability guards (non-finite values, runaway motion, deep "
                    "overlaps, escaped particles, inverted membrane triangles) [-]; they also run "
                    "before every checkpoint, so a bad state is never saved.");
  prm.declare_entry("guard step travel", "0.1", Double(1e-6),
                    "Runaway-motion guard: the largest distance a particle may travel in one step "
                    "as a fraction of its radius, |v| dt / r [-] (quasi-static tests: ~1e-6).");
  prm.declare_entry("guard overlap", "0.5", Double(1e-3),
                    "Deep-overlap guard: the largest overlap of two grains (or a grain and a wall) "
                    "as a fraction of the smaller radius [-] (fragments inside their parent are "
                    "exempt).");
  prm.leave_subsection();
}

void NumericsSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Numerics");
  local_damping = prm.get_double("local damping");
  viscous_damping = prm.get_double("viscous damping");
  time_step_safety = prm.get_double("time step safety");
  time_step_update_interval = static_cast<unsigned int>(prm.get_integer("time step update interval"));
  fixed_time_step = prm.get_double("fixed time step");
  density_scaling_step = prm.get_double("density scaling step");
  skin_fraction = prm.get_double("skin fraction");
  moving_skin_steps = prm.get_double("moving skin steps");
  spatial_sort_interval = static_cast<unsigned int>(prm.get_integer("spatial sort interval"));
  gravity = prm.get_double("gravity");
  guard_interval = static_cast<unsigned int>(prm.get_integer("guard interval"));
  guard_step_travel = prm.get_double("guard step travel");
  guard_overlap = prm.get_double("guard overlap");
  prm.leave_subsection();
}

void BondsSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Bonds");
  prm.declare_entry("model", "none", Selection("none|parallel|contact"),
                    "Cementation bonds between grains: none, parallel bonds (Potyondy & Cundall "
                    "2004: a cement disc carrying force and moment) or contact bonds (a point "
                    "bond carrying force only).");
  prm.declare_entry("installation", "contacts", Selection("contacts|proximity"),
                    "Where bonds are made once the specimen is ready: at the existing contacts, "
                    "or between all pairs whose surfaces are within a gap.");
  prm.declare_entry("gap", "0", Double(0.0),
                    "Proximity installation: surface gap within which grains are bonded, used "
                    "when bonds per particle is 0 [m].");
  prm.declare_entry("bonds per particle", "0", Double(0.0, 100.0),
                    "Proximity installation: target mean number of bonds per particle (2 bonds / "
                    "particles); the gap is then found automatically; 0 = use the gap [-].");
  prm.declare_entry("diameter", "0.002", Double(0.0),
                    "Parallel bond: fixed bond diameter; 0 = radius multiplier times the smaller "
                    "grain radius [m].");
  prm.declare_entry("radius multiplier", "1", Double(0.0),
                    "Parallel bond with diameter 0: bond radius = multiplier x min(R_a, R_b) [-].");
  prm.declare_entry("normal stiffness", "15e12", Double(0.0),
                    "Normal stiffness: per area for parallel bonds [Pa/m] (the reference study's "
                    "15e12 Pa/m), or of the point bond for contact bonds [N/m].");
  prm.declare_entry("shear stiffness", "15e12", Double(0.0),
                    "Shear stiffness: per area for parallel bonds [Pa/m], or of the point bond "
                    "for contact bonds [N/m].");
  prm.declare_entry("normal strength", "37.5e6", Double(0.0),
                    "Mean tensile strength: of the rim stress sigma_max for parallel bonds [Pa], "
                    "of the normal force for contact bonds [N].");
  prm.declare_entry("shear strength", "37.5e6", Double(0.0),
                    "Mean shear strength: of the rim stress tau_max for parallel bonds [Pa], of "
                    "the shear force for contact bonds [N].");
  prm.declare_entry("strength distribution", "single",
                    Selection("single|uniform range|uniform cv|normal|weibull"),
                    "Distribution of bond strengths around the mean (normal and shear drawn "
                    "independently; Weibull with scale mean / Gamma(1 + 1/m)).");
  prm.declare_entry("weibull modulus", "0.5", Double(0.01, 100.0), "Weibull distribution: modulus m [-].");
  prm.declare_entry("strength half range", "0", Double(0.0),
                    "Uniform range distribution: half-width of the interval around the mean, in "
                    "the units of the strengths [Pa or N].");
  prm.declare_entry("strength coefficient of variation", "0.2", Double(0.0, 10.0),
                    "Uniform cv and normal distributions: coefficient of variation (uniform cv at "
                    "most 1/sqrt(3); normal draws below zero are redrawn) [-].");
  prm.declare_entry("check mode", "real time", Selection("real time|breakage rounds"),
                    "When bonds are checked against their strengths: every step, or at the "
                    "breakage rounds of the Breakage subsection, before the grains (as in the "
                    "reference study). Accuracy knob.");
  prm.declare_entry("breakage mode", "protect", Selection("delete|durable|protect"),
                    "Bonds of a breaking grain: delete (they fail with it), durable (the fragments "
                    "are re-bonded to the former partners with the same properties), protect (a "
                    "grain cannot break while any bond is attached).");
  prm.declare_entry("histogram bins", "20", Integer(1, 10000),
                    "Bins of the bond strength histograms in bond_strengths.csv [-].");
  prm.leave_subsection();
}

void BondsSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Bonds");
  model = prm.get("model");
  installation = prm.get("installation");
  gap = prm.get_double("gap");
  bonds_per_particle = prm.get_double("bonds per particle");
  diameter = prm.get_double("diameter");
  radius_multiplier = prm.get_double("radius multiplier");
  normal_stiffness = prm.get_double("normal stiffness");
  shear_stiffness = prm.get_double("shear stiffness");
  normal_strength = prm.get_double("normal strength");
  shear_strength = prm.get_double("shear strength");
  distribution = prm.get("strength distribution");
  weibull_modulus = prm.get_double("weibull modulus");
  half_range = prm.get_double("strength half range");
  coefficient_of_variation = prm.get_double("strength coefficient of variation");
  check_mode = prm.get("check mode");
  breakage_mode = prm.get("breakage mode");
  histogram_bins = static_cast<unsigned int>(prm.get_integer("histogram bins"));
  prm.leave_subsection();
}

void BreakageSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Breakage");
  prm.declare_entry("model", "none", Selection("none|octahedral shear stress"),
                    "Grain crushing: none, or a grain splits when its octahedral shear stress q "
                    "reaches its strength.");
  prm.declare_entry("strength distribution", "weibull", Selection("weibull|single|uniform range|uniform cv"),
                    "Distribution of grain strengths at each size; the alternatives have the "
                    "Weibull mean q_0(d) Gamma(1 + 1/m).");
  prm.declare_entry("weibull modulus", "3.3", Double(0.01, 100.0),
                    "Weibull modulus m of grain strengths; also sets the size hardening 3/m or "
                    "2/m [-].");
  prm.declare_entry("characteristic strength", "37.5e6", Double(1.0),
                    "q_0: strength with 37 % survival probability at the reference diameter [Pa].");
  prm.declare_entry("reference diameter", "0.002", Double(1e-9),
                    "d_0: diameter at which q_0 is given [m].");
  prm.declare_entry("size hardening", "3/m", Selection("3/m|2/m|1/2"),
                    "Exponent b of q_0(d) = q_0 (d/d_0)^(-b): 3/m volume flaws, 2/m surface "
                    "flaws, 1/2 Griffith [-].");
  prm.declare_entry("strength half range", "10e6", Double(0.0),
                    "Uniform range distribution: half-width of the interval around the mean "
                    "[Pa].");
  prm.declare_entry("strength coefficient of variation", "0.3", Double(0.0, 0.577),
                    "Uniform cv distribution: coefficient of variation, at most 1/sqrt(3) so "
                    "that no strength is negative [-].");
  prm.declare_entry("comminution limit", "0", Double(0.0),
                    "Grains of this diameter or smaller never break; 0 = no limit [m].");
  prm.declare_entry("fragments", "2", Integer(2, 4),
                    "Equal fragments a grain splits into (2 on the minor principal axis; 3 or 4 "
                    "in the major-minor plane) [-].");
  prm.declare_entry("fragment release steps", "0", Integer(0, 100000000),
                    "Steps over which the overlap between the fragments of a split grain is "
                    "released (their contact force grows from zero); 0 = at once, as in the "
                    "reference study. Accuracy and stability knob [-].");
  prm.declare_entry("check mode", "interval", Selection("interval|relaxation"),
                    "When breakage is checked: every check interval of simulated time, or when "
                    "the unbalanced-force ratio falls below the relaxation ratio and no split "
                    "grain's fragments are still being released (at the latest after the check "
                    "interval). Accuracy knob.");
  prm.declare_entry("check interval", "0.003", Double(1e-12),
                    "Simulated time between breakage checks of the whole sample [s]. Accuracy "
                    "knob (the reference study used 0.003 s).");
  prm.declare_entry("relaxation ratio", "0.001", Double(1e-9, 1.0),
                    "Relaxation mode: unbalanced-force ratio below which the sample counts as "
                    "relaxed and is checked [-]. Accuracy knob: on the silica oedometer 0.01 "
                    "ended the stages before the sample had relaxed and it then broke to dust "
                    "at 19 MPa; 0.001 followed the interval mode's line to 28 MPa in a third "
                    "of its time (docs/accuracy_cost.md).");
  prm.declare_entry("minimum check steps", "100", Integer(1),
                    "Relaxation mode: steps at least between two checks [-].");
  prm.declare_entry("grading stresses", "10e6, 20e6, 30e6", dealii::Patterns::List(Double(0.0), 0, 1000),
                    "Oedometer stages [Pa] (comma-separated) at which the packing is written "
                    "as packing_<MPa>MPa.csv for grading curves and fractal dimensions.");
  prm.leave_subsection();
}

void BreakageSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Breakage");
  model = prm.get("model");
  distribution = prm.get("strength distribution");
  weibull_modulus = prm.get_double("weibull modulus");
  characteristic_strength = prm.get_double("characteristic strength");
  reference_diameter = prm.get_double("reference diameter");
  size_hardening = prm.get("size hardening");
  half_range = prm.get_double("strength half range");
  coefficient_of_variation = prm.get_double("strength coefficient of variation");
  comminution_limit = prm.get_double("comminution limit");
  fragments = static_cast<unsigned int>(prm.get_integer("fragments"));
  release_steps = static_cast<unsigned int>(prm.get_integer("fragment release steps"));
  check_mode = prm.get("check mode");
  check_interval = prm.get_double("check interval");
  relaxation_ratio = prm.get_double("relaxation ratio");
  minimum_check_steps = static_cast<unsigned int>(prm.get_integer("minimum check steps"));
  grading_stresses.clear();
  for (const auto& v : dealii::Utilities::split_string_list(prm.get("grading stresses")))
    grading_stresses.push_back(dealii::Utilities::string_to_double(v));
  prm.leave_subsection();
}

void CreepSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Creep");
  prm.declare_entry("model", "none", Selection("none|time-dependent strength"),
                    "Creep: none, or strengths degrading as q(t) = q(t_0) (t_0/t)^(1/n); needs "
                    "Scene/procedure = creep and a breakage model.");
  prm.declare_entry("slow crack exponent", "10", Double(0.01, 1000.0),
                    "n of the strength degradation (t_0/t)^(1/n) [-].");
  prm.declare_entry("reference time", "0.001", Double(1e-12),
                    "t_0: creep time at which the strengths are those drawn [s].");
  prm.declare_entry("end time", "1000", Double(1e-12),
                    "Last creep time [s]; creep times are spaced evenly in log t from t_0.");
  prm.declare_entry("steps per decade", "4", Integer(1, 100),
                    "Creep times per decade of log t [-]. Accuracy knob.");
  prm.leave_subsection();
}

void CreepSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Creep");
  model = prm.get("model");
  exponent = prm.get_double("slow crack exponent");
  reference_time = prm.get_double("reference time");
  end_time = prm.get_double("end time");
  steps_per_decade = static_cast<unsigned int>(prm.get_integer("steps per decade"));
  prm.leave_subsection();
}

void OedometerSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Oedometer");
  prm.declare_entry("stress increment", "1e6", Double(1.0),
                    "Vertical stress increment of each loading stage [Pa].");
  prm.declare_entry("maximum stress", "30e6", Double(1.0), "Last loading stage [Pa].");
  prm.declare_entry("unloading stress", "-1", Double(-1.0),
                    "After the maximum, unload in the same increments down to this stress [Pa]; "
                    "negative = no unloading.");
  prm.declare_entry("stress tolerance", "0.01", Double(1e-6, 0.5),
                    "A stage is reached when the top and bottom platen stresses are both within "
                    "this fraction of the target [-]. Accuracy knob.");
  prm.declare_entry("max platen speed", "0.1", Double(1e-9, 100.0),
                    "Speed cap of the servo-controlled top platen [m/s].");
  prm.declare_entry("max platen acceleration", "100", Double(1e-6),
                    "Largest change of the platen speed per second [m/s^2].");
  prm.declare_entry("servo relaxation", "0.5", Double(1e-3, 1.0),
                    "Fraction of the stress error the servo removes per step for the current "
                    "contact stiffness [-].");
  prm.declare_entry("hold steps", "200", Integer(1),
                    "Consecutive steps within tolerance that complete a stage [-].");
  prm.declare_entry("max steps per stage", "2000000", Integer(1),
                    "A stage that does not reach equilibrium within this many steps stops the run "
                    "with an error [-].");
  prm.declare_entry("stress overshoot limit", "3", Double(0.0),
                    "A top or bottom platen stress above this many times the stage's target (or the "
                    "stress increment, if larger) for 'hold steps' consecutive steps stops the run "
                    "with an error: the stage is not quasi-static (a platen too fast to stop, or a "
                    "breakage cascade swelling the specimen faster than the platen may retreat) "
                    "[-]; 0 = no limit, otherwise above 1 + stress tolerance.");
  prm.leave_subsection();
}

void OedometerSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Oedometer");
  stress_increment = prm.get_double("stress increment");
  maximum_stress = prm.get_double("maximum stress");
  unloading_stress = prm.get_double("unloading stress");
  stress_tolerance = prm.get_double("stress tolerance");
  max_speed = prm.get_double("max platen speed");
  max_acceleration = prm.get_double("max platen acceleration");
  servo_relaxation = prm.get_double("servo relaxation");
  hold_steps = static_cast<unsigned int>(prm.get_integer("hold steps"));
  max_steps_per_stage = static_cast<unsigned int>(prm.get_integer("max steps per stage"));
  overshoot_limit = prm.get_double("stress overshoot limit");
  prm.leave_subsection();
}

void TriaxialSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Triaxial");
  prm.declare_entry("cell pressure", "1e6", Double(1.0),
                    "Confining pressure sigma3 on the membrane and on the top cap [Pa].");
  prm.declare_entry("pressure ramp steps", "20000", Integer(0),
                    "Steps over which the cell pressure rises from 0 to sigma3 [-].");
  prm.declare_entry("tolerance", "0.02", Double(1e-6, 0.5),
                    "Consolidation ends when the mean platen stress (sigma_top + sigma_bottom)/2 and the "
                    "radial stress measured on the membrane are within this fraction of sigma3 [-].");
  prm.declare_entry("hold steps", "500", Integer(1),
                    "Consecutive steps within tolerance that end consolidation [-].");
  prm.declare_entry("max consolidation steps", "3000000", Integer(1),
                    "Consolidation that takes longer stops the run with an error [-].");
  prm.declare_entry("shear sigma3 tolerance", "0.25", Double(0.0),
                    "During shear, a radial stress on the lateral boundary that stays further than this "
                    "fraction from sigma3 (at 100 checks in a row, 100 steps apart) stops the run with "
                    "an error: the boundary no longer holds the cell pressure, as a servo cylinder "
                    "capped by Container/servo cylinder max speed below the dilation rate. 0 = no check [-].");
  prm.declare_entry("shear mode", "platen speed", Selection("platen speed|strain increments"),
                    "How the top platen shears the specimen: 'platen speed' moves it at the shear speed "
                    "(ramped); 'strain increments' moves it by one strain increment at a time and lets "
                    "the sample come to rest (and, with breakage, break until nothing breaks) before "
                    "the next, as the reference study's crushable tests did [-].");
  prm.declare_entry("shear speed", "0.05", Double(1e-9, 100.0),
                    "Speed of the top platen during shear; with strain increments its largest speed "
                    "within an increment (accelerating at Oedometer/max platen acceleration) [m/s].");
  prm.declare_entry("max shear inertial number", "0", Double(0.0, 1.0),
                    "Accuracy knob of shear mode 'platen speed': caps the shear's inertial number "
                    "I = (v/H) d sqrt(rho/sigma3) -- v the platen speed, H the consolidated height, d "
                    "the grains' mean diameter, rho the density the dynamics sees (density scaling "
                    "included) -- by lowering the shear speed to v = I H sqrt(sigma3/rho)/d where that "
                    "is slower; fixed at the end of consolidation and logged. q within 5 % needed I of "
                    "about 1e-4 (docs/accuracy_cost.md). Strain increments rest after each move and "
                    "ignore it. 0 = the shear speed as set [-].");
  prm.declare_entry("shear ramp steps", "100000", Integer(0),
                    "Steps over which the shear speed rises from 0 (shear mode 'platen speed') [-].");
  prm.declare_entry("strain increment", "1e-4", Double(1e-8, 0.1),
                    "Axial strain of one increment (shear mode 'strain increments') [-].");
  prm.declare_entry("increment relaxation ratio", "0.01", Double(1e-9, 1.0),
                    "An increment ends when the unbalanced-force ratio (sum of net forces over sum "
                    "of contact forces) has stayed at or below this for 'increment hold steps' with "
                    "the platen at rest (shear mode 'strain increments'). Accuracy knob [-].");
  prm.declare_entry("increment hold steps", "20", Integer(1),
                    "Consecutive steps within the relaxation ratio that end an increment [-].");
  prm.declare_entry("max steps per increment", "1000000", Integer(1),
                    "An increment that takes longer stops the run with an error [-].");
  prm.declare_entry("target axial strain", "0.2", Double(1e-6, 0.9),
                    "Axial strain, from the consolidated height, at which shear ends [-].");
  prm.declare_entry("consolidation only", "false", Bool(),
                    "Stop after consolidation (hydrostatic test) [-].");
  prm.leave_subsection();
}

void TriaxialSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Triaxial");
  cell_pressure = prm.get_double("cell pressure");
  pressure_ramp_steps = static_cast<unsigned int>(prm.get_integer("pressure ramp steps"));
  tolerance = prm.get_double("tolerance");
  hold_steps = static_cast<unsigned int>(prm.get_integer("hold steps"));
  max_consolidation_steps = static_cast<unsigned int>(prm.get_integer("max consolidation steps"));
  shear_sigma3_tolerance = prm.get_double("shear sigma3 tolerance");
  shear_speed = prm.get_double("shear speed");
  max_shear_inertial_number = prm.get_double("max shear inertial number");
  shear_ramp_steps = static_cast<unsigned int>(prm.get_integer("shear ramp steps"));
  target_axial_strain = prm.get_double("target axial strain");
  consolidation_only = prm.get_bool("consolidation only");
  shear_mode = prm.get("shear mode");
  strain_increment = prm.get_double("strain increment");
  increment_relaxation_ratio = prm.get_double("increment relaxation ratio");
  increment_hold_steps = static_cast<unsigned int>(prm.get_integer("increment hold steps"));
  max_steps_per_increment = static_cast<unsigned int>(prm.get_integer("max steps per increment"));
  prm.leave_subsection();
}

void MembraneContactSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Membrane contact");
  prm.declare_entry("normal stiffness", "0", Double(0.0),
                    "Penalty stiffness of grain–membrane contacts [N/m]; 0 = automatic: "
                    "sigma3 (2 r)^2 / (design overlap * r) with r the mean grain radius, i.e. a "
                    "grain carrying the cell pressure on its tributary area overlaps the membrane "
                    "by 'design overlap' of its radius. Accuracy knob.");
  prm.declare_entry("design overlap", "0.01", Double(1e-5, 0.5),
                    "Overlap / mean radius at the cell pressure for the automatic stiffness [-].");
  prm.declare_entry("friction", "0.0", Double(0.0, 10.0),
                    "Coulomb friction between grains and membrane [-].");
  prm.declare_entry("viscous ratio", "0.0", Double(0.0, 1.0),
                    "Critical damping ratio of grain–membrane contacts [-].");
  prm.leave_subsection();
}

void MembraneContactSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Membrane contact");
  normal_stiffness = prm.get_double("normal stiffness");
  design_overlap = prm.get_double("design overlap");
  friction = prm.get_double("friction");
  viscous_ratio = prm.get_double("viscous ratio");
  prm.leave_subsection();
}

void BondedBallMembraneSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Bonded-ball membrane");
  prm.declare_entry("ball diameter ratio", "0.6666666667", Double(0.05, 2.0),
                    "Diameter of the membrane balls as a fraction of the smallest grain diameter "
                    "d_min [-] (2/3 in the reference study). Only with Container/lateral boundary = "
                    "bonded-ball membrane.");
  prm.declare_entry("extension", "0.2", Double(0.0, 2.0),
                    "Length of membrane beyond the specimen, as a fraction of its height [-]: half "
                    "below the bottom platen, half above the top one; those rows are clamped to "
                    "their platen (the o-rings).");
  prm.declare_entry("density", "1000", Double(1e-3), "Density of the membrane balls [kg/m^3].");
  prm.declare_entry("normal stiffness", "0", Double(0.0),
                    "Normal stiffness of a membrane ball for the linear law [N/m], in series with "
                    "the grain's; 0 = automatic, 75 sigma3 d_b (the reference study's 0.6 MN/m for "
                    "balls of 0.667 mm at sigma3 = 12 MPa, scaled with the load a ball carries).");
  prm.declare_entry("shear stiffness", "0", Double(0.0),
                    "Shear stiffness of a membrane ball for the linear law [N/m]; 0 = the normal stiffness.");
  prm.declare_entry("shear modulus", "28e9", Double(1.0),
                    "Shear modulus of the membrane balls for the Hertz–Mindlin law [Pa] (the "
                    "contact takes the mean of the ball's and the grain's).");
  prm.declare_entry("friction", "0.0", Double(0.0, 10.0),
                    "Coulomb friction between grains and membrane balls [-] (0 in the reference study).");
  prm.declare_entry("bond stiffness", "0", Double(0.0),
                    "Normal and shear stiffness of the contact bonds between membrane balls [N/m]; "
                    "0 = automatic, sigma3 R_0 (the reference study's 0.3 MN/m at 12 MPa for "
                    "R_0 = 25 mm): the share of the cell pressure the membrane's hoop compression "
                    "carries is then about 1.15 eps_r for any specimen size.");
  prm.declare_entry("bond shear stiffness ratio", "0.3", Double(0.0, 1.0),
                    "Shear stiffness of the membrane's contact bonds as a fraction of their normal "
                    "stiffness [-] (1 in the reference study). The shear springs hold a ball out of "
                    "the surface voids it is pressed into; in shear they also carry hoop load the "
                    "hoop relief does not take out.");
  prm.declare_entry("bond strength", "1e9", Double(1e-9),
                    "Normal and shear strength of the membrane's contact bonds [N] (1e9: they never break).");
  prm.declare_entry("hoop relief stretch", "0.01", Double(1e-6, 1.0),
                    "Hoop-tension relief: a row whose mean bond stretch exceeds this fraction of "
                    "its ball radius has its balls enlarged [-].");
  prm.declare_entry("hoop relief expansion", "0.005", Double(0.0, 0.1),
                    "Growth of a relieved row's ball radii [-] (0: no relief).");
  prm.declare_entry("hoop relief interval", "100", Integer(0),
                    "Steps between hoop-tension relief checks [-] (0: no relief).");
  prm.declare_entry("end loops", "slide radially", Selection("fixed|slide radially"),
                    "The rows beyond the platen faces move with their platen. fixed: in every "
                    "direction (the reference study's o-rings); slide radially: axially only, free "
                    "to follow the specimen's ends outwards, so that the rows next to them are not "
                    "held at the initial radius.");
  prm.declare_entry("axial motion", "affine", Selection("free|affine"),
                    "How the free rows move along the axis. free: under their forces, bonds and "
                    "the pressure's axial part (the reference study); affine: with the platens, "
                    "each ball at v_b + (v_t - v_b)(z - z_b)/H, so the membrane shortens evenly "
                    "with the specimen; radially and around the balls stay free.");
  prm.declare_entry("wrinkling", "true", Bool(),
                    "The bonds are softer in compression than in tension, by 'wrinkling stiffness "
                    "ratio', so the rings do not hold the cell pressure in hoop compression (a "
                    "rubber membrane wrinkles instead); false = the reference study's membrane, "
                    "equally stiff both ways.");
  prm.declare_entry("wrinkling stiffness ratio", "0.1", Double(1e-6, 1.0),
                    "With wrinkling: the bonds' normal stiffness in compression as a fraction of "
                    "the bond stiffness [-]. Elastic, without memory: a shortened bond unloads "
                    "along the same line. Small enough that a ring carries little hoop compression, "
                    "large enough that the membrane's axial shortening spreads over its rows "
                    "instead of folding a few of them.");
  prm.leave_subsection();
}

void BondedBallMembraneSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Bonded-ball membrane");
  ball_diameter_ratio = prm.get_double("ball diameter ratio");
  extension = prm.get_double("extension");
  density = prm.get_double("density");
  normal_stiffness = prm.get_double("normal stiffness");
  shear_stiffness = prm.get_double("shear stiffness");
  shear_modulus = prm.get_double("shear modulus");
  friction = prm.get_double("friction");
  bond_stiffness = prm.get_double("bond stiffness");
  bond_shear_stiffness_ratio = prm.get_double("bond shear stiffness ratio");
  bond_strength = prm.get_double("bond strength");
  hoop_relief_stretch = prm.get_double("hoop relief stretch");
  hoop_relief_expansion = prm.get_double("hoop relief expansion");
  hoop_relief_interval = static_cast<unsigned int>(prm.get_integer("hoop relief interval"));
  wrinkling = prm.get_bool("wrinkling");
  wrinkling_stiffness_ratio = prm.get_double("wrinkling stiffness ratio");
  end_loops = prm.get("end loops");
  axial_motion = prm.get("axial motion");
  prm.leave_subsection();
}

void PlatenCompressionSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Platen compression");
  prm.declare_entry("platen speed", "0.05", Double(1e-9, 100.0),
                    "Final speed of the top platen moving down [m/s].");
  prm.declare_entry("ramp steps", "1000", Integer(0),
                    "Steps over which the platen speed rises linearly from 0 [-].");
  prm.declare_entry("target axial strain", "0.05", Double(1e-6, 0.9),
                    "Axial strain (H_0 - H)/H_0 at which the program ends [-].");
  prm.declare_entry("settle steps", "0", Integer(0),
                    "Steps of settling (gravity, platens at rest) before compression [-].");
  prm.leave_subsection();
}

void PlatenCompressionSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Platen compression");
  platen_speed = prm.get_double("platen speed");
  ramp_steps = static_cast<unsigned int>(prm.get_integer("ramp steps"));
  target_axial_strain = prm.get_double("target axial strain");
  settle_steps = static_cast<unsigned int>(prm.get_integer("settle steps"));
  prm.leave_subsection();
}

void OutputSection::declare(ParameterHandler& prm) {
  prm.enter_subsection("Output");
  prm.declare_entry("history interval", "100", Integer(1),
                    "Steps between rows of history.csv [-].");
  prm.declare_entry("particle interval", "0", Integer(0),
                    "Steps between particle VTU files [-]; 0 = first and last state only.");
  prm.declare_entry("progress interval", "2", Double(0.0),
                    "Wall-clock seconds between progress lines [s]; 0 = none.");
  prm.declare_entry("history flush interval", "10", Double(0.0),
                    "Wall-clock seconds between atomic rewrites of history.csv [s].");
  prm.declare_entry("voxel cell fraction", "0.0833333333333", Double(0.0, 1.0),
                    "Voxel cell of the voxel voids ratio e_voxel as a fraction of the smallest "
                    "diameter [-] (the reference study used 1/12); 0 = no voxel count.");
  prm.declare_entry("export packing", "true", Bool(),
                    "Write the packing (x_m,y_m,z_m,r_m) at the start and at the end: "
                    "packing_initial.csv, packing_final.csv (loadable with generation = file).");
  prm.declare_entry("plots", "true", Bool(),
                    "Write PNG plots of the standard curves at the end (Debian's python3 with "
                    "matplotlib; skipped with a note if it is missing).");
  prm.declare_entry("energy accounting", "false", Bool(),
                    "Track kinetic, strain, dissipated energy and boundary work (adds a serial "
                    "pass over contacts per step) and write them to history.csv.");
  prm.declare_entry("checkpoint interval", "0", Integer(0),
                    "Steps between checkpoints (checkpoint.bin in the run directory, the whole "
                    "state; `demfe resume RUN_DIR` continues from it) [-]; 0 = by wall time only.");
  prm.declare_entry("checkpoint minutes", "10", Double(0.0),
                    "Wall-clock minutes between checkpoints [min]; 0 = by steps only (both 0: "
                    "no checkpoints).");
  prm.leave_subsection();
}

void OutputSection::parse(ParameterHandler& prm) {
  prm.enter_subsection("Output");
  history_interval = static_cast<unsigned int>(prm.get_integer("history interval"));
  particle_interval = static_cast<unsigned int>(prm.get_integer("particle interval"));
  progress_interval = prm.get_double("progress interval");
  history_flush_interval = prm.get_double("history flush interval");
  energy_accounting = prm.get_bool("energy accounting");
  voxel_cell_fraction = prm.get_double("voxel cell fraction");
  export_packing = prm.get_bool("export packing");
  plots = prm.get_bool("plots");
  checkpoint_interval = static_cast<unsigned int>(prm.get_integer("checkpoint interval"));
  checkpoint_minutes = prm.get_double("checkpoint minutes");
  prm.leave_subsection();
}

void SceneParameters::declare(ParameterHandler& prm) {
  SceneSection::declare(prm);
  SpecimenSection::declare(prm);
  ContainerSection::declare(prm);
  GrainSection::declare(prm);
  ContactSection::declare(prm);
  NumericsSection::declare(prm);
  BondsSection::declare(prm);
  BreakageSection::declare(prm);
  CreepSection::declare(prm);
  PlatenCompressionSection::declare(prm);
  OedometerSection::declare(prm);
  TriaxialSection::declare(prm);
  MembraneContactSection::declare(prm);
  BondedBallMembraneSection::declare(prm);
  membrane_fe::MembraneParameters::declare(prm);
  OutputSection::declare(prm);
}

void SceneParameters::parse(ParameterHandler& prm) {
  scene.parse(prm);
  specimen.parse(prm);
  container.parse(prm);
  grains.parse(prm);
  contact.parse(prm);
  numerics.parse(prm);
  bonds.parse(prm);
  breakage.parse(prm);
  creep.parse(prm);
  platen_compression.parse(prm);
  oedometer.parse(prm);
  triaxial.parse(prm);
  membrane_contact.parse(prm);
  bonded_ball_membrane.parse(prm);
  fe_membrane = membrane_fe::MembraneParameters::parse(prm);
  output.parse(prm);
}

}  // namespace demfe::coupling
