#include "coupling/servo_cylinder.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace demfe::coupling {

ServoCylinderBoundary::ServoCylinderBoundary(dem::System& system, std::size_t cylinder, std::size_t bottom_wall,
                                             std::size_t top_wall, const dem::ServoController& servo)
    : system_(system), cylinder_(cylinder), bottom_(bottom_wall), top_(top_wall), servo_(servo) {
  if (cylinder_ >= system_.walls().cylinders.size())
    throw std::invalid_argument("servo cylinder: the system has no cylinder wall " + std::to_string(cylinder_));
}

void ServoCylinderBoundary::set_cell_pressure(std::function<double(double)> pressure_of_time) {
  pressure_of_time_ = std::move(pressure_of_time);
}

double ServoCylinderBoundary::height() const {
  const auto& planes = system_.walls().planes;
  return planes[top_].point.z() - planes[bottom_].point.z();
}

double ServoCylinderBoundary::radius() const { return system_.walls().cylinders[cylinder_].radius; }

double ServoCylinderBoundary::volume() const { return M_PI * radius() * radius() * height(); }

std::string ServoCylinderBoundary::sigma3_remedy() const {
  std::ostringstream m;
  m << "the servo cylinder moves at most Container/servo cylinder max speed = " << servo_.max_speed
    << " m/s: raise it or lower Triaxial/shear speed";
  return m.str();
}

double ServoCylinderBoundary::measured_radial_stress(double height) const {
  const auto& c = system_.walls().cylinders[cylinder_];
  return c.radial_force / (2.0 * M_PI * c.radius * height);
}

void ServoCylinderBoundary::follow_platens(double, double) {
  auto& c = system_.walls().cylinders[cylinder_];
  const double h = height();
  servo_.target_stress = pressure_of_time_ ? pressure_of_time_(system_.time()) : 0.0;
  // The servo's speed is towards the grains, i.e. inwards: dR/dt = -speed.
  const double speed =
      servo_.update(measured_radial_stress(h), 2.0 * M_PI * c.radius * h, c.stiffness, system_.time_step());
  c.radial_velocity = -speed;
}

void ServoCylinderBoundary::save(dem::StateWriter& out) const {
  out.section("servo cylinder");
  out.put(servo_);
}

void ServoCylinderBoundary::load(dem::StateReader& in) {
  in.section("servo cylinder");
  in.get(servo_);
}

}  // namespace demfe::coupling
