// Stability guards (issue "Robustness"; docs/robustness.md): cheap checks of the kernel state
// that stop a run within a few steps of going wrong, naming the step, what happened, where, and
// the knob that most likely cures it, before a bad state is written to a checkpoint.
//
//   non-finite       a position, velocity or spin is NaN or infinite
//   runaway motion   a particle travels more than max_step_travel of its radius in one step,
//                    |v| dt / r > max_step_travel: kinetic energy running away (an unstable
//                    step), far beyond anything a quasi-static test does (|v| dt / r ~ 1e-6)
//   deep overlap     two grains (or a grain and a wall) overlap by more than max_overlap of the
//                    smaller radius, U / min(r_i, r_j) > max_overlap: contacts too soft for the
//                    load, or grains pushed through each other. Pieces of one original grain
//                    (same origin, a generation above 0) start inside it by design, and pairs
//                    whose overlap is being released (System::release_overlap) shrink it on
//                    purpose: both are skipped. So is a grain whose octahedral shear stress
//                    from its contacts exceeds its strength as the breakage model applies it
//                    (GuardLimits::strength_factor times the drawn one): it breaks at the next
//                    check, and its overlap until then is the law's answer to its load. So is
//                    a grain held in balance, |F_net + m g| < 0.5 |F_c| for the contact's force
//                    F_c: it carries the load statically (dust between large grains), while
//                    grains driven into each other are out of balance (|F_net| = |F_c| at the
//                    deepest point of an impact).
//   escaped          a particle centre lies beyond a platen or outside the rigid cylinder by more
//                    than its radius: it left the container
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "dem/system.h"

namespace demfe::dem {

struct GuardLimits {
  double max_step_travel = 0.1;  // |v| dt / r [-]
  double max_overlap = 0.5;      // U / min(r) [-]
  // The factor the breakage model applies to every drawn strength when it checks a grain
  // (creep lowers it as (t_0/t)^(1/n)); a grain is over strength when q > factor x strength.
  double strength_factor = 1.0;  // [-]
};

struct GuardReport {
  std::string what;        // "non-finite", "runaway motion", "deep overlap", "escaped"
  GlobalId particle = 0;   // the particle concerned
  Vec3 position = Vec3::Zero();
  std::string detail;      // the measured value against its limit, the partner or wall
  std::string suggestion;  // the knob to change
  // One line: "<what> at step N: particle ID at (x, y, z) m: <detail> (<suggestion>)".
  std::string message(std::uint64_t step) const;
};

// The first guard that fails, or nothing. Cost: one pass over the particles, the contact list
// and the wall contacts (no allocation).
std::optional<GuardReport> check_guards(const System& system, const GuardLimits& limits);

}  // namespace demfe::dem
