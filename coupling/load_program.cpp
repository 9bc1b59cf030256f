#include "coupling/load_program.h"

#include <algorithm>
#include <sstream>

namespace demfe::coupling {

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

}  // namespace demfe::coupling
