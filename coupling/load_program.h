// Load programs drive the boundaries of a scene through the stages of a laboratory test
// (DESIGN §6). One is active per scene; it runs in the "boundary_motion" phase of every step.
#pragma once

#include <string>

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
  double initial_height() const { return h0_; }

 private:
  std::size_t top_, bottom_;
  double speed_;
  unsigned ramp_steps_, settle_steps_;
  double target_strain_, h0_;
  unsigned long steps_ = 0;
  double strain_ = 0.0;
  bool finished_ = false;
};

}  // namespace demfe::coupling
