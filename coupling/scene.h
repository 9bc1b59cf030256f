// The scene builder (DESIGN §5 "Scene builder"): turns SceneParameters into a running model with
// only the effects the scene names, and runs it.
//
// A scene is assembled in this order: materials and contact law, walls of the container and the
// lateral boundary, the specimen, the load program, then the step loop whose phases receive hooks
// only from active effects. Impossible combinations and effects this build does not provide are
// refused with a SceneError (a user error, exit code 2), never ignored.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "coupling/bonded_ball_membrane.h"
#include "coupling/fe_membrane_boundary.h"
#include "dem/breakage.h"
#include "coupling/load_program.h"
#include "coupling/run_output.h"
#include "dem/specimen.h"
#include "coupling/scene_parameters.h"
#include "coupling/servo_cylinder.h"
#include "dem/step_loop.h"
#include "dem/system.h"

namespace demfe::coupling {

// An error in the scene a user wrote (bad combination, bad file): reported, exit code 2.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure while running (instability, I/O): reported, exit code 1.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The fixed phases of a step, in order (docs/architecture.md explains each).
const std::vector<std::string>& step_phase_names();

struct RunOptions {
  std::string output_directory;  // the run directory (created if missing)
  std::string resolved_parameters;  // text of scene.prm to store in the run directory
  std::string scene_file;
  std::string preset_file;  // accuracy preset applied over the scene (empty: none), for the log
  // Continue the run in output_directory from its checkpoint (demfe resume): the outputs go
  // on without gaps or duplicates; without a checkpoint the run starts again from the beginning.
  bool resume = false;
  // Resume with changed knobs (`demfe resume RUN_DIR --set ...`): the --set texts, for the log;
  // resolved_parameters then replaces scene.prm. Only Numerics and Output entries that do not
  // change the run's structure may change (checked by the command line).
  std::vector<std::string> resume_overrides;
};

enum class RunStatus { completed, interrupted };

class Scene {
 public:
  // scene_directory resolves relative file names given in the scene (packing file).
  Scene(const SceneParameters& parameters, const std::string& scene_directory);
  ~Scene();

  // Human-readable table of the active effects and of the derived numerical checks.
  std::vector<std::string> effects_table() const;
  std::vector<std::string> numerical_checks() const;
  std::vector<std::string> active_effect_names() const;

  // Runs the load program to its end (or until SIGINT/SIGTERM) writing the run directory.
  RunStatus run(const RunOptions& options);

  dem::System& system() { return *system_; }
  const dem::System& system() const { return *system_; }
  // The load program run() drives; bench/scene_loop_bench drives it with the bare kernel calls
  // to measure what the scene's loop adds.
  LoadProgram& program() { return *program_; }

 private:
  void build_container();
  void build_specimen(const std::string& scene_directory);
  void plan_radius_expansion(const std::string& scene_directory);
  void generate_by_radius_expansion(RunLog& log);
  void make_plots(const std::string& dir, RunLog& log) const;
  void write_crushing_analysis(const std::string& dir, const std::vector<double>& sigma,
                               const std::vector<double>& e, const std::vector<double>& creep_t,
                               const std::vector<double>& creep_e, RunLog& log) const;
  struct Measurements;
  Measurements measure() const;
  // Checkpoint sections of the model (scene geometry, system, breakage, program, membrane).
  void save_model_state(dem::StateWriter& out) const;
  void load_model_state(dem::StateReader& in);  // throws RunFailure when it does not fit
  void check_free_space(const std::string& dir) const;  // throws RunFailure naming the shortfall

  SceneParameters prm_;
  std::unique_ptr<dem::System> system_;
  std::unique_ptr<FeMembraneBoundary> membrane_;  // FE membrane lateral boundary, if named
  std::unique_ptr<ServoCylinderBoundary> servo_cylinder_;  // rigid cylinder servo-controlled to sigma3, if named
  std::unique_ptr<BondedBallMembrane> bonded_membrane_;   // bonded-ball membrane, if named
  LateralBoundary* lateral_ = nullptr;             // the triaxial test's lateral boundary (one of the three)
  TriaxialProgram* triaxial_ = nullptr;            // program_ when the procedure is triaxial
  OedometerProgram* oedometer_ = nullptr;          // program_ for the oedometer and creep
  std::unique_ptr<dem::BreakageModel> breakage_;   // grain crushing, if named
  std::unique_ptr<dem::BondRecipe> bond_recipe_;   // cementation bonds, if named
  void install_bonds(RunLog& log);
  void write_bond_strengths(const std::string& dir) const;
  std::vector<double> creep_times_;                // [s], creep procedure
  double membrane_contact_stiffness_ = 0.0;        // [N/m]
  double membrane_ball_stiffness_ = 0.0;           // bonded-ball membrane: ball normal stiffness [N/m]
  double membrane_bond_stiffness_ = 0.0;           // bonded-ball membrane: contact bond stiffness [N/m]
  double membrane_grain_diameter_ = 0.0;           // mean grain diameter d_mean [m]
  double membrane_penetration_number_ = 0.0;       // sigma3 d_mean / (E t) [-]
  std::unique_ptr<LoadProgram> program_;
  std::vector<double> planned_diameters_;  // radius expansion: sizes to create in run()
  dem::RadiusExpansionReport generation_report_;
  std::size_t bottom_wall_ = 0, top_wall_ = 1;
  bool has_cylinder_ = false;
  double area_ = 0.0;           // platen area pi R^2 [m^2]
  double initial_height_ = 0.0; // H_0 [m]
  double solid_volume_ = 0.0;   // [m^3]
  double voxel_cell_ = 0.0;     // voxel size for e_voxel, fixed by the initial d_min [m]
  double envelope_cell_ = 0.0;  // cell of the specimen envelope, d_min/12 of the initial grains [m]
};

}  // namespace demfe::coupling
