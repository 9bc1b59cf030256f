#include "coupling/scene.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "coupling/run_output.h"
#include "dem/analysis.h"
#include "dem/guards.h"
#include "dem/io/bond_vtu_writer.h"
#include "dem/io/particle_vtu_writer.h"
#include "dem/measurements.h"
#include "dem/specimen.h"

namespace demfe::coupling {

namespace {

// Materials of the system: 0 grains, 1 walls, 2 membrane balls (bonded-ball membrane only).
constexpr int kMembraneBallMaterial = 2;
// What holds an FE sleeve soft for its pressure, sigma3 d_mean/(E t) > 1 (measured up to about 2,
// docs/robustness.md): named in the run summary's warning and in the fold guard's message.
constexpr const char* kSoftSleeveKnobs =
    "elements of d_mean/4 or less with FE membrane/wrinkling = none, or a stiffer or thicker sleeve "
    "(FE membrane/Young modulus or thickness)";

std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

std::string fmt(double v, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

// The bookkeeping of Scene::run between steps (saved in checkpoints with the model state).
struct RunProgress {
  double total_mass = 0.0;                  // of the initial specimen [kg]
  double last_eps_q = 0.0, last_eps_v = 0.0;  // previous history row (dilatancy)
  std::vector<double> line_sigma, line_e, line_target;  // loading-stage points
  std::vector<double> creep_t, creep_e;                 // creep-stage points
  std::uint64_t bonds_logged = 0;           // failed bonds written to broken_bonds.csv
  std::uint64_t membrane_step_check = 0;    // steps since the membrane step limit was renewed
  std::uint64_t last_check_step = 0;        // breakage checks
  double last_check_time = -std::numeric_limits<double>::infinity();
  double last_break_time = -std::numeric_limits<double>::infinity();
  double current_creep_time = std::numeric_limits<double>::quiet_NaN();
  double wall_before = 0.0;  // wall seconds of the earlier parts of a resumed run [s]

  void save(dem::StateWriter& out) const {
    out.section("run progress");
    for (const double v : {total_mass, last_eps_q, last_eps_v, last_check_time, last_break_time, current_creep_time,
                           wall_before})
      out.put(v);
    for (const auto* v : {&line_sigma, &line_e, &line_target, &creep_t, &creep_e}) out.put(*v);
    for (const auto v : {bonds_logged, membrane_step_check, last_check_step}) out.put(v);
  }
  void load(dem::StateReader& in) {
    in.section("run progress");
    for (double* v : {&total_mass, &last_eps_q, &last_eps_v, &last_check_time, &last_break_time, &current_creep_time,
                      &wall_before})
      in.get(*v);
    for (auto* v : {&line_sigma, &line_e, &line_target, &creep_t, &creep_e}) in.get(*v);
    for (auto* v : {&bonds_logged, &membrane_step_check, &last_check_step}) in.get(*v);
  }
};

std::string row(const std::string& key, const std::string& value) {
  std::ostringstream s;
  // A key as wide as the column still gets a space before its value.
  s << "  " << std::left << std::setw(20) << key << (key.size() < 20 ? "" : " ") << value;
  return s.str();
}

// A file named in the scene: a relative name is relative to the scene file's directory.
std::string scene_file_path(const std::string& scene_directory, const std::string& name) {
  const std::filesystem::path path(name);
  return (path.is_relative() ? std::filesystem::path(scene_directory) / path : path).lexically_normal().string();
}

}  // namespace

const std::vector<std::string>& step_phase_names() {
  static const std::vector<std::string> names = {
      "time_step",        // re-evaluate the critical time step at its interval
      "neighbour_search", // Verlet-list rebuild when a particle moved half the skin
      "contact_forces",   // grain–grain and grain–wall contact laws
      "bond_forces",      // parallel / contact bonds
      "membrane_contact", // sphere–membrane contacts (FE membrane)
      "membrane_forces",  // membrane internal forces and pressure
      "integration",      // gravity, damping, leapfrog update of the grains
      "membrane_integration",
      "boundary_motion",  // load program: platens, servo walls
      "breakage",         // breakage checks and splitting
      "guards",           // stability guards (every Numerics/guard interval steps)
      "output",           // measurements, history, VTU, progress
  };
  return names;
}

Scene::Scene(const SceneParameters& parameters, const std::string& scene_directory)
    : prm_(parameters) {
  const bool crushing = prm_.breakage.model != "none";
  const bool creep = prm_.creep.model != "none";
  if (creep != (prm_.scene.procedure == "creep"))
    throw SceneError("Creep/model = '" + prm_.creep.model + "' with Scene/procedure = '" + prm_.scene.procedure +
                     "': the creep procedure needs a creep model, and a creep model needs the creep procedure");
  if (creep && !crushing)
    throw SceneError("Creep/model = '" + prm_.creep.model + "' degrades grain strengths: it needs "
                     "Breakage/model = 'octahedral shear stress', not 'none'");
  const std::string& lateral = prm_.container.lateral_boundary;
  const bool bonded_balls = lateral == "bonded-ball membrane";
  const bool confined_at_sigma3 = lateral == "fe membrane" || lateral == "servo cylinder" || bonded_balls;
  if (confined_at_sigma3 != (prm_.scene.procedure == "triaxial"))
    throw SceneError("Container/lateral boundary = '" + lateral + "' with Scene/procedure = '" +
                     prm_.scene.procedure + "': the triaxial procedure runs with the FE membrane, the "
                     "bonded-ball membrane or the servo cylinder, and these only in the triaxial procedure");
  if (confined_at_sigma3 && prm_.specimen.generation == "lattice")
    throw SceneError("Specimen/generation = 'lattice' with Container/lateral boundary = '" + lateral +
                     "': use 'radius expansion' (made in the rigid cylinder, which then confines at "
                     "the cell pressure) or 'file'");

  if (prm_.scene.threads > 0) {
#ifdef _OPENMP
    omp_set_num_threads(static_cast<int>(prm_.scene.threads));
#endif
  }

  dem::Material grain;
  grain.name = "grain";
  grain.density = prm_.grains.density;
  grain.friction = prm_.grains.friction;
  grain.normal_stiffness = prm_.contact.normal_stiffness;
  grain.shear_stiffness = prm_.contact.shear_stiffness;
  grain.shear_modulus = prm_.contact.shear_modulus;
  grain.poisson_ratio = prm_.contact.poisson_ratio;
  dem::Material wall = grain;
  wall.name = "wall";
  wall.friction = prm_.container.wall_friction;
  wall.normal_stiffness = prm_.container.wall_normal_stiffness;
  wall.shear_stiffness = prm_.container.wall_shear_stiffness;

  dem::KernelSettings ks;
  ks.gravity = dem::Vec3(0.0, 0.0, -prm_.numerics.gravity);
  ks.local_damping = prm_.numerics.local_damping;
  ks.viscous_damping = prm_.numerics.viscous_damping;
  ks.skin_fraction = prm_.numerics.skin_fraction;
  ks.moving_skin_steps = prm_.numerics.moving_skin_steps;
  ks.spatial_sort_interval = static_cast<int>(prm_.numerics.spatial_sort_interval);
  ks.time_step_safety = prm_.numerics.time_step_safety;
  ks.time_step_update_interval = static_cast<int>(prm_.numerics.time_step_update_interval);
  ks.fixed_time_step = prm_.numerics.fixed_time_step;
  ks.density_scaling_step = prm_.numerics.density_scaling_step;
  if (ks.fixed_time_step > 0.0 && ks.density_scaling_step > 0.0)
    throw SceneError("Numerics/fixed time step = " + fmt(ks.fixed_time_step) +
                     " and Numerics/density scaling step = " + fmt(ks.density_scaling_step) +
                     " exclude each other: set one of them to 0");
  ks.track_energy = prm_.output.energy_accounting;

  std::vector<dem::Material> materials = {grain, wall};
  if (bonded_balls) {
    const auto& bb = prm_.bonded_ball_membrane;
    dem::Material ball = grain;
    ball.name = "membrane ball";
    ball.density = bb.density;
    ball.friction = bb.friction;
    ball.normal_stiffness = bb.normal_stiffness;
    ball.shear_stiffness = bb.shear_stiffness;
    ball.shear_modulus = bb.shear_modulus;
    materials.push_back(ball);
  }
  system_ = std::make_unique<dem::System>(materials, dem::make_contact_law(prm_.contact.model), ks);
  if (prm_.specimen.generation == "radius expansion") {
    // The container comes first (the grains expand inside it); the expansion itself runs at
    // the start of run(), so that `demfe check` stays quick.
    if (prm_.container.height <= 0.0)
      throw SceneError("Container/height = " + fmt(prm_.container.height) +
                       ": radius expansion needs the container height (> 0 m)");
    build_container();
    plan_radius_expansion(scene_directory);
  } else {
    build_specimen(scene_directory);
    build_container();
  }
  system_->update_time_step();
  // The top platen's servo (oedometer stages, triaxial consolidation): settings of subsection
  // Oedometer, tolerance of the procedure.
  auto platen_servo = [this](double tolerance) {
    dem::ServoController servo;
    servo.max_speed = prm_.oedometer.max_speed;
    servo.max_acceleration = prm_.oedometer.max_acceleration;
    servo.relaxation = prm_.oedometer.servo_relaxation;
    servo.tolerance = tolerance;
    return servo;
  };
  if (prm_.scene.procedure == "triaxial") {
    const auto& t = prm_.triaxial;
    // Cumulative particle rotations go into the VTU output: they show shear bands.
    system_->particles().enable_cumulative_rotation();
    if (prm_.container.lateral_boundary == "fe membrane") {
      double r_mean = 0.0;
      if (!planned_diameters_.empty()) {
        for (const double d : planned_diameters_) r_mean += 0.5 * d;
        r_mean /= static_cast<double>(planned_diameters_.size());
      } else {
        for (const double r : system_->particles().radius) r_mean += r;
        r_mean /= static_cast<double>(system_->particles().size());
      }
      // Penalty stiffness: a grain carrying sigma3 over its tributary area (2r)^2 overlaps the
      // membrane by design_overlap * r:  k = sigma3 (2r)^2 / (design_overlap r).
      membrane_contact_stiffness_ = prm_.membrane_contact.normal_stiffness > 0.0
                                        ? prm_.membrane_contact.normal_stiffness
                                        : t.cell_pressure * 4.0 * r_mean * r_mean /
                                              (prm_.membrane_contact.design_overlap * r_mean);
      // Membrane penetration number N = sigma3 d / (E t) (Baldi & Nova 1984): the membrane sinks
      // into the surface voids by about (d/8) N^(1/3) per unit area; beyond N ~ 1 it wraps the
      // grains past their equators, which a sleeve of triangles cannot follow without folding.
      membrane_grain_diameter_ = 2.0 * r_mean;
      membrane_penetration_number_ =
          t.cell_pressure * membrane_grain_diameter_ / (prm_.fe_membrane.young_modulus * prm_.fe_membrane.thickness);
      SphereMembraneSettings cs;
      cs.normal_stiffness = membrane_contact_stiffness_;
      cs.friction = prm_.membrane_contact.friction;
      cs.viscous_ratio = prm_.membrane_contact.viscous_ratio;
      cs.skin_fraction = prm_.numerics.skin_fraction;
      cs.record_contacts = crushing;  // the membrane's forces enter the grain stresses
      membrane_fe::MembraneParameters membrane = prm_.fe_membrane;
      if (!membrane.mesh_file.empty()) membrane.mesh_file = scene_file_path(scene_directory, membrane.mesh_file);
      try {
        membrane_ = std::make_unique<FeMembraneBoundary>(membrane, cs, 0.5 * prm_.container.diameter, 0.0,
                                                         initial_height_);
      } catch (const std::invalid_argument& e) {
        throw SceneError(std::string("FE membrane: ") + e.what());
      }
      lateral_ = membrane_.get();
    } else if (prm_.container.lateral_boundary == "bonded-ball membrane") {
      // Balls of 2/3 d_min (the reference study) of the grains to be made, or of those given.
      double d_min = std::numeric_limits<double>::infinity();
      for (const double d : planned_diameters_) d_min = std::min(d_min, d);
      if (planned_diameters_.empty()) d_min = 2.0 * system_->particles().min_radius();
      const auto& bb = prm_.bonded_ball_membrane;
      BondedBallMembraneSettings bs;
      bs.ball_diameter = bb.ball_diameter_ratio * d_min;
      // Automatic stiffness k = 75 sigma3 d_b: the reference study's 0.6 MN/m for balls of
      // 0.667 mm at 12 MPa, scaled so that the hoop tension at the relief threshold,
      // k (0.01 r_b), keeps the same share of a ball's pressure load sigma3 d_b^2.
      membrane_ball_stiffness_ = bb.normal_stiffness > 0.0 ? bb.normal_stiffness : 75.0 * t.cell_pressure * bs.ball_diameter;
      system_->set_stiffness(kMembraneBallMaterial, membrane_ball_stiffness_,
                             bb.shear_stiffness > 0.0 ? bb.shear_stiffness : membrane_ball_stiffness_);
      bs.extension = bb.extension;
      bs.material = kMembraneBallMaterial;
      // Automatic bond stiffness k_b = sigma3 R_0: a ring of n bonds shortened by the radial
      // strain eps_r carries, per ball, 2 pi k_b eps_r / n of the pressure load sigma3 L_in t / n,
      // a share k_b eps_r / (sigma3 R_0 sqrt(3)/2) = 1.15 eps_r whatever the specimen's size. It is
      // the reference study's 0.3 MN/m (two balls of 0.6 MN/m in series) at 12 MPa and R_0 = 25 mm.
      bs.bond_stiffness = bb.bond_stiffness > 0.0 ? bb.bond_stiffness
                                                  : t.cell_pressure * 0.5 * prm_.container.diameter;
      membrane_bond_stiffness_ = bs.bond_stiffness;
      bs.bond_shear_stiffness_ratio = bb.bond_shear_stiffness_ratio;
      bs.bond_strength = bb.bond_strength;
      bs.hoop_relief_stretch = bb.hoop_relief_stretch;
      bs.hoop_relief_expansion = bb.hoop_relief_expansion;
      bs.hoop_relief_interval = bb.hoop_relief_interval;
      bs.compression_stiffness_ratio = bb.wrinkling ? bb.wrinkling_stiffness_ratio : 1.0;
      bs.end_loops_slide_radially = bb.end_loops == "slide radially";
      bs.affine_axial_motion = bb.axial_motion == "affine";
      try {
        bonded_membrane_ = std::make_unique<BondedBallMembrane>(*system_, bottom_wall_, top_wall_,
                                                                0.5 * prm_.container.diameter, 0.0, 0.0, bs);
      } catch (const std::invalid_argument& e) {
        throw SceneError(std::string("Bonded-ball membrane: ") + e.what());
      }
      lateral_ = bonded_membrane_.get();
    } else {
      // The cylinder the specimen was made in stays, its radius servo-controlled to sigma3 with
      // the platen servo's gain and acceleration cap (subsection Oedometer) and its own speed
      // cap: it must follow the dilation of the shear, which the platen servo never sees.
      dem::ServoController servo = platen_servo(t.tolerance);
      servo.max_speed = prm_.container.servo_cylinder_max_speed;
      servo.integral_steps = prm_.container.servo_integral_steps;
      servo_cylinder_ = std::make_unique<ServoCylinderBoundary>(*system_, 0, bottom_wall_, top_wall_, servo);
      lateral_ = servo_cylinder_.get();
    }
    TriaxialSettings ts;
    ts.cell_pressure = t.cell_pressure;
    ts.pressure_ramp_steps = t.pressure_ramp_steps;
    ts.tolerance = t.tolerance;
    ts.hold_steps = t.hold_steps;
    ts.max_consolidation_steps = t.max_consolidation_steps;
    ts.shear_sigma3_tolerance = t.shear_sigma3_tolerance;
    ts.shear_speed = t.shear_speed;
    ts.max_shear_inertial_number = t.max_shear_inertial_number;
    ts.shear_ramp_steps = t.shear_ramp_steps;
    ts.target_strain = t.target_axial_strain;
    ts.consolidation_only = t.consolidation_only;
    ts.shear_mode = shear_mode_from_string(t.shear_mode);
    ts.strain_increment = t.strain_increment;
    ts.increment_relaxation_ratio = t.increment_relaxation_ratio;
    ts.increment_hold_steps = t.increment_hold_steps;
    ts.max_steps_per_increment = t.max_steps_per_increment;
    auto program = std::make_unique<TriaxialProgram>(top_wall_, bottom_wall_, area_, initial_height_, ts,
                                                     platen_servo(t.tolerance), *lateral_);
    triaxial_ = program.get();
    program_ = std::move(program);
  } else if (prm_.scene.procedure == "oedometer" || prm_.scene.procedure == "creep") {
    if (!has_cylinder_)
      throw SceneError("Scene/procedure = '" + prm_.scene.procedure + "' needs Container/lateral boundary = 'rigid cylinder', "
                       "not '" + prm_.container.lateral_boundary + "'");
    const auto& o = prm_.oedometer;
    if (o.stress_increment > o.maximum_stress)
      throw SceneError("Oedometer/stress increment = " + fmt(o.stress_increment) +
                       " Pa exceeds Oedometer/maximum stress = " + fmt(o.maximum_stress) + " Pa");
    if (o.unloading_stress >= o.maximum_stress)
      throw SceneError("Oedometer/unloading stress = " + fmt(o.unloading_stress) +
                       " Pa must be below Oedometer/maximum stress = " + fmt(o.maximum_stress) + " Pa");
    OedometerSettings os;
    os.stress_increment = o.stress_increment;
    os.maximum_stress = o.maximum_stress;
    os.unloading_stress = o.unloading_stress;
    os.tolerance = o.stress_tolerance;
    os.hold_steps = o.hold_steps;
    os.max_steps_per_stage = o.max_steps_per_stage;
    if (o.overshoot_limit > 0.0 && o.overshoot_limit <= 1.0 + o.stress_tolerance)
      throw SceneError("Oedometer/stress overshoot limit = " + fmt(o.overshoot_limit) +
                       " would stop a stage on its target: use 0 (no limit) or a value above 1 + "
                       "Oedometer/stress tolerance = " + fmt(1.0 + o.stress_tolerance));
    os.overshoot_limit = o.overshoot_limit;
    if (creep) {
      const auto& c = prm_.creep;
      if (o.unloading_stress >= 0.0)
        throw SceneError("Oedometer/unloading stress = " + fmt(o.unloading_stress) +
                         " Pa with Scene/procedure = 'creep': creep holds the maximum stress; use -1");
      if (!(c.end_time > c.reference_time))
        throw SceneError("Creep/end time = " + fmt(c.end_time) + " s must exceed Creep/reference time = " +
                         fmt(c.reference_time) + " s");
      // Creep times evenly spaced in log t: t_k = t_0 10^(k / steps per decade), up to the end time.
      const double decades = std::log10(c.end_time / c.reference_time);
      const int count = static_cast<int>(std::ceil(decades * c.steps_per_decade - 1e-9));
      for (int k = 1; k <= count; ++k)
        creep_times_.push_back(std::min(c.end_time, c.reference_time * std::pow(10.0, static_cast<double>(k) / c.steps_per_decade)));
      os.creep_times = creep_times_;
    }
    auto program = std::make_unique<OedometerProgram>(top_wall_, bottom_wall_, area_, initial_height_, os,
                                                      platen_servo(o.stress_tolerance));
    oedometer_ = program.get();
    program_ = std::move(program);
  } else {
    program_ = std::make_unique<PlatenCompression>(
        top_wall_, bottom_wall_, prm_.platen_compression.platen_speed,
        prm_.platen_compression.ramp_steps, prm_.platen_compression.settle_steps,
        prm_.platen_compression.target_axial_strain, initial_height_);
  }
  if (crushing) {
    const auto& b = prm_.breakage;
    dem::BreakageSettings bs;
    bs.strength.distribution.kind = dem::strength_distribution_from_string(b.distribution);
    bs.strength.distribution.weibull_modulus = b.weibull_modulus;
    bs.strength.distribution.half_range = b.half_range;
    bs.strength.distribution.coefficient_of_variation = b.coefficient_of_variation;
    bs.strength.q0 = b.characteristic_strength;
    bs.strength.d0 = b.reference_diameter;
    bs.strength.hardening = dem::size_hardening_from_string(b.size_hardening);
    bs.strength.comminution_limit = b.comminution_limit;
    bs.fragments = static_cast<int>(b.fragments);
    bs.release_steps = b.release_steps;
    try {
      breakage_ = std::make_unique<dem::BreakageModel>(bs, prm_.scene.seed + 2);
    } catch (const std::invalid_argument& e) {
      throw SceneError(std::string("Breakage: ") + e.what());
    }
    // Grains of a packing file or lattice exist already; generated ones get theirs in run().
    if (!system_->particles().empty()) breakage_->assign_strengths(*system_);
  }
  if (prm_.bonds.model != "none") {
    const auto& b = prm_.bonds;
    if (b.check_mode == "breakage rounds" && !crushing)
      throw SceneError("Bonds/check mode = 'breakage rounds' needs the breakage rounds of Breakage/model = "
                       "'octahedral shear stress'; with rigid grains use 'real time'");
    if (b.installation == "proximity" && b.bonds_per_particle == 0.0 && b.gap == 0.0)
      throw SceneError("Bonds/installation = 'proximity' needs Bonds/bonds per particle > 0 or Bonds/gap > 0 m "
                       "(both are 0; use 'contacts' to bond the touching grains)");
    auto recipe = std::make_unique<dem::BondRecipe>();
    recipe->kind = b.model == "parallel" ? dem::BondKind::parallel : dem::BondKind::contact;
    recipe->diameter = b.diameter;
    recipe->radius_multiplier = b.radius_multiplier;
    recipe->normal_stiffness = b.normal_stiffness;
    recipe->shear_stiffness = b.shear_stiffness;
    recipe->normal_strength = b.normal_strength;
    recipe->shear_strength = b.shear_strength;
    recipe->distribution.kind = dem::strength_distribution_from_string(b.distribution);
    recipe->distribution.weibull_modulus = b.weibull_modulus;
    recipe->distribution.half_range = b.half_range;
    recipe->distribution.coefficient_of_variation = b.coefficient_of_variation;
    try {
      recipe->validate();
    } catch (const std::invalid_argument& e) {
      throw SceneError(std::string("Bonds: ") + e.what());
    }
    bond_recipe_ = std::move(recipe);
    system_->bonds().real_time_checks = b.check_mode == "real time";
    system_->bonds().breakage_mode = dem::bond_breakage_mode_from_string(b.breakage_mode);
  }
}

void Scene::install_bonds(RunLog& log) {
  // Bonds are made once the specimen is ready (DESIGN §3 "Bonds"): at the contacts, or within a
  // gap that is given or found for a target mean number of bonds per particle.
  auto& sys = *system_;
  const auto& b = prm_.bonds;
  const auto& p = sys.particles();
  double gap = 0.0;
  if (b.installation == "proximity") {
    gap = b.gap;
    if (b.bonds_per_particle > 0.0) {
      // Candidates are searched up to two of the largest diameters apart: far beyond any gap
      // a cemented packing is bonded across.
      try {
        gap = dem::BondSet::gap_for_mean_bonds(p, b.bonds_per_particle, 4.0 * p.max_radius());
      } catch (const std::invalid_argument& e) {
        throw SceneError(std::string("Bonds/bonds per particle: ") + e.what());
      }
    }
  }
  dem::Rng rng(prm_.scene.seed + 3);
  const dem::BondInstallReport rep = sys.bonds().install_within_gap(p, gap, *bond_recipe_, rng);
  sys.update_time_step();
  log.line("Bonds: " + std::to_string(rep.bonds) + " " + b.model + " bonds " +
           (b.installation == "contacts" ? std::string("at the contacts") : "within a gap of " + fmt(rep.gap) + " m") +
           ", mean " + fmt(rep.mean_per_particle) + " per particle" +
           (b.bonds_per_particle > 0.0 ? " (target " + fmt(b.bonds_per_particle) + ")" : std::string()) + ", " +
           fmt(100.0 * rep.unbonded_fraction, 3) + " % of the particles unbonded; time step now " +
           fmt(sys.time_step()) + " s");
}

void Scene::write_bond_strengths(const std::string& dir) const {
  // Histogram of the normal strengths of all bonds installed and of the bonds still intact.
  const auto& bonds = system_->bonds();
  const auto& all = bonds.installed_normal_strengths();
  if (all.empty()) return;
  const auto [lo_it, hi_it] = std::minmax_element(all.begin(), all.end());
  const double lo = *lo_it, hi = *hi_it > *lo_it ? *hi_it : *lo_it * (1.0 + 1e-9) + 1e-300;
  const std::size_t bins = prm_.bonds.histogram_bins;
  std::vector<double> installed(bins, 0.0), intact(bins, 0.0);
  auto bin = [&](double v) {
    const auto k = static_cast<std::size_t>((v - lo) / (hi - lo) * static_cast<double>(bins));
    return std::min(k, bins - 1);
  };
  for (const double v : all) installed[bin(v)] += 1.0;
  for (const auto& bd : bonds.bonds()) intact[bin(bd.properties.normal_strength)] += 1.0;
  HistoryWriter h(dir + "/bond_strengths.csv", {"strength_lo", "strength_hi", "installed", "intact_at_end"});
  for (std::size_t k = 0; k < bins; ++k) {
    const double a = lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(bins);
    const double c = lo + (hi - lo) * static_cast<double>(k + 1) / static_cast<double>(bins);
    h.add_row({a, c, installed[k], intact[k]});
  }
  h.flush();
}

void Scene::plan_radius_expansion(const std::string& scene_directory) {
  const auto& sp = prm_.specimen;
  const double V = area_ * initial_height_;
  try {
    if (sp.grading == "monodisperse") {
      planned_diameters_ = dem::monodisperse_diameters(sp.particle_diameter, V, sp.voids_ratio);
    } else if (sp.grading == "continuous") {
      std::mt19937_64 rng(prm_.scene.seed);
      planned_diameters_ = dem::continuous_grading_diameters(sp.d_min, sp.uniformity, V, sp.voids_ratio, rng);
    } else {
      if (sp.sizes_file.empty())
        throw SceneError("Specimen/sizes file is empty but Specimen/grading = 'file'");
      planned_diameters_ = dem::diameters_from_file(scene_file_path(scene_directory, sp.sizes_file));
    }
  } catch (const SceneError&) {
    throw;
  } catch (const std::exception& e) {
    throw SceneError(std::string("Specimen: ") + e.what());
  }
  if (planned_diameters_.empty())
    throw SceneError("Specimen: the grading gives no particle for the container (" + fmt(prm_.container.diameter) +
                     " m x " + fmt(initial_height_) + " m) at Specimen/voids ratio = " + fmt(sp.voids_ratio) +
                     "; the particles are larger than its solid volume");
  const double d_max = *std::max_element(planned_diameters_.begin(), planned_diameters_.end());
  if (d_max >= prm_.container.diameter || d_max >= initial_height_)
    throw SceneError("Specimen: the largest particle (" + fmt(d_max) + " m) does not fit in the container (" +
                     fmt(prm_.container.diameter) + " m x " + fmt(initial_height_) + " m)");
  solid_volume_ = 0.0;
  for (const double d : planned_diameters_) solid_volume_ += M_PI / 6.0 * d * d * d;
}

void Scene::generate_by_radius_expansion(RunLog& log) {
  auto& sys = *system_;
  const auto& sp = prm_.specimen;
  const dem::CylinderRegion region{0.5 * prm_.container.diameter, 0.0, initial_height_};
  dem::RadiusExpansionSettings rs;
  rs.initial_fraction = sp.initial_fraction;
  rs.increments = sp.increments;
  rs.cycles_per_increment = sp.cycles_per_increment;
  rs.relaxation_ratio = sp.relaxation_ratio;
  rs.max_relaxation_steps = sp.max_relaxation_steps;
  std::mt19937_64 rng(prm_.scene.seed + 1);
  sys.set_friction(0, sp.generation_friction);
  const auto t0 = std::chrono::steady_clock::now();
  dem::RadiusExpansionReport rep;
  try {
    rep = dem::expand_radii(sys, planned_diameters_, region, 0, rs, rng);
  } catch (const std::runtime_error& e) {
    throw SceneError(std::string("Specimen: ") + e.what());
  }
  const double limit = sp.residual_stress_limit;
  if (std::abs(rep.residual_mean_stress) > limit) {
    // Too dense: shrink every grain by 0.5 % at a time and relax until the locked-in stress
    // is gone; the voids ratio reached then is the densest this grading packs to here.
    double mean = rep.residual_mean_stress;
    for (int k = 0; k < 100 && std::abs(mean) > limit; ++k) {
      auto& p = sys.particles();
      for (std::size_t i = 0; i < p.size(); ++i) sys.set_radius(i, 0.995 * p.radius[i]);
      dem::relax(sys, sp.relaxation_ratio, sp.max_relaxation_steps);
      mean = dem::average_stress(sys, region.volume()).trace() / 3.0;
    }
    const double densest = region.volume() / dem::solid_volume(sys.particles()) - 1.0;
    throw SceneError("Specimen/voids ratio = " + fmt(sp.voids_ratio) +
                     " is denser than this grading packs here without locked-in stress (mean stress " +
                     fmt(rep.residual_mean_stress) + " Pa after expansion > Specimen/residual stress limit = " +
                     fmt(limit) + " Pa); the densest achievable voids ratio is about " + fmt(densest, 3) +
                     (rep.unbalanced_ratio > sp.relaxation_ratio
                          ? " with this relaxation, which stopped at Specimen/max relaxation steps = " +
                                std::to_string(sp.max_relaxation_steps) + " (unbalanced ratio " +
                                fmt(rep.unbalanced_ratio) +
                                "): frictionless grains go on rearranging, and more steps may release the stress"
                          : std::string()));
  }
  sys.set_friction(0, prm_.grains.friction);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log.line("Radius expansion: " + std::to_string(rep.particles) + " particles, e_0 = " + fmt(rep.voids_ratio, 6) +
           ", residual mean stress " + fmt(rep.residual_mean_stress) + " Pa, unbalanced ratio " +
           fmt(rep.unbalanced_ratio) + ", " + std::to_string(rep.steps) + " steps in " + fmt(secs, 3) + " s");
  generation_report_ = rep;
}

Scene::~Scene() = default;

void Scene::build_specimen(const std::string& scene_directory) {
  // Lattice or packing file: particles exist before the container is fitted around them.
  const auto& sp = prm_.specimen;
  const double R = 0.5 * prm_.container.diameter;
  auto& sys = *system_;
  if (sp.generation == "file") {
    if (sp.packing_file.empty())
      throw SceneError("Specimen/packing file is empty but Specimen/generation = 'file'");
    const std::string path = scene_file_path(scene_directory, sp.packing_file);
    std::vector<dem::PackedSphere> packing;
    try {
      packing = dem::read_packing(path);
    } catch (const std::runtime_error& e) {
      throw SceneError(std::string("Specimen/packing file: ") + e.what());
    }
    // A grain may overlap the cylinder or the bottom platen as a contact does (a packing written
    // by a run under load), up to the overlap the stability guard allows (Numerics/guard overlap
    // of its radius); beyond that it lies outside.
    const double allowed = prm_.numerics.guard_overlap;
    for (const auto& [x, r] : packing) {
      const double wall_overlap = std::hypot(x.x(), x.y()) + r - R;
      if (wall_overlap > allowed * r + 1e-9 * R && prm_.container.lateral_boundary != "none")
        throw SceneError("packing file '" + path + "': a particle at (" + fmt(x.x()) +
                         ", " + fmt(x.y()) + ", " + fmt(x.z()) + ") m with radius " + fmt(r) +
                         " m lies outside Container/diameter = " + fmt(prm_.container.diameter) + " (by " +
                         fmt(wall_overlap) + " m; an overlap of up to Numerics/guard overlap = " + fmt(allowed) +
                         " of the radius is accepted)");
      if (r - x.z() > allowed * r + 1e-12)
        throw SceneError("packing file '" + path + "': a particle at z = " + fmt(x.z()) +
                         " m with radius " + fmt(r) + " m crosses the bottom platen at z = 0 (an overlap of up "
                         "to Numerics/guard overlap = " + fmt(allowed) + " of the radius is accepted)");
      sys.add_particle(x, r, 0);
    }
  } else {
    // Square lattice layers inside the cylinder; sites spaced by the largest diameter plus a gap
    // so that no two particles overlap whatever their drawn size and jitter.
    const double d_max = sp.particle_diameter * (1.0 + sp.diameter_spread);
    const double spacing = d_max * (1.0 + sp.lattice_gap);
    const double room = spacing - d_max;  // free room between two largest neighbours
    const double r_site = R - 0.5 * spacing;
    if (r_site < 0.0)
      throw SceneError("Container/diameter = " + fmt(prm_.container.diameter) +
                       " m is smaller than one lattice site (" + fmt(spacing) +
                       " m = largest particle diameter plus lattice gap)");
    std::vector<dem::Vec3> layer;
    const int m = static_cast<int>(std::floor(r_site / spacing));
    for (int ix = -m; ix <= m; ++ix)
      for (int iy = -m; iy <= m; ++iy) {
        const dem::Vec3 s(ix * spacing, iy * spacing, 0.0);
        if (s.norm() <= r_site + 1e-12 * R) layer.push_back(s);
      }
    std::mt19937_64 rng(prm_.scene.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    unsigned created = 0;
    for (int k = 0; created < sp.particle_count; ++k) {
      const double z = 0.5 * spacing + k * spacing;
      for (const auto& s : layer) {
        if (created == sp.particle_count) break;
        const double r = 0.5 * sp.particle_diameter * (1.0 + sp.diameter_spread * u(rng));
        const dem::Vec3 jitter = 0.5 * sp.jitter * room * dem::Vec3(u(rng), u(rng), u(rng));
        sys.add_particle(s + dem::Vec3(0.0, 0.0, z) + jitter, r, 0);
        ++created;
      }
    }
  }
  for (std::size_t i = 0; i < sys.particles().size(); ++i)
    solid_volume_ += 4.0 / 3.0 * M_PI * std::pow(sys.particles().radius[i], 3);
}

void Scene::build_container() {
  auto& sys = *system_;
  const double R = 0.5 * prm_.container.diameter;
  // A grain may overlap the top platen as a contact does (a packing written under load), by up
  // to Numerics/guard overlap of its radius.
  const double allowed = prm_.numerics.guard_overlap;
  double top = 0.0, top_allowed = 0.0;
  for (std::size_t i = 0; i < sys.particles().size(); ++i) {
    const double z = sys.particles().position[i].z(), r = sys.particles().radius[i];
    top = std::max(top, z + r);
    top_allowed = std::max(top_allowed, z + (1.0 - allowed) * r);
  }
  double H = prm_.container.height;
  if (H == 0.0) H = top;
  if (H < top_allowed * (1.0 - 1e-12))
    throw SceneError("Container/height = " + fmt(H) + " m is below the top of the specimen (" + fmt(top) +
                     " m, more than Numerics/guard overlap = " + fmt(allowed) +
                     " of a radius); use 0 to fit the platen to the specimen");
  // With the FE membrane the rigid cylinder holds the specimen while it is made and is
  // replaced by the membrane at the start of the run; the servo cylinder is that cylinder.
  has_cylinder_ = prm_.container.lateral_boundary == "rigid cylinder" ||
                  prm_.container.lateral_boundary == "servo cylinder" ||
                  prm_.container.lateral_boundary == "fe membrane" ||
                  prm_.container.lateral_boundary == "bonded-ball membrane";
  dem::make_cylinder_container(sys.walls(), 0.0, H, has_cylinder_ ? R : 0.0, 1);
  bottom_wall_ = 0;
  top_wall_ = 1;
  area_ = M_PI * R * R;
  initial_height_ = H;
}

std::vector<std::string> Scene::active_effect_names() const {
  std::vector<std::string> e = {"contact law " + prm_.contact.model};
  if (prm_.numerics.local_damping > 0.0) e.push_back("local damping");
  if (prm_.numerics.viscous_damping > 0.0) e.push_back("viscous contact damping");
  if (prm_.numerics.gravity > 0.0) e.push_back("gravity");
  e.push_back("lateral boundary " + prm_.container.lateral_boundary);
  if (prm_.output.energy_accounting) e.push_back("energy accounting");
  if (bond_recipe_) e.push_back(prm_.bonds.model + " bonds");
  if (breakage_) e.push_back("breakage");
  if (!creep_times_.empty()) e.push_back("creep");
  e.push_back("load program " + prm_.scene.procedure);
  return e;
}

std::vector<std::string> Scene::effects_table() const {
  std::vector<std::string> t = {"Active effects"};
  if (prm_.contact.model == "linear")
    t.push_back(row("contact law", "linear springs, k_n = " + fmt(prm_.contact.normal_stiffness) +
                                       " N/m, k_s = " + fmt(prm_.contact.shear_stiffness) + " N/m"));
  else
    t.push_back(row("contact law", "Hertz-Mindlin, G = " + fmt(prm_.contact.shear_modulus) +
                                       " Pa, nu = " + fmt(prm_.contact.poisson_ratio)));
  t.push_back(row("friction", "grains " + fmt(prm_.grains.friction) + ", walls " +
                                  fmt(prm_.container.wall_friction)));
  t.push_back(row("local damping", prm_.numerics.local_damping > 0.0
                                       ? "alpha = " + fmt(prm_.numerics.local_damping)
                                       : std::string("none")));
  t.push_back(row("viscous damping", prm_.numerics.viscous_damping > 0.0
                                         ? "critical ratio " + fmt(prm_.numerics.viscous_damping)
                                         : std::string("none")));
  t.push_back(row("gravity", prm_.numerics.gravity > 0.0 ? fmt(prm_.numerics.gravity) + " m/s^2"
                                                         : std::string("none")));
  t.push_back(row("lateral boundary", prm_.container.lateral_boundary +
                                          (has_cylinder_ ? " (D = " + fmt(prm_.container.diameter) + " m)"
                                                         : std::string()) +
                                          (servo_cylinder_ ? ", radius servo-controlled to sigma3 (relaxation " +
                                                                 fmt(prm_.oedometer.servo_relaxation) + ", integral " +
                                                                 fmt(prm_.container.servo_integral_steps) +
                                                                 " steps, speed <= " +
                                                                 fmt(prm_.container.servo_cylinder_max_speed) + " m/s)"
                                                           : std::string())));
  if (membrane_) {
    const auto& fm = prm_.fe_membrane;
    t.push_back(row("FE membrane",
                    "E = " + fmt(fm.young_modulus) + " Pa, t = " + fmt(fm.thickness) + " m, " +
                        (fm.mesh_file.empty() ? "element " + fmt(fm.element_size) + " m" : "mesh " + fm.mesh_file) +
                        ", damping " + fmt(fm.damping) + " 1/s, wrinkling " +
                        (fm.wrinkling == membrane_fe::Wrinkling::tension_field ? "tension field" : "none") +
                        ", bending " + (fm.bending == membrane_fe::Bending::discrete_hinge ? "discrete hinge" : "none") +
                        ", axial motion " + (fm.axial_motion == membrane_fe::AxialMotion::affine ? "affine" : "free") +
                        ", hoop relief " +
                        (fm.hoop_relief_stretch > 0.0 || fm.hoop_relief_tension > 0.0
                             ? (fm.hoop_relief_tension > 0.0
                                    ? "above a tension of " + fmt(fm.hoop_relief_tension) + " sigma3 r"
                                    : "above stretch 1 + " + fmt(fm.hoop_relief_stretch)) +
                                   " by " + fmt(fm.hoop_relief_increment) + " every " +
                                   std::to_string(fm.hoop_relief_interval) + " steps"
                             : std::string("off")) +
                        ", pressure correction " +
                        (fm.pressure_correction == membrane_fe::PressureCorrection::none
                             ? std::string("none")
                             : std::string(fm.pressure_correction == membrane_fe::PressureCorrection::hoop_tension
                                               ? "hoop tension"
                                               : "membrane tension") +
                                   " every " + std::to_string(fm.hoop_relief_interval) + " steps") +
                        ", " + std::to_string(membrane_->triangle_count()) + " triangles"));
    const double n = membrane_penetration_number_;
    t.push_back(row("penetration",
                    "N = sigma3 d_mean/(E t) = " + fmt(n) + ": about (d_mean/8) N^(1/3) = " +
                        fmt(membrane_grain_diameter_ / 8.0 * std::cbrt(n)) + " m into the surface voids" +
                        (n > 1.0 ? std::string(" (warning: above 1 the sleeve wraps the grains and may fold; up "
                                               "to about 2 it holds with ") +
                                       kSoftSleeveKnobs + ", docs/robustness.md)"
                                 : std::string())));
    t.push_back(row("membrane contact", "k_n = " + fmt(membrane_contact_stiffness_) + " N/m" +
                                            (prm_.membrane_contact.normal_stiffness > 0.0 ? "" : " (automatic)") +
                                            ", friction " + fmt(prm_.membrane_contact.friction)));
  }
  if (bonded_membrane_) {
    const auto& bb = prm_.bonded_ball_membrane;
    t.push_back(row("membrane balls",
                    "balls of " + fmt(bb.ball_diameter_ratio) + " d_min, density " + fmt(bb.density) +
                        " kg/m^3, " +
                        (prm_.contact.model == "linear"
                             ? "k_n = " + fmt(membrane_ball_stiffness_) + " N/m" +
                                   (bb.normal_stiffness > 0.0 ? "" : " (automatic, 75 sigma3 d_b)")
                             : "G = " + fmt(bb.shear_modulus) + " Pa") +
                        ", friction " + fmt(bb.friction) + ", contact bonds " + fmt(membrane_bond_stiffness_) +
                        " N/m (shear " + fmt(bb.bond_shear_stiffness_ratio) + " of it, strength " + fmt(bb.bond_strength) + " N), " + fmt(bb.extension) +
                        " H beyond the platens (end loops " + bb.end_loops + ", axial motion " + bb.axial_motion + "), hoop relief above a stretch of " + fmt(bb.hoop_relief_stretch) +
                        " r_b by " + fmt(bb.hoop_relief_expansion) + " every " +
                        std::to_string(bb.hoop_relief_interval) + " steps, wrinkling " +
                        (bb.wrinkling ? "on (compression stiffness " + fmt(bb.wrinkling_stiffness_ratio) + " k_b)"
                                      : std::string("off"))));
  }
  if (bond_recipe_) {
    const auto& b = prm_.bonds;
    const bool parallel = b.model == "parallel";
    const std::string ks = parallel ? " Pa/m" : " N/m", ss = parallel ? " Pa" : " N";
    std::string dist = b.distribution;
    if (b.distribution == "weibull") dist += " m = " + fmt(b.weibull_modulus);
    if (b.distribution == "uniform range") dist += " +- " + fmt(b.half_range) + ss;
    if (b.distribution == "uniform cv" || b.distribution == "normal") dist += " cv " + fmt(b.coefficient_of_variation);
    t.push_back(row("bonds", b.model + (parallel ? (b.diameter > 0.0 ? ", diameter " + fmt(b.diameter) + " m"
                                                                     : ", radius " + fmt(b.radius_multiplier) + " x min(R)")
                                                 : std::string()) +
                                 ", k_n = " + fmt(b.normal_stiffness) + ks + ", k_s = " + fmt(b.shear_stiffness) + ks +
                                 ", strengths " + fmt(b.normal_strength) + " / " + fmt(b.shear_strength) + ss +
                                 " (" + dist + ")"));
    t.push_back(row("bond installation", b.installation == "contacts" ? std::string("at the contacts")
                                         : b.bonds_per_particle > 0.0
                                             ? "proximity, " + fmt(b.bonds_per_particle) + " bonds per particle"
                                             : "proximity, gap " + fmt(b.gap) + " m"));
    t.push_back(row("bond checks", (b.check_mode == "real time" ? std::string("every step") : "at breakage rounds") +
                                       std::string(", mode ") + b.breakage_mode));
  } else {
    t.push_back(row("bonds", "none"));
  }
  if (breakage_) {
    const auto& b = prm_.breakage;
    const auto& g = breakage_->settings().strength;
    t.push_back(row("breakage", "q >= strength; " + b.distribution + " strengths, m = " + fmt(b.weibull_modulus) +
                                    ", q_0 = " + fmt(g.q0) + " Pa at d_0 = " + fmt(g.d0) + " m (mean " +
                                    fmt(g.mean(g.d0)) + " Pa), hardening b = " + b.size_hardening + " = " +
                                    fmt(g.hardening_exponent()) + ", " + std::to_string(b.fragments) +
                                    " fragments (overlap released over " + std::to_string(b.release_steps) +
                                    " steps), comminution limit " + fmt(b.comminution_limit) + " m"));
    t.push_back(row("breakage checks", b.check_mode == "interval"
                                           ? "every " + fmt(b.check_interval) + " s of simulated time"
                                           : "when the unbalanced ratio < " + fmt(b.relaxation_ratio) +
                                                 " and no fragments are being released (at least " +
                                                 std::to_string(b.minimum_check_steps) + " steps apart, at most " +
                                                 fmt(b.check_interval) + " s)"));
  } else {
    t.push_back(row("breakage", "none"));
  }
  if (!creep_times_.empty())
    t.push_back(row("creep", "strength(t) = strength(t_0) (t_0/t)^(1/n), n = " + fmt(prm_.creep.exponent) +
                                 ", t_0 = " + fmt(prm_.creep.reference_time) + " s, " +
                                 std::to_string(creep_times_.size()) + " creep stages to " +
                                 fmt(creep_times_.back()) + " s"));
  else
    t.push_back(row("creep", "none"));
  t.push_back(row("energy accounting", prm_.output.energy_accounting ? "on" : "off"));
  t.push_back(row("load program", program_->description()));
  return t;
}

std::vector<std::string> Scene::numerical_checks() const {
  const auto& sys = *system_;
  const auto& p = sys.particles();
  std::vector<std::string> t = {"Numerical checks"};
  if (p.empty() && !planned_diameters_.empty()) {
    const auto [lo, hi] = std::minmax_element(planned_diameters_.begin(), planned_diameters_.end());
    t.push_back(row("particles", std::to_string(planned_diameters_.size()) +
                                     " to generate by radius expansion, diameter " + fmt(*lo) + " .. " +
                                     fmt(*hi) + " m (size ratio " + fmt(*hi / *lo) + ")"));
  } else {
    t.push_back(row("particles", std::to_string(p.grain_count()) + ", radius " + fmt(p.min_grain_radius()) +
                                     " .. " + fmt(p.max_grain_radius()) + " m (size ratio " +
                                     fmt(p.max_grain_radius() / p.min_grain_radius()) + ")" +
                                     (p.grain_count() < p.size()
                                          ? ", and " + std::to_string(p.size() - p.grain_count()) + " membrane balls"
                                          : std::string())));
  }
  t.push_back(row("specimen", "H_0 = " + fmt(initial_height_) + " m, e_0 = " +
                                  fmt(area_ * initial_height_ / solid_volume_ - 1.0)));
  const double pfc = sys.pfc_critical_time_step();
  const double ray = sys.rayleigh_time_step();
  std::string ts = "dt = " + fmt(sys.time_step()) + " s";
  if (prm_.numerics.fixed_time_step > 0.0)
    ts += " (fixed)";
  else if (prm_.numerics.density_scaling_step > 0.0)
    ts += " (density scaling, largest inertia factor " + fmt(sys.max_inertia_scale()) + ")";
  else
    ts += " = " + fmt(prm_.numerics.time_step_safety) + " x PFC estimate " + fmt(pfc) + " s";
  t.push_back(row("time step", ts));
  if (ray > 0.0)
    t.push_back(row("Rayleigh step", fmt(ray) + " s (dt / Rayleigh = " + fmt(sys.time_step() / ray) + ")"));
  t.push_back(row("neighbour skin", fmt(prm_.numerics.skin_fraction) + " x r_min = " +
                                        fmt(prm_.numerics.skin_fraction * p.min_radius()) + " m; moving particles " +
                                        fmt(prm_.numerics.moving_skin_steps) + " steps of their speed"));
  t.push_back(row("spatial sort", prm_.numerics.spatial_sort_interval == 0
                                      ? std::string("off")
                                      : "Z-order at every " + std::to_string(prm_.numerics.spatial_sort_interval) +
                                            " list rebuilds"));
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  t.push_back(row("threads", std::to_string(threads)));
  return t;
}

struct Scene::Measurements {
  double sigma_v = 0.0, sigma_top = 0.0, sigma_bottom = 0.0, sigma_h = 0.0, K0 = 0.0;
  double e = 0.0, e_voxel = 0.0, eps_a = 0.0, height = 0.0;
  double inertial_number = 0.0, kinetic_to_work = 0.0;
  double sphere_zz = 0.0, sphere_rr = 0.0;  // measurement sphere at the specimen centre [Pa]
  // Triaxial (FE membrane or servo cylinder):
  double volume = 0.0, sigma1 = 0.0, sigma1_platen = 0.0, sigma3 = 0.0, sigma3_boundary = 0.0;
  double q = 0.0, p = 0.0, eta = 0.0, eps_v = 0.0, eps_r = 0.0, eps_q = 0.0;
  double envelope_volume = 0.0, membrane_penetration = 0.0;  // [m^3], [m]
};

Scene::Measurements Scene::measure() const {
  const auto& sys = *system_;
  const auto& w = sys.walls();
  Measurements m;
  m.height = w.planes[top_wall_].point.z() - w.planes[bottom_wall_].point.z();
  m.sigma_top = w.planes[top_wall_].force.dot(-w.planes[top_wall_].normal) / area_;
  m.sigma_bottom = w.planes[bottom_wall_].force.dot(-w.planes[bottom_wall_].normal) / area_;
  // sigma_v = (sigma_top + sigma_bottom)/2 (DESIGN §6).
  m.sigma_v = 0.5 * (m.sigma_top + m.sigma_bottom);
  if (has_cylinder_) {
    const auto& c = w.cylinders[0];
    m.sigma_h = c.radial_force / (2.0 * M_PI * c.radius * m.height);
  }
  m.K0 = m.sigma_v > 0.0 ? m.sigma_h / m.sigma_v : 0.0;
  m.e = area_ * m.height / solid_volume_ - 1.0;
  const double h0 = program_->reference_height();
  m.eps_a = (h0 - m.height) / h0;
  if (triaxial_) {
    // DESIGN §6: sigma1 from the platen force over the current mean area V/l (and over the
    // platen area), sigma3 applied and measured on the lateral boundary, q = sigma1 - sigma3,
    // p' = (sigma1 + 2 sigma3)/3, eps_v = -dV/V_0, d_mem = sqrt(4V/(pi l)), eps_r = -dd/d_0,
    // eps_q = 2/3 (eps_a - eps_r); compression positive; references at the end of consolidation.
    m.volume = lateral_->volume();
    const double force = 0.5 * (m.sigma_top + m.sigma_bottom) * area_;
    m.sigma1 = force / (m.volume / m.height);
    m.sigma1_platen = force / area_;
    m.sigma3 = triaxial_->applied_pressure();
    m.sigma3_boundary = lateral_->measured_radial_stress(m.height);
    m.q = m.sigma1 - m.sigma3;
    m.p = (m.sigma1 + 2.0 * m.sigma3) / 3.0;
    m.eta = m.p > 0.0 ? m.q / m.p : 0.0;
    const double v_ref = triaxial_->consolidated() ? triaxial_->reference_volume() : area_ * initial_height_;
    m.eps_v = (v_ref - m.volume) / v_ref;
    const double d_ref = std::sqrt(4.0 * v_ref / (M_PI * h0));
    const double d_mem = std::sqrt(4.0 * m.volume / (M_PI * m.height));
    m.eps_r = (d_ref - d_mem) / d_ref;
    m.eps_q = 2.0 / 3.0 * (m.eps_a - m.eps_r);
    m.e = m.volume / solid_volume_ - 1.0;
  }
  const auto& p = sys.particles();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.e_voxel = nan;
  if (prm_.output.voxel_cell_fraction > 0.0 && !p.empty()) {
    const double radius = has_cylinder_ ? w.cylinders[0].radius : 0.5 * prm_.container.diameter;
    const dem::CylinderRegion region{radius, w.planes[bottom_wall_].point.z(), w.planes[top_wall_].point.z()};
    if (has_cylinder_) {
      m.e_voxel = dem::voxel_count(p, region, voxel_cell_).voids_ratio();
    } else if (membrane_ || bonded_membrane_) {
      // The membrane bounds the specimen: the solid volume by voxels (overlaps counted once) in
      // a cylinder that holds every grain, the total volume the membrane's, e = V / V_s - 1.
      dem::CylinderRegion all = region;
      all.radius = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p.is_grain(i))
          all.radius = std::max(all.radius, std::hypot(p.position[i].x(), p.position[i].y()) + p.radius[i]);
      const dem::VoxelCount solid = dem::voxel_count(p, all, voxel_cell_);
      if (solid.solid_cells > 0) m.e_voxel = m.volume / solid.solid_volume() - 1.0;
    }
  }
  // Measurement spheres: the stress of the solid each holds (dem::measurement_sphere_stress),
  // an independent check of the platen, wall and membrane stresses. It needs no porosity, so the
  // membrane's penetration into the surface voids, which lowers the specimen's mean e, does not
  // enter it.
  m.sphere_zz = m.sphere_rr = nan;
  if (triaxial_ && !p.empty()) {
    // Inside the lateral boundary: three spheres on the axis at H/4, H/2 and 3H/4, kept 1.5 d_max
    // clear of it and of the platens so that no grain they count touches either.
    const double zb = w.planes[bottom_wall_].point.z();
    const double dmax = 2.0 * p.max_grain_radius();
    const double rs = std::min({0.4 * std::min(prm_.container.diameter, m.height),
                                0.5 * prm_.container.diameter - 1.5 * dmax, 0.25 * m.height - 1.5 * dmax});
    if (rs > dmax) {
      m.sphere_zz = m.sphere_rr = 0.0;
      for (int k = 1; k <= 3; ++k) {
        const dem::Vec3 c(0.0, 0.0, zb + 0.25 * k * m.height);
        const dem::Mat3 st = dem::measurement_sphere_stress(sys, c, rs);
        m.sphere_zz += st(2, 2) / 3.0;
        m.sphere_rr += 0.5 * (st(0, 0) + st(1, 1)) / 3.0;
      }
    }
    if (membrane_) {
      // Membrane penetration: the volume under a ball of the largest grain diameter rolled over
      // the grains (cells of d_min/12, as the voxel count) less the volume the membrane encloses,
      // per unit lateral area.
      m.envelope_volume = dem::envelope_volume(p, zb, w.planes[top_wall_].point.z(), envelope_cell_, dmax);
      m.membrane_penetration = (m.envelope_volume - m.volume) / (2.0 * std::sqrt(M_PI * m.volume * m.height));
    }
  } else if (has_cylinder_ && !p.empty()) {
    // In the rigid cylinder: seven spheres of radius r_s = 0.4 min(D, H) at mid-height, one on
    // the axis and six on a ring at half the radius, or nearer the axis where r_s would reach
    // out of the cylinder (R - r_s; the part of a sphere outside would count as void).
    const double R = 0.5 * prm_.container.diameter;
    const double rs = 0.4 * std::min(prm_.container.diameter, m.height);
    const double zc = 0.5 * (w.planes[top_wall_].point.z() + w.planes[bottom_wall_].point.z());
    const double ring = std::min(0.5 * R, R - rs);
    m.sphere_zz = m.sphere_rr = 0.0;
    for (int k = 0; k < 7; ++k) {
      const double phi = M_PI / 3.0 * k;
      const dem::Vec3 c = k == 0 ? dem::Vec3(0.0, 0.0, zc) : dem::Vec3(ring * std::cos(phi), ring * std::sin(phi), zc);
      const dem::Mat3 st = dem::measurement_sphere_stress(sys, c, rs);
      m.sphere_zz += st(2, 2) / 7.0;
      m.sphere_rr += 0.5 * (st(0, 0) + st(1, 1)) / 7.0;
    }
  }
  // Inertial number (DESIGN §3): below about 1e-3 the loading is quasi-static. p: mean stress
  // (sigma_v + 2 sigma_h)/3 with a lateral wall, else sigma_v. rho: the density the dynamics sees,
  // so that density scaling shows in it (the scaled masses raise I as sqrt of their scale).
  const double rate = (w.planes[top_wall_].velocity.z() - w.planes[bottom_wall_].velocity.z()) / m.height;
  const double p_mean = has_cylinder_ ? (m.sigma_v + 2.0 * m.sigma_h) / 3.0 : m.sigma_v;
  m.inertial_number = p_mean > 0.0
                          ? dem::inertial_number(rate, dem::mean_grain_diameter(p), dem::inertial_density(p), p_mean)
                          : nan;
  const double work = sys.energy().wall_work;
  m.kinetic_to_work = work > 0.0 ? sys.kinetic_energy() / work : nan;
  return m;
}

void Scene::write_crushing_analysis(const std::string& dir, const std::vector<double>& sigma,
                                    const std::vector<double>& e, const std::vector<double>& creep_t,
                                    const std::vector<double>& creep_e, RunLog& log) const {
  // DESIGN §6 analyses of a crushing run, in analysis.json (read by the plots and the docs).
  const auto& sys = *system_;
  const auto& p = sys.particles();
  const double b = breakage_->settings().strength.hardening_exponent();
  auto line = [](const dem::LineFit& f) {
    std::ostringstream s;
    s << std::setprecision(10) << "{\"slope\": " << f.slope << ", \"intercept\": " << f.intercept
      << ", \"r2\": " << f.r2 << ", \"points\": " << f.points << ", \"x_min\": " << f.x_min
      << ", \"x_max\": " << f.x_max << "}";
    return s.str();
  };
  std::ostringstream js;
  js << std::setprecision(10) << "{\n  \"hardening_exponent_b\": " << b << ",\n  \"particles\": " << p.grain_count()
     << ",\n  \"breakages\": " << breakage_->total_breakages() << ",\n  \"d_min_m\": " << 2.0 * p.min_grain_radius();
  // The compression line is that of the oedometer stages (the triaxial test has none).
  if (prm_.scene.procedure != "triaxial") {
    try {
      const dem::CompressionAnalysis c = dem::analyse_compression(sigma, e);
      js << ",\n  \"compression\": {\"yield_stress_Pa\": " << c.yield_stress
         << ", \"fit_sigma_min_Pa\": " << c.fit_sigma_min << ", \"fit_sigma_max_Pa\": " << c.fit_sigma_max
         << ", \"compression_index\": " << -c.e_log10_sigma.slope << ", \"theory_log_slope\": " << -0.5 / b
         << ",\n    \"e_log10_sigma\": " << line(c.e_log10_sigma)
         << ",\n    \"log_e_log_sigma\": " << line(c.log_e_log_sigma) << "}";
      log.line("compression line: yield stress " + fmt(c.yield_stress) + " Pa; fitted " + fmt(c.fit_sigma_min) +
               " .. " + fmt(c.fit_sigma_max) + " Pa: C_c = " + fmt(-c.e_log10_sigma.slope) +
               ", log e-log sigma slope " + fmt(c.log_e_log_sigma.slope) + " (theory -1/(2b) = " + fmt(-0.5 / b) + ")");
    } catch (const std::invalid_argument& ex) {
      log.line(std::string("compression line not analysed: ") + ex.what());
    }
  }
  // The grains only (a bonded-ball membrane's balls are not in the specimen), renumbered.
  std::vector<double> diameters, radii;
  std::vector<std::size_t> grain_number(p.size(), dem::ParticleStore::npos);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_grain(i)) {
      grain_number[i] = radii.size();
      radii.push_back(p.radius[i]);
      diameters.push_back(2.0 * p.radius[i]);
    }
  try {
    const dem::FractalFit f = dem::fractal_dimension(diameters);
    js << ",\n  \"fractal\": {\"dimension\": " << f.dimension << ", \"d_lo_m\": " << f.d_lo
       << ", \"d_hi_m\": " << f.d_hi << ", \"fit\": " << line(f.fit) << "}";
    log.line("fractal dimension of N(L>d) at the end: " + fmt(f.dimension) + " over " + fmt(f.d_lo) + " .. " +
             fmt(f.d_hi) + " m (" + std::to_string(f.fit.points) + " size classes)");
  } catch (const std::invalid_argument& ex) {
    log.line(std::string("fractal dimension not fitted: ") + ex.what());
  }
  dem::ContactPairs contacts;
  for (std::size_t c = 0; c < sys.pair_list().size(); ++c) {
    const std::size_t i = grain_number[sys.pair_list()[c].i], j = grain_number[sys.pair_list()[c].j];
    if (sys.pair_force(c).squaredNorm() > 0.0 && i != dem::ParticleStore::npos && j != dem::ParticleStore::npos)
      contacts.emplace_back(i, j);
  }
  if (!contacts.empty()) {
    js << ",\n  \"same_size_neighbour_fraction\": " << dem::same_size_neighbour_fraction(radii, contacts)
       << ",\n  \"contacts_per_size_rank\": [";
    const auto ranks = dem::contacts_per_size_rank(radii, contacts);
    for (std::size_t k = 0; k < ranks.size(); ++k)
      js << (k ? ", " : "") << "{\"rank\": " << ranks[k].rank << ", \"diameter_m\": " << ranks[k].diameter
         << ", \"particles\": " << ranks[k].particles << ", \"equal_or_larger\": " << ranks[k].mean_equal_or_larger
         << ", \"all\": " << ranks[k].mean_all << "}";
    js << "]";
  }
  if (creep_t.size() >= 2) {
    try {
      const dem::LineFit f = dem::creep_slope(creep_t, creep_e);
      const double theory = -0.5 / (b * prm_.creep.exponent);
      js << ",\n  \"creep\": {\"slope\": " << f.slope << ", \"theory_slope\": " << theory
         << ", \"fit\": " << line(f) << "}";
      log.line("creep: log e-log t slope " + fmt(f.slope) + " (theory -1/(2bn) = " + fmt(theory) + ")");
    } catch (const std::invalid_argument& ex) {
      log.line(std::string("creep slope not fitted: ") + ex.what());
    }
  }
  js << "\n}\n";
  write_file_atomically(dir + "/analysis.json", js.str());
}

void Scene::make_plots(const std::string& dir, RunLog& log) const {
  // PNG plots by scripts/plot_run.py with Debian's python3 and matplotlib (DESIGN §7).
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(DEMFE_PLOT_SCRIPT)) {
    log.line("plots skipped: " + python + " or " + std::string(DEMFE_PLOT_SCRIPT) + " not found");
    return;
  }
  const std::string cmd = python + " '" + std::string(DEMFE_PLOT_SCRIPT) + "' '" + dir + "' > '" + dir +
                          "/plots.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  log.line(rc == 0 ? "plots written (see *.png)" : "plots failed, see plots.log");
}

void Scene::save_model_state(dem::StateWriter& out) const {
  out.section("scene");
  out.put(has_cylinder_);
  out.put(area_);
  out.put(initial_height_);
  out.put(solid_volume_);
  out.put(voxel_cell_);
  out.put(envelope_cell_);
  system_->save(out);
  if (breakage_) breakage_->save(out);
  program_->save(out);
  if (membrane_) membrane_->save(out);
  if (servo_cylinder_) servo_cylinder_->save(out);
  if (bonded_membrane_) bonded_membrane_->save(out);
}

void Scene::load_model_state(dem::StateReader& in) {
  try {
    in.section("scene");
    in.get(has_cylinder_);
    in.get(area_);
    in.get(initial_height_);
    in.get(solid_volume_);
    in.get(voxel_cell_);
    in.get(envelope_cell_);
    system_->load(in);
    if (breakage_) breakage_->load(in);
    program_->load(in);
    if (membrane_) membrane_->load(in);
    if (servo_cylinder_) servo_cylinder_->load(in);
    if (bonded_membrane_) bonded_membrane_->load(in);
  } catch (const dem::StateError& e) {
    throw RunFailure(std::string("the checkpoint does not fit this scene: ") + e.what());
  }
}

void Scene::check_free_space(const std::string& dir) const {
  // A checkpoint holds about 1.5 kB per particle (store, contacts with history and outputs);
  // the new one is written beside the old one, and the outputs need room too: ask for twice a
  // checkpoint plus 16 MB before any work is done, so a full disk is reported now, not hours in.
  const std::size_t particles = std::max(system_->particles().size(), planned_diameters_.size());
  const double needed = 2.0 * 1536.0 * static_cast<double>(particles) + 16.0 * 1024.0 * 1024.0;
  std::error_code ec;
  const auto space = std::filesystem::space(dir, ec);
  if (ec) return;  // the file system does not report its space: the writes themselves will tell
  if (static_cast<double>(space.available) < needed)
    throw RunFailure("the run directory '" + dir + "' has " + fmt(space.available / 1048576.0, 3) +
                     " MB free; this run needs about " + fmt(needed / 1048576.0, 3) +
                     " MB for its checkpoints and outputs (free space, or choose another --output)");
}

RunStatus Scene::run(const RunOptions& options) {
  namespace fs = std::filesystem;
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  RunProgress rp;
  auto elapsed = [&] { return rp.wall_before + std::chrono::duration<double>(clock::now() - t_start).count(); };

  const fs::path dir(options.output_directory);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RunFailure("cannot create the run directory '" + dir.string() + "': " + ec.message());
  const fs::path checkpoint_path = dir / "checkpoint.bin";
  std::optional<dem::StateReader> checkpoint;
  if (options.resume && fs::exists(checkpoint_path)) {
    try {
      checkpoint.emplace(dem::state_file::read(checkpoint_path.string()));
    } catch (const dem::StateError& e) {
      throw RunFailure(std::string("cannot resume ") + dir.string() + ": " + e.what());
    }
  }
  check_free_space(dir.string());
  if (!options.resume || !options.resume_overrides.empty())
    write_file_atomically((dir / "scene.prm").string(), options.resolved_parameters);
  RunLog log((dir / "log.txt").string(), options.resume);
  if (!options.resume)
    log.line("demfe run of " + options.scene_file + " into " + dir.string() +
             (options.preset_file.empty() ? std::string() : " with the preset " + options.preset_file));
  else if (checkpoint)
    log.line("demfe resume of " + dir.string() + " from " + checkpoint_path.string());
  else
    log.line("demfe resume of " + dir.string() + ": no checkpoint was written, the run starts again from the beginning");
  for (const auto& l : effects_table()) log.line(l);
  auto& sys = *system_;
  if (checkpoint) load_model_state(*checkpoint);
  // With a checkpoint, generation, strengths, bonds and the membrane swap were done before it
  // was written.
  if (!checkpoint && sys.particles().empty() && !planned_diameters_.empty()) {
    try {
      generate_by_radius_expansion(log);
    } catch (const SceneError& e) {
      log.line(std::string("error: ") + e.what());
      throw;
    }
    sys.update_time_step();
  }
  if (breakage_ && !checkpoint) breakage_->assign_strengths(sys);
  if (bond_recipe_ && !checkpoint) {
    try {
      install_bonds(log);
    } catch (const SceneError& e) {
      log.line(std::string("error: ") + e.what());
      throw;
    }
  }
  // Voxel cells follow the initial smallest grain: fragments must not make the count explode.
  if (!checkpoint) voxel_cell_ = prm_.output.voxel_cell_fraction * 2.0 * sys.particles().min_radius();
  if (!checkpoint) envelope_cell_ = 2.0 * sys.particles().min_radius() / 12.0;
  if (membrane_ && !checkpoint) {
    // The specimen was made in the rigid cylinder; the FE membrane takes its place.
    sys.walls().cylinders.clear();
    has_cylinder_ = false;
    sys.particles_changed();
    log.line("rigid cylinder replaced by the FE membrane: " + std::to_string(membrane_->node_count()) +
             " nodes, " + std::to_string(membrane_->triangle_count()) + " triangles, contact stiffness " +
             fmt(membrane_contact_stiffness_) + " N/m");
  }
  if (bonded_membrane_ && !checkpoint) {
    // The specimen was made in the rigid cylinder; the bonded-ball membrane takes its place.
    sys.walls().cylinders.clear();
    has_cylinder_ = false;
    try {
      bonded_membrane_->build();
    } catch (const std::invalid_argument& e) {
      throw SceneError(std::string("Bonded-ball membrane: ") + e.what());
    }
    sys.update_time_step();
    log.line("rigid cylinder replaced by the bonded-ball membrane: " + std::to_string(bonded_membrane_->ball_count()) +
             " balls in " + std::to_string(bonded_membrane_->row_count()) + " rows of " +
             std::to_string(bonded_membrane_->balls_per_row()) + " (" +
             std::to_string(bonded_membrane_->free_row_count()) + " free, the rest clamped to the platens), " +
             std::to_string(bonded_membrane_->bond_count()) + " contact bonds, ring radius " +
             fmt(bonded_membrane_->ring_radius()) + " m");
  }
  auto limit_time_step = [&] {
    if (!membrane_) return;
    // The step must also resolve the membrane and the penalty contact (DESIGN §4, §5).
    sys.settings().max_time_step = prm_.numerics.time_step_safety *
                                   std::min(membrane_->stable_time_step(), membrane_->contact_time_step());
  };
  if (checkpoint && !options.resume_overrides.empty()) {
    // Knobs changed on resume (the remedy a guard suggested): the checkpoint's kernel settings
    // give way to the scene's, and the step follows them at once.
    std::string changed;
    for (const auto& o : options.resume_overrides) changed += (changed.empty() ? "" : ", ") + o;
    log.line("resumed with changed settings: " + changed + " (from here on the run differs from the original)");
    auto& ks = sys.settings();
    ks.local_damping = prm_.numerics.local_damping;
    ks.viscous_damping = prm_.numerics.viscous_damping;
    ks.time_step_safety = prm_.numerics.time_step_safety;
    ks.density_scaling_step = prm_.numerics.density_scaling_step;
    ks.time_step_update_interval = static_cast<int>(prm_.numerics.time_step_update_interval);
    ks.spatial_sort_interval = static_cast<int>(prm_.numerics.spatial_sort_interval);
  }
  if (!checkpoint || !options.resume_overrides.empty()) {
    limit_time_step();
    sys.update_time_step();
  }
  for (const auto& l : numerical_checks()) log.line(l);
  if (membrane_)
    log.line(row("membrane steps", "stable " + fmt(membrane_->stable_time_step()) + " s, contact " +
                                       fmt(membrane_->contact_time_step()) + " s (dt = " + fmt(sys.time_step()) + " s)"));
  if (prm_.output.export_packing && !checkpoint)
    dem::write_packing((dir / "packing_initial.csv").string(), sys.particles());
  const bool oedometer = oedometer_ != nullptr;
  const bool creep = !creep_times_.empty();
  const bool flexible = membrane_ || bonded_membrane_;  // a membrane, not a rigid wall, holds the grains
  const bool voxel = (has_cylinder_ || flexible) && prm_.output.voxel_cell_fraction > 0.0;
  const bool energy = prm_.output.energy_accounting;
  std::vector<std::string> columns = {"step", "time_s", "wall_s", "dt_s", "particles", "contacts",
                                      "kinetic_J", "unbalanced_ratio", "sigma_v_Pa", "sigma_top_Pa",
                                      "sigma_bottom_Pa"};
  if (has_cylinder_) columns.insert(columns.end(), {"sigma_h_Pa", "K0"});
  columns.insert(columns.end(), {"e"});
  if (voxel) columns.push_back("e_voxel");
  columns.insert(columns.end(), {"eps_a", "inertial_number", "kinetic_to_work"});
  if (has_cylinder_ || flexible) columns.insert(columns.end(), {"sphere_sigma_zz_Pa", "sphere_sigma_rr_Pa"});
  if (oedometer) columns.push_back("sigma_target_Pa");
  if (breakage_) columns.insert(columns.end(), {"breakages", "d_min_m", "original_mass_broken_pct"});
  if (creep) columns.push_back("creep_time_s");
  const bool bonded = bond_recipe_ != nullptr;
  if (bonded) columns.insert(columns.end(), {"intact_bonds", "failed_bonds"});
  if (triaxial_)
    columns.insert(columns.end(), {"sigma1_Pa", "sigma1_platen_Pa", "sigma3_Pa", "sigma3_boundary_Pa", "q_Pa",
                                   "p_Pa", "eta", "eps_v", "eps_r", "eps_q", "dilatancy", "volume_m3"});
  if (membrane_)
    columns.insert(columns.end(), {"membrane_contacts", "membrane_min_area_ratio", "envelope_volume_m3",
                                   "membrane_penetration_m"});
  const bool hoop_relief =
      membrane_ && (prm_.fe_membrane.hoop_relief_stretch > 0.0 || prm_.fe_membrane.hoop_relief_tension > 0.0);
  if (hoop_relief) columns.push_back("membrane_hoop_growth");
  if (bonded_membrane_) columns.insert(columns.end(), {"membrane_contacts", "membrane_hoop_reliefs"});
  if (energy)
    columns.insert(columns.end(), {"strain_J", "slip_J", "damping_J", "viscous_J", "wall_work_J",
                                   "body_work_J", "energy_balance_J"});
  if (energy && bonded) columns.push_back("bond_released_J");
  HistoryWriter history((dir / "history.csv").string(), columns);
  VtuSeries particles_series(dir.string(), "particles");
  std::unique_ptr<VtuSeries> bonds_series;
  if (bonded) bonds_series = std::make_unique<VtuSeries>(dir.string(), "bonds");

  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!checkpoint)
    for (const double mass : sys.particles().mass) rp.total_mass += mass;
  // Stability guards (dem/guards.h, and the membrane's inverted triangles): a failure stops the
  // run naming the step, what, where and the knob, and the last checkpoint stays as it was.
  std::uint64_t last_checkpoint_step = checkpoint ? sys.step_count() : 0;
  bool have_checkpoint = checkpoint.has_value();
  dem::GuardLimits guard_limits{prm_.numerics.guard_step_travel, prm_.numerics.guard_overlap};
  auto run_guards = [&] {
    // Creep lowers every strength as it goes: a grain over its degraded strength breaks at the
    // next check, as one over its drawn strength does.
    if (breakage_) guard_limits.strength_factor = breakage_->strength_factor();
    std::string what;
    if (const auto report = dem::check_guards(sys, guard_limits))
      what = report->message(sys.step_count());
    else if (membrane_ && membrane_->inverted_triangles() > 0) {
      const dem::Vec3 c = membrane_->inverted_triangle_centroid();
      const auto& w = sys.walls().planes;
      what = "inverted membrane at step " + std::to_string(sys.step_count()) + ": " +
             std::to_string(membrane_->inverted_triangles()) + " triangles folded over, the first at (" + fmt(c.x()) +
             ", " + fmt(c.y()) + ", " + fmt(c.z()) + ") m (platens at z = " + fmt(w[bottom_wall_].point.z()) + " and " +
             fmt(w[top_wall_].point.z()) + " m; smallest area ratio " +
             fmt(membrane_->min_area_ratio()) + ") " +
             (membrane_penetration_number_ > 1.0
                  ? "(the sleeve is soft for its pressure, N = sigma3 d_mean/(E t) = " + fmt(membrane_penetration_number_) +
                        ": use " + kSoftSleeveKnobs + ")"
                  : std::string("(lower FE membrane/element size or Numerics/time step safety, raise FE "
                                "membrane/damping, or use FE membrane/wrinkling = tension field)"));
    }
    if (what.empty()) return;
    throw RunFailure("stability guard: " + what + "; " +
                     (have_checkpoint ? "the last good checkpoint (step " + std::to_string(last_checkpoint_step) +
                                            ") is kept in " + checkpoint_path.string() + ": demfe resume " +
                                            dir.string() + " --set \"Numerics/...=...\" continues from it"
                                      : std::string("no checkpoint was written before")));
  };
  auto record = [&] {
    run_guards();
    const Measurements m = measure();
    std::vector<double> v = {static_cast<double>(sys.step_count()), sys.time(), elapsed(),
                             sys.time_step(), static_cast<double>(sys.particles().grain_count()),
                             static_cast<double>(sys.contact_count()), sys.kinetic_energy(),
                             sys.unbalanced_force_ratio(), m.sigma_v, m.sigma_top, m.sigma_bottom};
    if (has_cylinder_) v.insert(v.end(), {m.sigma_h, m.K0});
    v.push_back(m.e);
    if (voxel) v.push_back(m.e_voxel);
    v.insert(v.end(), {m.eps_a, m.inertial_number, m.kinetic_to_work});
    if (has_cylinder_ || flexible) v.insert(v.end(), {m.sphere_zz, m.sphere_rr});
    if (oedometer) v.push_back(program_->target_stress());
    if (breakage_) v.insert(v.end(), {static_cast<double>(breakage_->total_breakages()), 2.0 * sys.particles().min_grain_radius(),
                                      100.0 * breakage_->original_mass_broken() / rp.total_mass});
    if (creep) v.push_back(oedometer_->creep_time());
    if (bonded)
      v.insert(v.end(), {static_cast<double>(sys.bonds().size()), static_cast<double>(sys.bonds().failed_count())});
    if (triaxial_) {
      // Dilatancy D = -d eps_v / d eps_q between successive rows.
      const double deq = m.eps_q - rp.last_eps_q;
      const double dilatancy = std::abs(deq) > 1e-12 ? -(m.eps_v - rp.last_eps_v) / deq : nan;
      rp.last_eps_q = m.eps_q;
      rp.last_eps_v = m.eps_v;
      v.insert(v.end(), {m.sigma1, m.sigma1_platen, m.sigma3, m.sigma3_boundary, m.q, m.p, m.eta, m.eps_v,
                         m.eps_r, m.eps_q, dilatancy, m.volume});
    }
    if (membrane_)
      v.insert(v.end(), {static_cast<double>(membrane_->contact_count()), membrane_->min_area_ratio(),
                         m.envelope_volume, m.membrane_penetration});
    if (hoop_relief) v.push_back(membrane_->max_hoop_growth());
    if (bonded_membrane_)
      v.insert(v.end(), {static_cast<double>(bonded_membrane_->contact_count()),
                         static_cast<double>(bonded_membrane_->hoop_reliefs())});
    if (energy) {
      const auto& en = sys.energy();
      v.insert(v.end(), {en.strain, en.slip_dissipated, en.damping_dissipated,
                         en.viscous_dissipated, en.wall_work, en.body_work, en.balance()});
      if (bonded) v.push_back(en.bond_released);
    }
    if (!std::isfinite(v[6]) || !std::isfinite(v[8]))
      throw RunFailure("the kinetic energy is not finite at step " +
                       std::to_string(sys.step_count()) +
                       ": the run became unstable (try a smaller Numerics/time step safety)");
    history.add_row(v);
  };
  // Equilibrium points of the oedometer stages.
  std::vector<std::string> stage_columns = {"stage", "step", "time_s", "sigma_target_Pa", "sigma_v_Pa",
                                            "sigma_top_Pa", "sigma_bottom_Pa", "sigma_h_Pa", "K0", "e", "e_voxel",
                                            "eps_a", "sphere_sigma_zz_Pa", "sphere_sigma_rr_Pa", "particles"};
  if (breakage_) stage_columns.insert(stage_columns.end(), {"breakages", "d_min_m", "original_mass_broken_pct"});
  if (creep) stage_columns.push_back("creep_time_s");
  if (bonded) stage_columns.push_back("intact_bonds");
  HistoryWriter stages((dir / "stages.csv").string(), stage_columns);
  // Loading-stage points of the compression line (for the analysis at the end).
  auto record_stage = [&](double target, double creep_time) {
    const Measurements m = measure();
    std::vector<double> row_values = {static_cast<double>(stages.rows() + 1), static_cast<double>(sys.step_count()),
                                      sys.time(), target, m.sigma_v, m.sigma_top, m.sigma_bottom, m.sigma_h, m.K0,
                                      m.e, m.e_voxel, m.eps_a, m.sphere_zz, m.sphere_rr,
                                      static_cast<double>(sys.particles().grain_count())};
    std::string extra;
    if (breakage_) {
      row_values.insert(row_values.end(), {static_cast<double>(breakage_->total_breakages()),
                                           2.0 * sys.particles().min_grain_radius(),
                                           100.0 * breakage_->original_mass_broken() / rp.total_mass});
      extra = ", " + std::to_string(sys.particles().grain_count()) + " particles, " +
              std::to_string(breakage_->total_breakages()) + " breakages";
    }
    if (triaxial_ && !triaxial_->finished())
      extra += ", shear speed " + fmt(triaxial_->shear_speed()) + " m/s (inertial number " +
               fmt(dem::inertial_number(triaxial_->shear_speed() / triaxial_->reference_height(),
                                        dem::mean_grain_diameter(sys.particles()),
                                        dem::inertial_density(sys.particles()), prm_.triaxial.cell_pressure)) +
               " at sigma3)";
    if (creep) row_values.push_back(creep_time);
    if (bonded) {
      row_values.push_back(static_cast<double>(sys.bonds().size()));
      extra += ", " + std::to_string(sys.bonds().size()) + " intact bonds";
    }
    stages.add_row(row_values);
    stages.flush();
    const bool loading = std::isnan(creep_time) && (rp.line_target.empty() || target > rp.line_target.back());
    if (std::isfinite(creep_time)) {
      rp.creep_t.push_back(creep_time);
      rp.creep_e.push_back(m.e);
      extra += ", creep time " + fmt(creep_time) + " s";
    } else if (loading) {
      rp.line_target.push_back(target);
      rp.line_sigma.push_back(m.sigma_v);
      rp.line_e.push_back(m.e);
      // Packings at the grading stresses (grading curves, fractal dimension).
      for (const double gs : prm_.breakage.grading_stresses)
        if (breakage_ && std::abs(gs - target) <= 1e-9 * gs)
          dem::write_packing((dir / ("packing_" + fmt(gs / 1e6, 6) + "MPa.csv")).string(), sys.particles());
    }
    log.line("stage " + std::to_string(stages.rows()) + " at " + fmt(target) + " Pa reached: sigma_v = " +
             fmt(m.sigma_v) + " Pa, K0 = " + fmt(m.K0) + ", e = " + fmt(m.e, 5) + ", e_voxel = " +
             fmt(m.e_voxel, 5) + ", sphere sigma_zz = " + fmt(m.sphere_zz) + " Pa" + extra);
  };
  auto write_particles = [&] {
    std::vector<dem::io::ScalarField> fields;
    if (bonded_membrane_) {
      // 1 for the membrane's balls (ParaView: Threshold on it shows the grains or the membrane).
      const auto& p = sys.particles();
      fields.push_back({"membrane_ball", std::vector<double>(p.size(), 0.0)});
      for (std::size_t i = 0; i < p.size(); ++i) fields.back().values[i] = p.is_grain(i) ? 0.0 : 1.0;
    }
    dem::io::write_particles_vtu(particles_series.next_path(), sys.particles(), fields);
    particles_series.commit(sys.time());
    if (bonds_series) {
      dem::io::write_bonds_vtu(bonds_series->next_path(), sys.particles(), sys.bonds());
      bonds_series->commit(sys.time());
    }
    if (membrane_) membrane_->write_output(dir.string(), sys.time());
  };

  dem::StepLoop loop(step_phase_names());
  loop.attach("time_step", [&] {
    // The membrane's own limit changes slowly with its deformation and costs an element
    // eigenvalue bound per triangle: re-evaluated 20 times less often than the DEM step.
    if (membrane_ && ++rp.membrane_step_check % (20 * prm_.numerics.time_step_update_interval) == 0) limit_time_step();
    sys.update_time_step_if_due();
  });
  loop.attach("neighbour_search", [&] { sys.update_neighbours(); });
  loop.attach("contact_forces", [&] { sys.compute_forces(); });
  if (bonded) loop.attach("bond_forces", [&] { sys.compute_bond_forces(); });
  if (membrane_) {
    loop.attach("membrane_contact", [&] {
      try {
        membrane_->contact(sys.particles(), sys.time_step());
      } catch (const MembranePenetration& e) {
        throw RunFailure(std::string(e.what()) + " at step " + std::to_string(sys.step_count()) +
                         " (try a stiffer Membrane contact/normal stiffness or a smaller FE membrane/element size)");
      }
    });
    loop.attach("membrane_forces", [&] {
      membrane_->relieve_hoop_tension(sys.step_count(), sys.time());
      membrane_->forces(sys.time());
    });
  }
  if (bonded_membrane_) loop.attach("membrane_forces", [&] { bonded_membrane_->forces(); });
  loop.attach("integration", [&] { sys.integrate(); });
  if (membrane_) loop.attach("membrane_integration", [&] { membrane_->advance(sys.time_step()); });
  double stage_target = program_->target_stress();
  double stage_creep_time = nan;
  loop.attach("boundary_motion", [&] {
    stage_target = program_->target_stress();
    stage_creep_time = oedometer_ ? oedometer_->creep_time() : nan;
    program_->apply(sys);
    sys.move_walls();
  });
  // Breakage checks (DESIGN §3 "Breakage rounds"): the whole sample at once, every check
  // interval of simulated time (or when relaxed), and at the end of every oedometer stage,
  // which goes on until a check at equilibrium breaks nothing.
  HistoryWriter breakage_log((dir / "breakages.csv").string(),
                             {"time_s", "parent_id", "origin_id", "diameter_m", "q_Pa", "strength_Pa", "generation"});
  // Failed bonds, appended as they fail (the bond set keeps them in order).
  std::unique_ptr<HistoryWriter> bond_log;
  if (bonded)
    bond_log = std::make_unique<HistoryWriter>(
        (dir / "broken_bonds.csv").string(),
        std::vector<std::string>{"time_s", "grain_a", "grain_b", "failure", "normal_force_N", "shear_force_N",
                                 "sigma_max", "tau_max", "normal_strength", "shear_strength", "x_m", "y_m", "z_m"});
  auto log_failed_bonds = [&] {
    const auto& broken = sys.bonds().broken();
    for (; rp.bonds_logged < broken.size(); ++rp.bonds_logged) {
      const auto& bb = broken[rp.bonds_logged];
      const dem::Vec3 mid = 0.5 * (bb.xa + bb.xb);
      bond_log->add_row({bb.time, static_cast<double>(bb.bond.a), static_cast<double>(bb.bond.b),
                         static_cast<double>(bb.failure), bb.bond.normal_force, bb.bond.shear_force.norm(),
                         bb.bond.sigma_max, bb.bond.tau_max, bb.bond.properties.normal_strength,
                         bb.bond.properties.shear_strength, mid.x(), mid.y(), mid.z()});
    }
  };
  auto breakage_check = [&] {
    const double clock_time = creep && std::isfinite(rp.current_creep_time) ? rp.current_creep_time : sys.time();
    // Bonds first, then grains (reference study): a grain freed of its last bond may break in
    // the same round.
    std::size_t broken = bonded && !sys.bonds().real_time_checks ? sys.bonds().check(sys.particles(), clock_time) : 0;
    static const std::vector<dem::BoundaryContact> no_boundary_contacts;
    broken += breakage_->check(sys, clock_time, membrane_ ? membrane_->grain_contacts() : no_boundary_contacts);
    for (const auto& ev : breakage_->take_events())
      breakage_log.add_row({ev.time, static_cast<double>(ev.parent), static_cast<double>(ev.origin), ev.diameter,
                            ev.q, ev.strength, static_cast<double>(ev.generation)});
    rp.last_check_time = sys.time();
    rp.last_check_step = sys.step_count();
    if (broken > 0) rp.last_break_time = sys.time();
    return broken;
  };
  if (breakage_) {
    const bool relaxation = prm_.breakage.check_mode == "relaxation";
    loop.attach("breakage", [&, relaxation] {
      // The stage completed in this step is recorded first (output phase), as it stands.
      if (program_->stage_completed()) return;
      if (creep) {
        const double tc = oedometer_->creep_time();
        if (std::isfinite(tc) && tc != rp.current_creep_time) {
          // A new creep stage: strengths degrade to its time, checked at once.
          rp.current_creep_time = tc;
          breakage_->set_strength_factor(std::pow(prm_.creep.reference_time / tc, 1.0 / prm_.creep.exponent));
          rp.last_check_time = -std::numeric_limits<double>::infinity();
        }
      }
      // In relaxation mode the sample counts as relaxed only once the fragments of the last
      // breakages have been pushed apart: while their overlap is being released the forces on
      // them are not yet those of the new packing, however small the unbalanced force.
      const double since = sys.time() - rp.last_check_time;
      const bool due = relaxation ? sys.step_count() - rp.last_check_step >= prm_.breakage.minimum_check_steps &&
                                        (since >= prm_.breakage.check_interval ||
                                         (sys.unbalanced_force_ratio() <= prm_.breakage.relaxation_ratio &&
                                          !sys.overlap_release_running()))
                                  : since >= prm_.breakage.check_interval;
      if (due) breakage_check();
    });
    program_->set_equilibrium_gate([&, relaxation] {
      // A stage (or a strain increment of the triaxial shear) ends when a check at equilibrium
      // breaks nothing and the fragments of the last breakage have had a check interval to
      // relax (the reference study cycled 0.003 s between checks); in relaxation mode the
      // sample must also be below the ratio, with no fragments still being released.
      if (sys.time() - rp.last_break_time < prm_.breakage.check_interval) return false;
      if (relaxation &&
          (sys.unbalanced_force_ratio() > prm_.breakage.relaxation_ratio || sys.overlap_release_running()))
        return false;
      const auto t0 = clock::now();
      const bool none = breakage_check() == 0;
      loop.add_time("breakage", std::chrono::duration<double>(clock::now() - t0).count());
      return none;
    });
  }
  // Checkpoints (the guards run first: a bad state is never saved). The sections are read back
  // in the same order by load_model_state() and the resume branch below.
  auto flush_outputs = [&] {
    history.flush();
    if (stages.rows() > 0) stages.flush();
    if (breakage_) breakage_log.flush();
    if (bond_log) bond_log->flush();
  };
  double last_checkpoint_wall = elapsed();
  auto write_checkpoint = [&] {
    run_guards();
    flush_outputs();
    dem::StateWriter out;
    save_model_state(out);
    const double wall_before = rp.wall_before;
    rp.wall_before = elapsed();  // the run's wall time so far, continued by a resumed run
    rp.save(out);
    history.save(out);
    stages.save(out);
    breakage_log.save(out);
    if (bond_log) bond_log->save(out);
    particles_series.save(out);
    if (bonds_series) bonds_series->save(out);
    out.put(loop.timings());
    rp.wall_before = wall_before;
    try {
      dem::state_file::write(checkpoint_path.string(), out);
      last_checkpoint_step = sys.step_count();
      have_checkpoint = true;
    } catch (const dem::StateError& e) {
      // The run goes on (its state is in memory); the previous checkpoint is intact.
      log.line(std::string("warning: checkpoint not written: ") + e.what());
    }
    last_checkpoint_wall = elapsed();
  };
  if (prm_.numerics.guard_interval > 0)
    loop.attach("guards", [&] {
      if (sys.step_count() % prm_.numerics.guard_interval == 0) run_guards();
    });
  double last_progress = 0.0, last_flush = 0.0;
  loop.attach("output", [&] {
    const auto step = sys.step_count();
    if (program_->stage_completed()) record_stage(stage_target, stage_creep_time);
    if (bond_log) log_failed_bonds();
    if (step % prm_.output.history_interval == 0) record();
    if (prm_.output.particle_interval > 0 && step % prm_.output.particle_interval == 0)
      write_particles();
    const double now = elapsed();
    if (prm_.output.progress_interval > 0.0 && now - last_progress >= prm_.output.progress_interval) {
      last_progress = now;
      const double f = program_->progress();
      std::ostringstream s;
      s << "[" << std::fixed << std::setprecision(1) << std::setw(5) << 100.0 * f << " %] step "
        << step << ", " << program_->stage() << ", elapsed " << std::setprecision(0) << now
        << " s, left ";
      if (f > 1e-6)
        s << std::setprecision(0) << now * (1.0 - f) / f << " s";
      else
        s << "?";
      log.line(s.str());
    }
    if (now - last_flush >= prm_.output.history_flush_interval) {
      last_flush = now;
      history.flush();
      if (breakage_) breakage_log.flush();
      if (bond_log) bond_log->flush();
    }
    const bool checkpoint_by_steps =
        prm_.output.checkpoint_interval > 0 && step % prm_.output.checkpoint_interval == 0;
    const bool checkpoint_by_time =
        prm_.output.checkpoint_minutes > 0.0 && now - last_checkpoint_wall >= 60.0 * prm_.output.checkpoint_minutes;
    if (checkpoint_by_steps || checkpoint_by_time) {
      const auto t0 = clock::now();
      write_checkpoint();
      loop.add_time("output", std::chrono::duration<double>(clock::now() - t0).count());
    }
  });

  g_stop_signal = 0;
  auto old_int = std::signal(SIGINT, on_stop_signal);
  auto old_term = std::signal(SIGTERM, on_stop_signal);
  RunStatus status = RunStatus::completed;
  std::string failure;
  try {
    if (checkpoint) {
      rp.load(*checkpoint);
      history.load(*checkpoint);
      stages.load(*checkpoint);
      breakage_log.load(*checkpoint);
      if (bond_log) bond_log->load(*checkpoint);
      particles_series.load(*checkpoint);
      if (bonds_series) bonds_series->load(*checkpoint);
      loop.set_timings(checkpoint->get<std::vector<std::pair<double, std::uint64_t>>>());
      if (!checkpoint->at_end()) throw dem::StateError("checkpoint has data beyond its last section");
      checkpoint.reset();
      last_progress = last_flush = last_checkpoint_wall = elapsed();
      log.line("resumed at step " + std::to_string(sys.step_count()) + ", simulated time " + fmt(sys.time()) +
               " s, stage: " + program_->stage());
    } else {
      sys.compute_forces();  // contact state of the initial configuration
      sys.compute_bond_forces();
      record();
      write_particles();
    }
    while (!program_->finished()) {
      if (g_stop_signal != 0) {
        // Interrupted (SIGINT, SIGTERM): the state is saved, `demfe resume` continues from it.
        status = RunStatus::interrupted;
        write_checkpoint();
        log.line("interrupted at step " + std::to_string(sys.step_count()) + "; checkpoint written: demfe resume " +
                 dir.string() + " continues the run");
        break;
      }
      loop.step();
    }
    const auto t0 = clock::now();
    if (history.rows() == 0 ||
        history.last_row()[0] != static_cast<double>(sys.step_count()))
      record();
    write_particles();
    history.flush();
    if (breakage_) breakage_log.flush();
    if (bond_log) {
      log_failed_bonds();
      bond_log->flush();
      write_bond_strengths(dir.string());
      // Utilisation: the largest share of its strength an intact bond carries.
      double use = 0.0;
      for (const auto& bd : sys.bonds().bonds())
        use = std::max({use, bd.sigma_max / bd.properties.normal_strength, bd.tau_max / bd.properties.shear_strength});
      log.line("bonds: " + std::to_string(sys.bonds().size()) + " intact, " +
               std::to_string(sys.bonds().failed_count()) + " failed; the most loaded intact bond carries " +
               fmt(100.0 * use, 3) + " % of its strength");
    }
    if (prm_.output.export_packing) dem::write_packing((dir / "packing_final.csv").string(), sys.particles());
    if (breakage_) write_crushing_analysis(dir.string(), rp.line_sigma, rp.line_e, rp.creep_t, rp.creep_e, log);
    if (prm_.output.plots) make_plots(dir.string(), log);
    loop.add_time("output", std::chrono::duration<double>(clock::now() - t0).count());
  } catch (const std::exception& e) {
    failure = e.what();
    // The rows recorded so far passed the guards: they stay, for the diagnosis.
    try {
      flush_outputs();
    } catch (const std::exception& flush_error) {
      failure += std::string("; the history could not be written: ") + flush_error.what();
    }
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  program_->set_equilibrium_gate(nullptr);  // it refers to this function's state

  // Summary (also on failure, so a failed run says why).
  std::ostringstream js;
  js << std::setprecision(10);
  js << "{\n  \"scene\": " << json_string(options.scene_file) << ",\n";
  js << "  \"name\": " << json_string(dir.filename().string()) << ",\n";
  js << "  \"procedure\": " << json_string(prm_.scene.procedure) << ",\n";
  js << "  \"status\": "
     << json_string(!failure.empty() ? "failed" : status == RunStatus::completed ? "completed" : "interrupted")
     << ",\n";
  if (!failure.empty()) js << "  \"error\": " << json_string(failure) << ",\n";
  js << "  \"active_effects\": [";
  const auto eff = active_effect_names();
  for (std::size_t k = 0; k < eff.size(); ++k) js << (k ? ", " : "") << json_string(eff[k]);
  js << "],\n  \"steps\": " << sys.step_count() << ",\n  \"simulated_time_s\": " << sys.time()
     << ",\n  \"wall_s\": " << elapsed() << ",\n  \"neighbour_rebuilds\": " << sys.neighbour_rebuilds()
     << ",\n  \"phases_s\": {";
  for (std::size_t k = 0; k < loop.phases().size(); ++k) {
    const auto& ph = loop.phases()[k];
    js << (k ? ", " : "") << json_string(ph.name) << ": " << ph.seconds;
  }
  js << "},\n  \"final\": {";
  if (history.rows() > 0)
    for (std::size_t k = 0; k < history.columns().size(); ++k)
      js << (k ? ", " : "") << json_string(history.columns()[k]) << ": "
         << (std::isfinite(history.last_row()[k]) ? fmt(history.last_row()[k], 10) : std::string("null"));
  js << "}\n}\n";
  write_file_atomically((dir / "summary.json").string(), js.str());

  log.line("Time per phase [s]");
  for (const auto& ph : loop.phases()) log.line(row(ph.name, fmt(ph.seconds, 3)));
  if (!failure.empty()) {
    log.line("run failed at step " + std::to_string(sys.step_count()) + ": " + failure);
    throw RunFailure(failure);
  }
  const Measurements m = measure();
  log.line(std::string(status == RunStatus::completed ? "completed" : "interrupted") + ": " +
           std::to_string(sys.step_count()) + " steps, simulated " + fmt(sys.time()) + " s in " +
           fmt(elapsed(), 3) + " s wall; eps_a = " + fmt(m.eps_a) + ", sigma_v = " +
           fmt(m.sigma_v) + " Pa, e = " + fmt(m.e));
  return status;
}

}  // namespace demfe::coupling
