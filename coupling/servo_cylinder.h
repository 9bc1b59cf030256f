// The rigid cylinder servo-controlled to the cell pressure: the third lateral boundary of the
// triaxial test (Container/lateral boundary = servo cylinder). The cylinder that held the
// specimen while it was made stays; each step its radius changes at the speed a servo
// (dem/servo.h, the PFC3D wall servo) sets so that the grains' radial stress on it
//   sigma_r = F_r / (2 pi R H)        (F_r: sum of the outward radial contact forces)
// reaches sigma3:  dR/dt = -G (sigma3 - sigma_r),  G = relaxation 2 pi R H / (k_wall dt),
// capped in speed and acceleration. Its friction is Container/wall friction. It cannot bulge:
// the specimen stays a right cylinder, V = pi R^2 H, and no shear band can cross it.
#pragma once

#include <cstddef>
#include <functional>

#include "coupling/load_program.h"
#include "dem/servo.h"
#include "dem/state_archive.h"
#include "dem/system.h"

namespace demfe::coupling {

class ServoCylinderBoundary : public LateralBoundary {
 public:
  // Servo of cylinder wall `cylinder` of `system`, between plane walls `bottom_wall` and
  // `top_wall`; `servo` gives the gain (relaxation), speed and acceleration caps.
  ServoCylinderBoundary(dem::System& system, std::size_t cylinder, std::size_t bottom_wall, std::size_t top_wall,
                        const dem::ServoController& servo);

  void set_cell_pressure(std::function<double(double)> pressure_of_time) override;
  // Sets the cylinder's radial speed for the coming step (the platens do not move it).
  void follow_platens(double bottom_velocity_z, double top_velocity_z) override;
  double volume() const override;
  double measured_radial_stress(double height) const override;
  std::string sigma3_remedy() const override;
  double radius() const;

  // Checkpoint of the servo's running state (its speed); the wall itself is in the system's.
  void save(dem::StateWriter& out) const;
  void load(dem::StateReader& in);

 private:
  double height() const;
  dem::System& system_;
  std::size_t cylinder_, bottom_, top_;
  dem::ServoController servo_;
  std::function<double(double)> pressure_of_time_;
};

}  // namespace demfe::coupling
