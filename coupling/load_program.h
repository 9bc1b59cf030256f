// Load programs drive the boundaries of a scene through the stages of a laboratory test
// (DESIGN §6). One is active per scene; it runs in the "boundary_motion" phase of every step.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/servo.h"
#include "dem/state_archive.h"
#include "dem/system.h"

namespace demfe::coupling {

class LoadProgram {
 public:
  virtual ~LoadProgram() = default;
  virtual std::string description() const = 0;
  // Sets wall velocities (or servo targets) for the coming step.
  virtual void apply(dem::System& system) = 0;
  virtual bool finished() const = 0;
  // Fraction of the program done, 0..1 (for the progress line).
  virtual double progress() const = 0;
  // Current stage name, for the log and history.
  virtual std::string stage() const = 0;
  // Height H_0 the axial strain is measured from [m].
  virtual double reference_height() const = 0;
  // Target stress of the current stage [Pa] (NaN when the program has none).
  virtual double target_stress() const;
  // True in the step in which a stage reached equilibrium (the scene records the point).
  virtual bool stage_completed() const { return false; }
  // Checkpoint of the program's progress (stage, counters, servo state).
  virtual void save(dem::StateWriter& out) const = 0;
  virtual void load(dem::StateReader& in) = 0;
  // Called when a stage (or a strain increment) has reached equilibrium: returning false keeps
  // it going (breakage: grains broke in the check at equilibrium, so cycle on until none does).
  // Programs without equilibrium stages never call it.
  void set_equilibrium_gate(std::function<bool()> gate) { gate_ = std::move(gate); }

 protected:
  // Counts consecutive steps `within` the stage's equilibrium band in `hold`; true in the step
  // the count reaches `hold_steps` and the gate (if any) lets the stage end. Reaching the count
  // restarts it either way: a stage the gate keeps going must hold again after what it changed.
  bool equilibrium_reached(unsigned& hold, bool within, unsigned hold_steps) const {
    hold = within ? hold + 1 : 0;
    if (hold < hold_steps) return false;
    hold = 0;
    return !gate_ || gate_();
  }

 private:
  std::function<bool()> gate_;
};

// The top platen (plane wall `top_wall`) moves down with a speed that ramps linearly from zero
// to `speed` over `ramp_steps` steps, after `settle_steps` steps at rest, until the axial strain
// (H_0 - H)/H_0 reaches `target_strain`; H is the distance between the platens. With settling,
// the top platen is then placed on the highest grain and H_0 is the settled height.
class PlatenCompression : public LoadProgram {
 public:
  PlatenCompression(std::size_t top_wall, std::size_t bottom_wall, double speed,
                    unsigned ramp_steps, unsigned settle_steps, double target_strain,
                    double initial_height);
  std::string description() const override;
  void apply(dem::System& system) override;
  bool finished() const override { return finished_; }
  double progress() const override;
  std::string stage() const override;
  double axial_strain(const dem::System& system) const;
  double reference_height() const override { return h0_; }
  void save(dem::StateWriter& out) const override;
  void load(dem::StateReader& in) override;

 private:
  std::size_t top_, bottom_;
  double speed_;
  unsigned ramp_steps_, settle_steps_;
  double target_strain_, h0_;
  unsigned long steps_ = 0;
  double strain_ = 0.0;
  bool finished_ = false;
};

// One-dimensional compression (DESIGN §6 "Oedometer"): the top platen (plane wall `top_wall`)
// is servo-controlled to a sequence of vertical stress targets -- increments up to the maximum,
// then optionally the same increments down to the unloading stress. A stage is complete when
// the top and bottom platen stresses have both stayed within tolerance * max(target, increment)
// of the target for `hold_steps` consecutive steps (equilibrium).
//
// A platen stress above overshoot_limit * max(target, increment) for `hold_steps` consecutive
// steps stops the run: such a stage is not quasi-static. Two causes are known (docs/robustness.md):
// a platen that cannot stop in time on a stiff specimen (0.1 m/s braked at 100 m/s^2 travels
// 50 um, 0.7 % of a 7 mm specimen), and a crushing specimen whose fragments, released after a
// check, swell it faster than the platen may retreat at its speed cap: the stress this builds
// breaks more grains at the next check, until the sample grinds itself to dust without
// compacting. The servo's own overshoot after a breakage avalanche on oedometer_silica.prm stays
// below 1.9 times the target (28 runs, history rows).
struct OedometerSettings {
  double stress_increment = 1e6;  // [Pa]
  double maximum_stress = 30e6;   // [Pa]
  double unloading_stress = -1.0; // [Pa], < 0: no unloading
  // Creep (DESIGN §3): after the loading stages, one more stage at the maximum stress for each
  // creep time [s]; the scene degrades strengths to each time as its stage begins.
  std::vector<double> creep_times;
  double tolerance = 0.01;        // [-]
  unsigned hold_steps = 200;
  unsigned long max_steps_per_stage = 2000000;
  double overshoot_limit = 3.0;   // [-], 0: no limit
};

class OedometerProgram : public LoadProgram {
 public:
  OedometerProgram(std::size_t top_wall, std::size_t bottom_wall, double area, double height,
                   const OedometerSettings& settings, const dem::ServoController& servo);
  std::string description() const override;
  void apply(dem::System& system) override;
  bool finished() const override { return stage_ >= targets_.size(); }
  double progress() const override;
  std::string stage() const override;
  double reference_height() const override { return h0_; }
  double target_stress() const override;
  bool stage_completed() const override { return completed_; }
  void save(dem::StateWriter& out) const override;
  void load(dem::StateReader& in) override;
  const std::vector<double>& targets() const { return targets_; }
  // Creep time of the current stage [s], NaN outside the creep stages.
  double creep_time() const;

 private:
  std::size_t top_, bottom_;
  double area_, h0_;
  OedometerSettings settings_;
  dem::ServoController servo_;
  std::vector<double> targets_;
  std::size_t creep_begin_ = 0;  // index of the first creep stage
  std::size_t stage_ = 0;
  unsigned hold_ = 0;
  unsigned long steps_in_stage_ = 0;
  // Consecutive steps above the overshoot limit; not checkpointed: a resume counts afresh.
  unsigned overshoot_steps_ = 0;
  bool completed_ = false;
  // Stops the run when a platen stress has stayed above overshoot_limit * scale for hold_steps.
  void check_overshoot(double target, double scale, double sigma_top, double sigma_bottom);
};

// Triaxial test (DESIGN §6): isotropic consolidation to the cell pressure sigma3 -- the lateral
// boundary's pressure ramps up over `pressure_ramp_steps` while the top platen is servo-controlled
// so that the mean platen stress reaches sigma3 (the cell pressure on the top cap) -- until the
// mean platen stress and the radial stress measured on the lateral boundary are both within tolerance *
// sigma3 for `hold_steps` steps (and the equilibrium gate passes); then shear by the top platen
// moving down, bottom platen fixed, until the axial strain (from the consolidated height)
// reaches the target. Shear modes:
//  - platen speed: the speed ramps up to `shear_speed` over `shear_ramp_steps` and stays;
//  - strain increments (the reference study's crushable tests): the platen moves the height
//    down by `strain_increment` of the consolidated height -- accelerating at most at the
//    servo's max acceleration, at most at `shear_speed`, decelerating to stop on the target --
//    and rests until the unbalanced-force ratio has stayed at or below
//    `increment_relaxation_ratio` for `increment_hold_steps` steps and the equilibrium gate
//    passes (breakage rounds), then the next increment starts.
// The lateral boundary follows the platens (the membrane's end rings move with them).
enum class ShearMode { platen_speed, strain_increments };

// Platen speed [m/s] for the coming step of a move that has `remaining` [m] still to go, at
// current speed `speed`: the speed rises by at most max_acceleration dt per step, stays at or
// below max_speed and sqrt(2 max_acceleration remaining) (so the platen can still stop on the
// goal at that deceleration) and below remaining/dt (it never passes the goal in one step).
// The move takes 2 sqrt(s/a) for s < v^2/a, else s/v + v/a, plus a few steps of round-off.
double increment_platen_speed(double remaining, double speed, double max_speed, double max_acceleration,
                              double dt);
ShearMode shear_mode_from_string(const std::string& name);  // throws std::invalid_argument

struct TriaxialSettings {
  double cell_pressure = 1e6;  // sigma3 [Pa]
  unsigned pressure_ramp_steps = 20000;
  double tolerance = 0.02;     // [-]
  unsigned hold_steps = 500;
  unsigned long max_consolidation_steps = 3000000;
  // In shear, sigma3 on the lateral boundary further than this fraction from the cell pressure
  // at kSigma3ChecksToFail checks in a row stops the run (0: no check) [-].
  double shear_sigma3_tolerance = 0.25;
  double shear_speed = 0.05;   // [m/s]
  // > 0: the shear speed is lowered, where needed, so that the inertial number of the shear at
  // the cell pressure stays at or below this (TriaxialProgram::quasi_static_speed) [-].
  double max_shear_inertial_number = 0.0;
  unsigned shear_ramp_steps = 100000;
  double target_strain = 0.2;  // [-]
  bool consolidation_only = false;
  ShearMode shear_mode = ShearMode::platen_speed;
  double strain_increment = 1e-4;            // [-]
  double increment_relaxation_ratio = 0.01;  // [-]
  unsigned increment_hold_steps = 20;
  unsigned long max_steps_per_increment = 1000000;
};

// What holds a triaxial specimen laterally at the cell pressure (Container/lateral boundary):
// the FE membrane (coupling/fe_membrane_boundary.h) or the rigid cylinder servo-controlled to
// sigma3 (coupling/servo_cylinder.h). The triaxial program drives it and reads it through this
// interface, so that the procedure and its measurements are the same for every boundary.
class LateralBoundary {
 public:
  virtual ~LateralBoundary() = default;
  // The cell pressure sigma3(t) [Pa] the boundary applies from now on.
  virtual void set_cell_pressure(std::function<double(double)> pressure_of_time) = 0;
  // Called once per step after the platens' velocities are set [m/s] (the membrane's rings
  // follow them; the servo cylinder sets its radial speed for the coming step).
  virtual void follow_platens(double bottom_velocity_z, double top_velocity_z) = 0;
  // Called once, at the step consolidation ends and shear begins (the FE membrane's axial
  // motion becomes affine from there).
  virtual void begin_shear() {}
  // Specimen volume enclosed by the boundary between the platens [m^3].
  virtual double volume() const = 0;
  // Radial stress the grains exert on the boundary over its current lateral area [Pa].
  virtual double measured_radial_stress(double height) const = 0;
  // What lets the boundary hold sigma3 again when it has lost it in shear (the end of the
  // error message of TriaxialProgram's sigma3 check).
  virtual std::string sigma3_remedy() const { return "lower Triaxial/shear speed"; }
};

class TriaxialProgram : public LoadProgram {
 public:
  TriaxialProgram(std::size_t top_wall, std::size_t bottom_wall, double area, double height,
                  const TriaxialSettings& settings, const dem::ServoController& servo,
                  LateralBoundary& boundary);
  std::string description() const override;
  void apply(dem::System& system) override;
  bool finished() const override { return finished_; }
  double progress() const override;
  std::string stage() const override { return consolidated_ ? "shear" : "consolidation"; }
  double reference_height() const override { return h_ref_; }
  double target_stress() const override { return settings_.cell_pressure; }
  bool stage_completed() const override { return completed_; }
  void save(dem::StateWriter& out) const override;
  void load(dem::StateReader& in) override;
  // Applied cell pressure at the current step [Pa].
  double applied_pressure() const { return pressure_; }
  bool consolidated() const { return consolidated_; }
  // Strain increments completed so far (strain-increment shear) [-].
  std::uint64_t increments_done() const { return increments_done_; }
  // Membrane volume at the end of consolidation (reference of eps_v) [m^3].
  double reference_volume() const { return v_ref_; }
  // Platen speed of the shear, fixed at the end of consolidation: the shear speed, lowered to
  // quasi_static_speed where that is smaller [m/s]; 0 before.
  double shear_speed() const { return shear_speed_; }
  // Platen speed [m/s] at which a specimen of height h [m] shears at the inertial number
  // `inertial_number` under the mean stress p [Pa], for grains of mean diameter d [m] and
  // inertial density rho [kg/m^3]: from I = (v/h) d sqrt(rho/p), v = I h sqrt(p/rho) / d.
  static double quasi_static_speed(double inertial_number, double h, double d, double rho, double p);

 private:
  std::size_t top_, bottom_;
  double area_, h_ref_, v_ref_ = 0.0;
  TriaxialSettings settings_;
  dem::ServoController servo_;
  LateralBoundary& boundary_;
  // In shear, every kSigma3CheckInterval steps: stops the run when sigma3 on the boundary has
  // been outside shear_sigma3_tolerance at kSigma3ChecksToFail checks in a row. 10000 steps:
  // a brittle failure in a small cemented specimen swings sigma3 by -45 % and +41 % for about
  // 5000 steps before the servo cylinder catches it (tests/app/triaxial_cemented_short.prm at
  // 0.9 % strain); a boundary that no longer holds sigma3 stays off for good.
  void check_sigma3_in_shear(double height);
  static constexpr unsigned kSigma3CheckInterval = 100, kSigma3ChecksToFail = 100;
  unsigned sigma3_misses_ = 0;
  // Strain-increment shear: platen-at-rest steps within the ratio, steps in this increment.
  void shear_by_increments(dem::System& system, dem::PlaneWall& top, double height);
  std::uint64_t increments_done_ = 0, increment_steps_ = 0;
  unsigned long steps_ = 0, shear_steps_ = 0;
  unsigned hold_ = 0;
  double pressure_ = 0.0, strain_ = 0.0, shear_speed_ = 0.0;
  bool consolidated_ = false, finished_ = false, completed_ = false;
};

}  // namespace demfe::coupling
