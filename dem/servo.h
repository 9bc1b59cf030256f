// Servo control of a wall to a target stress (DESIGN §3 "Walls"; the PFC3D servo mechanism).
//
// Each step the wall's speed towards the particles is set to
//   v = G (sigma_target - sigma),   G = relaxation * A / (k_wall dt),
// where k_wall is the sum of the tangent stiffnesses of the wall's contacts: with relaxation < 1
// the stress error would shrink by that fraction per step if the specimen were a spring of
// stiffness k_wall. The speed is capped at max_speed, its change per step at max_acceleration
// dt (the platen accelerates, travels, and decelerates as the error shrinks), and the wall
// counts as on target when |sigma - sigma_target| <= tolerance |sigma_target|.
//
// A wall that must keep moving to hold its stress (a lateral wall while the specimen dilates)
// lags behind a proportional servo by the error that sets its speed, e = v k dt / (relaxation
// A): for stiff contacts several percent of the target. With integral_steps N_i > 0 the servo
// adds the sum of its proportional speeds over N_i, v_n = G e_n + (1/N_i) sum_j G_j e_j (a PI
// controller with integral time N_i dt), which drives the lag to zero. The integral is a speed,
// so a change of the contact stiffness (grains leaving the wall) does not rescale it; it grows
// only while the speed is below its cap (no wind-up). N_i = 0 is the PFC3D servo.
#pragma once

#include <algorithm>
#include <cmath>

namespace demfe::dem {

struct ServoController {
  double target_stress = 0.0;     // [Pa], compression positive
  double max_speed = 0.1;         // [m/s]
  double max_acceleration = 1e3;  // [m/s^2]
  double relaxation = 0.5;        // [-], fraction of the stress error removed per step
  double tolerance = 0.01;        // [-], relative stress tolerance
  double integral_steps = 0.0;    // N_i [-], integral time in steps; 0: proportional only
  double speed = 0.0;             // current speed towards the particles [m/s]
  double integral_speed = 0.0;    // integral term: sum of the proportional speeds / N_i [m/s]

  // New speed towards the particles for measured stress `sigma` [Pa] on area `area` [m^2] with
  // contact stiffness `stiffness` [N/m], step dt [s].
  double update(double sigma, double area, double stiffness, double dt) {
    const double error = target_stress - sigma;
    double wanted;
    if (stiffness > 0.0) {
      const double proportional = relaxation * area * error / (stiffness * dt);
      if (integral_steps > 0.0 && std::abs(proportional + integral_speed) < max_speed)
        integral_speed += proportional / integral_steps;
      wanted = proportional + integral_speed;
    } else {
      // No contact yet: approach at full speed (or retreat when the target is tension-free).
      wanted = error > 0.0 ? max_speed : (error < 0.0 ? -max_speed : 0.0);
    }
    wanted = std::clamp(wanted, -max_speed, max_speed);
    const double dv = max_acceleration * dt;
    speed = std::clamp(wanted, speed - dv, speed + dv);
    return speed;
  }

  bool on_target(double sigma) const {
    return std::abs(sigma - target_stress) <= tolerance * std::abs(target_stress);
  }
};

}  // namespace demfe::dem
