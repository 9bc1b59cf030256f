// Parameters of a scene, as read from a deal.II ParameterHandler file (DESIGN §7).
//
// Each model declares its own subsection (declare) and reads it back (parse), in the manner of
// deal.II's step-44. Every entry has a default, a Patterns:: validator and a documentation
// string with its unit. Optional models accept `none`; a scene switches an effect on by naming it.
#pragma once

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

#include "membrane_fe/parameters.h"

namespace demfe::coupling {

using dealii::ParameterHandler;

struct SceneSection {
  std::string name;       // run name; empty = the scene file's stem
  std::string procedure;  // load program
  unsigned int seed = 1;
  unsigned int threads = 0;
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct SpecimenSection {
  std::string generation;  // lattice | radius expansion | file
  std::string grading;     // monodisperse | continuous | file
  double voids_ratio = 0.0;        // target e_0 [-]
  double d_min = 0.0;              // [m]
  double uniformity = 0.0;         // C_u [-]
  std::string sizes_file;
  double initial_fraction = 0.0;
  unsigned int increments = 0;
  unsigned int cycles_per_increment = 0;
  double generation_friction = 0.0;
  double relaxation_ratio = 0.0;
  unsigned int max_relaxation_steps = 0;
  double residual_stress_limit = 0.0;  // [Pa]
  double particle_diameter = 0.0;  // [m]
  double diameter_spread = 0.0;    // [-]
  unsigned int particle_count = 0;
  double lattice_gap = 0.0;        // [-]
  double jitter = 0.0;             // [-]
  std::string packing_file;
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct ContainerSection {
  double diameter = 0.0;  // [m]
  double height = 0.0;    // [m] initial platen separation; 0 = fitted to the specimen
  double wall_friction = 0.0;
  double wall_normal_stiffness = 0.0;  // [N/m]
  double wall_shear_stiffness = 0.0;   // [N/m]
  std::string lateral_boundary;        // none | rigid cylinder | servo cylinder | bonded-ball membrane | fe membrane
  double servo_integral_steps = 0.0;   // integral time of the servo cylinder's PI servo [steps]
  double servo_cylinder_max_speed = 0.1;  // speed cap of the servo cylinder's radius [m/s]
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct GrainSection {
  double density = 0.0;   // [kg/m^3]
  double friction = 0.0;  // [-]
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct ContactSection {
  std::string model;  // linear | hertz_mindlin
  double normal_stiffness = 0.0;  // [N/m] linear
  double shear_stiffness = 0.0;   // [N/m] linear
  double shear_modulus = 0.0;     // [Pa] Hertz–Mindlin
  double poisson_ratio = 0.0;     // [-]  Hertz–Mindlin
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct NumericsSection {
  double local_damping = 0.0;
  double viscous_damping = 0.0;
  double time_step_safety = 0.0;
  unsigned int time_step_update_interval = 0;
  double fixed_time_step = 0.0;
  double density_scaling_step = 0.0;  // [s]
  double skin_fraction = 0.0;
  double moving_skin_steps = 0.0;
  unsigned int spatial_sort_interval = 0;  // [rebuilds]; 0 = never
  double gravity = 0.0;  // [m/s^2], acting along -z
  unsigned int guard_interval = 10;  // [steps]
  double guard_step_travel = 0.1;    // |v| dt / r [-]
  double guard_overlap = 0.5;        // U / min(r) [-]
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

// Cementation bonds (DESIGN §3 "Bonds"): parallel bonds (stiffness per area, strengths in Pa)
// or contact bonds (stiffness in N/m, strengths in N).
struct BondsSection {
  std::string model;              // none | parallel | contact
  std::string installation;       // contacts | proximity
  double gap = 0.0;               // proximity: surface gap [m] (used when target is 0)
  double bonds_per_particle = 0.0;  // proximity: target mean bonds per particle [-], 0 = use gap
  double diameter = 0.0;          // parallel: fixed bond diameter [m], 0 = radius multiplier
  double radius_multiplier = 0.0; // parallel: R = multiplier * min(R_a, R_b) [-]
  double normal_stiffness = 0.0;  // [Pa/m] parallel, [N/m] contact
  double shear_stiffness = 0.0;   // [Pa/m] parallel, [N/m] contact
  double normal_strength = 0.0;   // mean [Pa] parallel, [N] contact
  double shear_strength = 0.0;    // mean [Pa] parallel, [N] contact
  std::string distribution;       // single | uniform range | uniform cv | normal | weibull
  double weibull_modulus = 0.0;   // [-]
  double half_range = 0.0;        // units of the strength
  double coefficient_of_variation = 0.0;  // [-]
  std::string check_mode;         // real time | breakage rounds
  std::string breakage_mode;      // delete | durable | protect
  unsigned int histogram_bins = 0;
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

// Grain crushing (DESIGN §3 "Particle breakage").
struct BreakageSection {
  std::string model;                  // none | octahedral shear stress
  std::string distribution;           // weibull | single | uniform range | uniform cv
  double weibull_modulus = 0.0;       // m [-]
  double characteristic_strength = 0.0;  // q_0, 37 % strength at d_0 [Pa]
  double reference_diameter = 0.0;    // d_0 [m]
  std::string size_hardening;         // 3/m | 2/m | 1/2
  double half_range = 0.0;            // [Pa]
  double coefficient_of_variation = 0.0;  // [-]
  double comminution_limit = 0.0;     // [m]
  unsigned int fragments = 0;
  unsigned int release_steps = 0;
  std::string check_mode;             // interval | relaxation
  double check_interval = 0.0;        // [s] of simulated time
  double relaxation_ratio = 0.0;      // [-]
  unsigned int minimum_check_steps = 0;
  std::vector<double> grading_stresses;  // [Pa]
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

// Time-dependent strength (DESIGN §3): strength(t) = strength(t_0) (t_0/t)^(1/n).
struct CreepSection {
  std::string model;            // none | time-dependent strength
  double exponent = 0.0;        // slow-crack exponent n [-]
  double reference_time = 0.0;  // t_0 [s]
  double end_time = 0.0;        // last creep time [s]
  unsigned int steps_per_decade = 0;
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct OedometerSection {
  double stress_increment = 0.0;  // [Pa]
  double maximum_stress = 0.0;    // [Pa]
  double unloading_stress = 0.0;  // [Pa], < 0 = no unloading
  double stress_tolerance = 0.0;  // [-]
  double max_speed = 0.0;         // [m/s]
  double max_acceleration = 0.0;  // [m/s^2]
  double servo_relaxation = 0.0;  // [-]
  unsigned int hold_steps = 0;
  unsigned int max_steps_per_stage = 0;
  double overshoot_limit = 0.0;   // [-], 0 = no limit
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct TriaxialSection {
  double cell_pressure = 0.0;         // [Pa]
  unsigned int pressure_ramp_steps = 0;
  double tolerance = 0.0;             // [-]
  unsigned int hold_steps = 0;
  unsigned int max_consolidation_steps = 0;
  double shear_sigma3_tolerance = 0.0;  // [-]
  double shear_speed = 0.0;           // [m/s]
  double max_shear_inertial_number = 0.0;  // [-]; 0 = no cap
  unsigned int shear_ramp_steps = 0;
  double target_axial_strain = 0.0;   // [-]
  bool consolidation_only = false;
  std::string shear_mode;             // "platen speed" | "strain increments"
  double strain_increment = 0.0;      // [-]
  double increment_relaxation_ratio = 0.0;  // [-]
  unsigned int increment_hold_steps = 0;
  unsigned int max_steps_per_increment = 0;
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct MembraneContactSection {
  double normal_stiffness = 0.0;  // [N/m], 0 = automatic
  double design_overlap = 0.0;    // [-], of the mean radius, for the automatic stiffness
  double friction = 0.0;          // [-]
  double viscous_ratio = 0.0;     // [-]
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

// The bonded-ball membrane of the reference study (coupling/bonded_ball_membrane.h).
struct BondedBallMembraneSection {
  double ball_diameter_ratio = 0.0;  // d_b / d_min [-]
  double extension = 0.0;            // [-] of the specimen height
  double density = 0.0;              // [kg/m^3]
  double normal_stiffness = 0.0;     // [N/m] linear law, per ball
  double shear_stiffness = 0.0;      // [N/m] linear law, per ball
  double shear_modulus = 0.0;        // [Pa] Hertz–Mindlin
  double friction = 0.0;             // [-]
  double bond_stiffness = 0.0;       // [N/m]
  double bond_shear_stiffness_ratio = 0.0;  // [-]
  double bond_strength = 0.0;        // [N]
  double hoop_relief_stretch = 0.0;  // [-]
  double hoop_relief_expansion = 0.0;  // [-]
  unsigned int hoop_relief_interval = 0;  // [steps]
  bool wrinkling = true;
  double wrinkling_stiffness_ratio = 0.0;  // [-]
  std::string end_loops;
  std::string axial_motion;
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct PlatenCompressionSection {
  double platen_speed = 0.0;       // [m/s]
  unsigned int ramp_steps = 0;     // steps over which the speed ramps up linearly
  double target_axial_strain = 0.0;  // [-]
  unsigned int settle_steps = 0;   // steps of settling under gravity before the platen moves
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct OutputSection {
  unsigned int history_interval = 0;    // [steps]
  unsigned int particle_interval = 0;   // [steps], 0 = first and last only
  double progress_interval = 0.0;       // [s] of wall time
  double history_flush_interval = 0.0;  // [s] of wall time
  double voxel_cell_fraction = 0.0;     // voxel cell / d_min [-], 0 = no voxel voids ratio
  bool export_packing = false;
  bool plots = false;
  bool energy_accounting = false;
  unsigned int checkpoint_interval = 0;  // [steps], 0 = by wall time only
  double checkpoint_minutes = 10.0;      // [min] of wall time, 0 = by steps only
  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

struct SceneParameters {
  SceneSection scene;
  SpecimenSection specimen;
  ContainerSection container;
  GrainSection grains;
  ContactSection contact;
  NumericsSection numerics;
  BondsSection bonds;
  BreakageSection breakage;
  CreepSection creep;
  PlatenCompressionSection platen_compression;
  OedometerSection oedometer;
  TriaxialSection triaxial;
  MembraneContactSection membrane_contact;
  BondedBallMembraneSection bonded_ball_membrane;
  membrane_fe::MembraneParameters fe_membrane;
  OutputSection output;

  static void declare(ParameterHandler& prm);
  void parse(ParameterHandler& prm);
};

}  // namespace demfe::coupling
