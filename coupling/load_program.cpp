#include "coupling/load_program.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dem/measurements.h"

namespace demfe::coupling {

double LoadProgram::target_stress() const { return std::numeric_limits<double>::quiet_NaN(); }

PlatenCompression::PlatenCompression(std::size_t top_wall, std::size_t bottom_wall, double speed,
                                     unsigned ramp_steps, unsigned settle_steps,
                                     double target_strain, double initial_height)
    : top_(top_wall), bottom_(bottom_wall), speed_(speed), ramp_steps_(ramp_steps),
      settle_steps_(settle_steps), target_strain_(target_strain), h0_(initial_height) {}

std::string PlatenCompression::description() const {
  std::ostringstream s;
  s << "platen compression: top platen to " << speed_ << " m/s over " << ramp_steps_
    << " steps";
  if (settle_steps_) s << " after " << settle_steps_ << " settling steps";
  s << ", until axial strain " << target_strain_;
  return s.str();
}

double PlatenCompression::axial_strain(const dem::System& system) const {
  const auto& w = system.walls().planes;
  return (h0_ - (w[top_].point.z() - w[bottom_].point.z())) / h0_;
}

void PlatenCompression::apply(dem::System& system) {
  auto& top = system.walls().planes[top_];
  strain_ = axial_strain(system);
  if (strain_ >= target_strain_) {
    finished_ = true;
    top.velocity.setZero();
    return;
  }
  if (settle_steps_ > 0 && steps_ == settle_steps_) {
    // End of settling: the top platen is placed on the highest grain and the axial strain is
    // measured from there (the settled height is H_0 of the compression).
    const auto& p = system.particles();
    double z_top = system.walls().planes[bottom_].point.z();
    for (std::size_t i = 0; i < p.size(); ++i) z_top = std::max(z_top, p.position[i].z() + p.radius[i]);
    top.point.z() = z_top;
    h0_ = z_top - system.walls().planes[bottom_].point.z();
  }
  double v = 0.0;
  if (steps_ >= settle_steps_) {
    const double ramp = ramp_steps_ == 0 ? 1.0
                                         : std::min(1.0, static_cast<double>(steps_ - settle_steps_ + 1) /
                                                             static_cast<double>(ramp_steps_));
    v = speed_ * ramp;
  }
  top.velocity = dem::Vec3(0.0, 0.0, -v);
  ++steps_;
}

double PlatenCompression::progress() const {
  const double compress = std::clamp(strain_ / target_strain_, 0.0, 1.0);
  if (settle_steps_ == 0) return compress;
  // Settling and compression count as halves of the program.
  const double settle = std::min(1.0, static_cast<double>(steps_) / settle_steps_);
  return 0.5 * settle + 0.5 * compress;
}

std::string PlatenCompression::stage() const {
  return steps_ < settle_steps_ ? "settle" : "compress";
}

OedometerProgram::OedometerProgram(std::size_t top_wall, std::size_t bottom_wall, double area,
                                   double height, const OedometerSettings& settings,
                                   const dem::ServoController& servo)
    : top_(top_wall), bottom_(bottom_wall), area_(area), h0_(height), settings_(settings), servo_(servo) {
  const double inc = settings_.stress_increment, top = settings_.maximum_stress;
  if (!(inc > 0.0) || !(top >= inc))
    throw std::invalid_argument("oedometer: need 0 < stress increment <= maximum stress");
  for (int k = 1; k * inc < top * (1.0 - 1e-12); ++k) targets_.push_back(k * inc);
  targets_.push_back(top);
  if (settings_.unloading_stress >= 0.0)
    for (double t = top - inc; t > settings_.unloading_stress + 1e-12 * inc; t -= inc) targets_.push_back(t);
  if (settings_.unloading_stress >= 0.0 && settings_.unloading_stress < top)
    targets_.push_back(settings_.unloading_stress);
  if (!settings_.creep_times.empty() && settings_.unloading_stress >= 0.0)
    throw std::invalid_argument("oedometer: creep stages need the loading to end at the maximum stress (no unloading)");
  creep_begin_ = targets_.size();
  for (std::size_t k = 0; k < settings_.creep_times.size(); ++k) targets_.push_back(top);
}

double OedometerProgram::creep_time() const {
  if (stage_ < creep_begin_ || stage_ >= targets_.size()) return std::numeric_limits<double>::quiet_NaN();
  return settings_.creep_times[stage_ - creep_begin_];
}

std::string OedometerProgram::description() const {
  std::ostringstream s;
  s << "oedometer: " << creep_begin_ << " stages of " << settings_.stress_increment
    << " Pa to " << settings_.maximum_stress << " Pa";
  if (settings_.unloading_stress >= 0.0) s << ", unloading to " << settings_.unloading_stress << " Pa";
  if (!settings_.creep_times.empty())
    s << ", then " << settings_.creep_times.size() << " creep stages to t = " << settings_.creep_times.back() << " s";
  s << "; servo speed <= " << servo_.max_speed << " m/s, tolerance " << settings_.tolerance << ", hold "
    << settings_.hold_steps << " steps";
  return s.str();
}

void OedometerProgram::apply(dem::System& system) {
  completed_ = false;
  auto& top = system.walls().planes[top_];
  if (finished()) {
    top.velocity.setZero();
    return;
  }
  const auto& bottom = system.walls().planes[bottom_];
  // Stresses the particles exert on the platens, compression positive.
  const double sigma_top = top.force.dot(-top.normal) / area_;
  const double sigma_bottom = bottom.force.dot(-bottom.normal) / area_;
  const double target = targets_[stage_];
  servo_.target_stress = target;
  const double v = servo_.update(sigma_top, area_, top.stiffness, system.time_step());
  top.velocity = v * top.normal;
  // The stage band and the overshoot limit are fractions of the target, or of the increment
  // when the target is smaller (unloading towards zero).
  const double scale = std::max(target, settings_.stress_increment);
  const double band = settings_.tolerance * scale;
  const bool within = std::abs(sigma_top - target) <= band && std::abs(sigma_bottom - target) <= band;
  check_overshoot(target, scale, sigma_top, sigma_bottom);
  if (equilibrium_reached(hold_, within, settings_.hold_steps)) {
    completed_ = true;
    ++stage_;
    steps_in_stage_ = 0;
    overshoot_steps_ = 0;
    return;
  }
  if (++steps_in_stage_ > settings_.max_steps_per_stage) {
    std::ostringstream s;
    s << "oedometer stage " << stage_ + 1 << " (target " << target << " Pa) did not reach equilibrium in "
      << settings_.max_steps_per_stage << " steps (sigma_top " << sigma_top << " Pa, sigma_bottom "
      << sigma_bottom << " Pa); raise Oedometer/max steps per stage or Oedometer/stress tolerance";
    throw std::runtime_error(s.str());
  }
}

void OedometerProgram::check_overshoot(double target, double scale, double sigma_top, double sigma_bottom) {
  const double limit = settings_.overshoot_limit;
  if (!(limit > 0.0)) return;
  overshoot_steps_ = std::max(sigma_top, sigma_bottom) > limit * scale ? overshoot_steps_ + 1 : 0;
  if (overshoot_steps_ < settings_.hold_steps) return;
  std::ostringstream s;
  s << "oedometer stage " << stage_ + 1 << " (target " << target << " Pa): the platen stress has stayed above "
    << limit << " times " << scale << " Pa (Oedometer/stress overshoot limit) for " << overshoot_steps_
    << " steps (sigma_top " << sigma_top << " Pa, sigma_bottom " << sigma_bottom
    << " Pa): the stage is not quasi-static -- either a platen too fast to stop on a stiff specimen (lower "
       "Oedometer/max platen speed or raise Oedometer/max platen acceleration), or a specimen swelling faster than "
       "the platen may retreat while released fragments break their neighbours, a breakage cascade (raise "
       "Oedometer/max platen speed, lower Numerics/density scaling step)";
  throw std::runtime_error(s.str());
}

double OedometerProgram::progress() const {
  return static_cast<double>(stage_) / static_cast<double>(targets_.size());
}

std::string OedometerProgram::stage() const {
  if (finished()) return "done";
  std::ostringstream s;
  if (stage_ >= creep_begin_) {
    s << "creep " << stage_ - creep_begin_ + 1 << "/" << targets_.size() - creep_begin_ << " at t = "
      << creep_time() << " s";
    return s.str();
  }
  const bool unloading = stage_ > 0 && targets_[stage_] < targets_[stage_ - 1];
  s << (unloading ? "unload " : "load ") << stage_ + 1 << "/" << targets_.size() << " to "
    << targets_[stage_] << " Pa";
  return s.str();
}

double OedometerProgram::target_stress() const {
  return finished() ? std::numeric_limits<double>::quiet_NaN() : targets_[stage_];
}

TriaxialProgram::TriaxialProgram(std::size_t top_wall, std::size_t bottom_wall, double area, double height,
                                 const TriaxialSettings& settings, const dem::ServoController& servo,
                                 LateralBoundary& boundary)
    : top_(top_wall), bottom_(bottom_wall), area_(area), h_ref_(height), settings_(settings),
      servo_(servo), boundary_(boundary) {
  boundary_.set_cell_pressure([this](double) { return pressure_; });
}

std::string TriaxialProgram::description() const {
  std::ostringstream s;
  s << "triaxial: consolidation to sigma3 = " << settings_.cell_pressure << " Pa (pressure ramp "
    << settings_.pressure_ramp_steps << " steps, tolerance " << settings_.tolerance << ")";
  if (settings_.consolidation_only)
    s << ", no shear";
  else if (settings_.shear_mode == ShearMode::strain_increments)
    s << ", shear by strain increments of " << settings_.strain_increment << " (platen speed <= "
      << settings_.shear_speed << " m/s; each rests until the unbalanced-force ratio <= "
      << settings_.increment_relaxation_ratio << " for " << settings_.increment_hold_steps
      << " steps) to axial strain " << settings_.target_strain;
  else
    s << ", shear at " << settings_.shear_speed << " m/s (ramp " << settings_.shear_ramp_steps
      << " steps) to axial strain " << settings_.target_strain;
  if (!settings_.consolidation_only && settings_.shear_mode == ShearMode::platen_speed &&
      settings_.max_shear_inertial_number > 0.0)
    s << ", speed lowered to keep the inertial number <= " << settings_.max_shear_inertial_number;
  return s.str();
}

double TriaxialProgram::quasi_static_speed(double inertial_number, double h, double d, double rho, double p) {
  return inertial_number * h * std::sqrt(p / rho) / d;
}

void TriaxialProgram::apply(dem::System& system) {
  completed_ = false;
  auto& top = system.walls().planes[top_];
  const auto& bottom = system.walls().planes[bottom_];
  const double height = top.point.z() - bottom.point.z();
  if (!consolidated_) {
    ++steps_;
    const double ramp = settings_.pressure_ramp_steps == 0
                            ? 1.0
                            : std::min(1.0, static_cast<double>(steps_) / settings_.pressure_ramp_steps);
    pressure_ = ramp * settings_.cell_pressure;
    const double sigma_top = top.force.dot(-top.normal) / area_;
    const double sigma_bottom = bottom.force.dot(-bottom.normal) / area_;
    // The servo drives the top platen so that the mean platen stress sigma_v = (sigma_top +
    // sigma_bottom)/2 -- the sigma1 of the measurements -- reaches the cell pressure. The two
    // platens differ by the axial load the membrane puts on the grains (its contacts on the
    // draped sleeve are not radial), a few percent in a small specimen; a servo on the top
    // platen alone would leave the bottom one outside the tolerance for good.
    const double sigma_v = 0.5 * (sigma_top + sigma_bottom);
    servo_.target_stress = pressure_;
    const double v = servo_.update(sigma_v, area_, top.stiffness, system.time_step());
    top.velocity = v * top.normal;
    const double band = settings_.tolerance * settings_.cell_pressure;
    const double s3 = boundary_.measured_radial_stress(height);
    const bool within =
        ramp == 1.0 && std::abs(sigma_v - pressure_) <= band && std::abs(s3 - pressure_) <= band;
    if (equilibrium_reached(hold_, within, settings_.hold_steps)) {
      consolidated_ = true;
      completed_ = true;
      h_ref_ = height;
      v_ref_ = boundary_.volume();
      top.velocity.setZero();
      // The cap on the inertial number is taken at the cell pressure, the mean stress as the
      // shear starts; p grows towards the peak, so I stays below the cap through the shear.
      // Strain increments are left alone: the sample rests after each, and the relaxation
      // ratio, not the speed of the move, says how quasi-static that shear is.
      shear_speed_ = settings_.shear_speed;
      const double d = dem::mean_grain_diameter(system.particles()), rho = dem::inertial_density(system.particles());
      if (settings_.shear_mode == ShearMode::platen_speed && settings_.max_shear_inertial_number > 0.0 && d > 0.0 &&
          rho > 0.0)
        shear_speed_ = std::min(shear_speed_, quasi_static_speed(settings_.max_shear_inertial_number, height, d, rho,
                                                                 settings_.cell_pressure));
      if (settings_.consolidation_only)
        finished_ = true;
      else
        boundary_.begin_shear();
    } else if (steps_ > settings_.max_consolidation_steps) {
      std::ostringstream m;
      m << "triaxial consolidation did not reach sigma3 = " << settings_.cell_pressure << " Pa within "
        << settings_.max_consolidation_steps << " steps (sigma_top " << sigma_top << " Pa, sigma_bottom "
        << sigma_bottom << " Pa, lateral boundary " << s3 << " Pa); raise Triaxial/max consolidation steps or "
        << "Triaxial/tolerance";
      throw std::runtime_error(m.str());
    }
  } else if (!finished_) {
    ++shear_steps_;
    strain_ = (h_ref_ - height) / h_ref_;
    check_sigma3_in_shear(height);
    if (settings_.shear_mode == ShearMode::strain_increments) {
      shear_by_increments(system, top, height);
    } else if (strain_ >= settings_.target_strain) {
      finished_ = true;
      top.velocity.setZero();
    } else {
      const double ramp = settings_.shear_ramp_steps == 0
                              ? 1.0
                              : std::min(1.0, static_cast<double>(shear_steps_) / settings_.shear_ramp_steps);
      top.velocity = dem::Vec3(0.0, 0.0, -ramp * shear_speed_);
    }
  }
  boundary_.follow_platens(bottom.velocity.z(), top.velocity.z());
}

void TriaxialProgram::check_sigma3_in_shear(double height) {
  const double tolerance = settings_.shear_sigma3_tolerance;
  if (!(tolerance > 0.0) || shear_steps_ % kSigma3CheckInterval != 0) return;
  const double s3 = boundary_.measured_radial_stress(height);
  const double off = (s3 - settings_.cell_pressure) / settings_.cell_pressure;
  sigma3_misses_ = std::abs(off) > tolerance ? sigma3_misses_ + 1 : 0;
  if (sigma3_misses_ < kSigma3ChecksToFail) return;
  std::ostringstream m;
  m << "triaxial shear at axial strain " << strain_ << ": the lateral boundary holds sigma3 = " << s3 << " Pa, "
    << 100.0 * off << " % off the cell pressure " << settings_.cell_pressure << " Pa, for "
    << kSigma3ChecksToFail * kSigma3CheckInterval << " steps (Triaxial/shear sigma3 tolerance = " << tolerance
    << "): " << boundary_.sigma3_remedy() << " (shear speed " << shear_speed_ << " m/s)";
  throw std::runtime_error(m.str());
}

void TriaxialProgram::shear_by_increments(dem::System& system, dem::PlaneWall& top, double height) {
  const double increment = settings_.strain_increment, target = settings_.target_strain;
  // Increments to the target strain; the last one is cut short at the target.
  const auto count = static_cast<std::uint64_t>(std::ceil(target / increment * (1.0 - 1e-12)));
  const double eps_goal = std::min(target, static_cast<double>(increments_done_ + 1) * increment);
  const double remaining = height - h_ref_ * (1.0 - eps_goal);  // platen travel still to go [m]
  const double dt = system.time_step();
  ++increment_steps_;
  // The platen stops within round-off of the goal height (1e-9 of the height: picometres).
  if (remaining > 1e-9 * h_ref_) {
    const double v = increment_platen_speed(remaining, std::max(0.0, -top.velocity.z()), shear_speed_,
                                            servo_.max_acceleration, dt);
    top.velocity = dem::Vec3(0.0, 0.0, -v);
    hold_ = 0;
  } else {
    top.velocity.setZero();
    const bool at_rest = system.unbalanced_force_ratio() <= settings_.increment_relaxation_ratio;
    if (equilibrium_reached(hold_, at_rest, settings_.increment_hold_steps)) {
      increment_steps_ = 0;
      if (++increments_done_ >= count) finished_ = true;
      return;
    }
  }
  if (increment_steps_ > settings_.max_steps_per_increment) {
    std::ostringstream m;
    m << "triaxial strain increment " << increments_done_ + 1 << " of " << count << " did not reach equilibrium in "
      << settings_.max_steps_per_increment << " steps (unbalanced-force ratio " << system.unbalanced_force_ratio()
      << ", wanted <= " << settings_.increment_relaxation_ratio << " for " << settings_.increment_hold_steps
      << " steps); raise Triaxial/increment relaxation ratio or Triaxial/max steps per increment";
    throw std::runtime_error(m.str());
  }
}

double increment_platen_speed(double remaining, double speed, double max_speed, double max_acceleration,
                              double dt) {
  if (!(remaining > 0.0)) return 0.0;
  return std::min({max_speed, speed + max_acceleration * dt, std::sqrt(2.0 * max_acceleration * remaining),
                   remaining / dt});
}

ShearMode shear_mode_from_string(const std::string& name) {
  if (name == "platen speed") return ShearMode::platen_speed;
  if (name == "strain increments") return ShearMode::strain_increments;
  throw std::invalid_argument("shear mode '" + name + "': expected 'platen speed' or 'strain increments'");
}

double TriaxialProgram::progress() const {
  if (settings_.consolidation_only) return consolidated_ ? 1.0 : 0.0;
  if (!consolidated_) return 0.0;
  return std::clamp(strain_ / settings_.target_strain, 0.0, 1.0);
}


void PlatenCompression::save(dem::StateWriter& out) const {
  out.section("platen compression");
  out.put(h0_);
  out.put(steps_);
  out.put(strain_);
  out.put(finished_);
}

void PlatenCompression::load(dem::StateReader& in) {
  in.section("platen compression");
  in.get(h0_);
  in.get(steps_);
  in.get(strain_);
  in.get(finished_);
}

void OedometerProgram::save(dem::StateWriter& out) const {
  out.section("oedometer program");
  out.put(servo_);
  out.put<std::uint64_t>(stage_);
  out.put(hold_);
  out.put(steps_in_stage_);
  out.put(completed_);
}

void OedometerProgram::load(dem::StateReader& in) {
  in.section("oedometer program");
  in.get(servo_);
  stage_ = in.get<std::uint64_t>();
  in.get(hold_);
  in.get(steps_in_stage_);
  in.get(completed_);
  if (stage_ > targets_.size()) throw dem::StateError("checkpoint oedometer stage beyond the scene's stages");
}

void TriaxialProgram::save(dem::StateWriter& out) const {
  out.section("triaxial program");
  out.put(servo_);
  out.put(h_ref_);
  out.put(v_ref_);
  out.put(steps_);
  out.put(shear_steps_);
  out.put(hold_);
  out.put(pressure_);
  out.put(strain_);
  out.put(shear_speed_);
  out.put(consolidated_);
  out.put(finished_);
  out.put(completed_);
  out.put(increments_done_);
  out.put(increment_steps_);
  out.put(sigma3_misses_);
}

void TriaxialProgram::load(dem::StateReader& in) {
  in.section("triaxial program");
  in.get(servo_);
  in.get(h_ref_);
  in.get(v_ref_);
  in.get(steps_);
  in.get(shear_steps_);
  in.get(hold_);
  in.get(pressure_);
  in.get(strain_);
  in.get(shear_speed_);
  in.get(consolidated_);
  in.get(finished_);
  in.get(completed_);
  in.get(increments_done_);
  in.get(increment_steps_);
  in.get(sigma3_misses_);
}
}  // namespace demfe::coupling
