#include "dem/guards.h"

#include <cmath>
#include <sstream>

#include "dem/particle_stress.h"

namespace demfe::dem {

namespace {
// A deep overlap counts only when the net force on the smaller grain is at least this fraction
// of the contact's force: half, so that a grain balanced by its other contacts to better than
// a half of the load is taken as loaded, not driven (check_guards).
constexpr double kBalancedFraction = 0.5;

std::string num(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}
// Octahedral shear stress q [Pa] of particle i from the sphere and wall contact forces of the
// last force computation (as particle_stresses() has it, bonds aside: a cemented grain is not
// exempted by its bonds' load). One pass over the contact lists; called only for an overlap
// beyond the limit.
double contact_octahedral_stress(const System& system, std::size_t i) {
  const ParticleStore& p = system.particles();
  Mat3 stress = Mat3::Zero();
  const auto& pairs = system.pair_list();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (pairs[k].i == i || pairs[k].j == i) add_pair_contact_stress(system, k, i, stress);
  for (const auto& wc : system.wall_contacts())
    if (wc.particle == i) add_contact_stress(stress, wc.arm, wc.force_on_particle, p.radius[i]);
  return octahedral_shear_stress(principal_stresses(stress).values);
}

// True when some particle may fail one of the particle or wall guards of check_guards: one sweep
// with only their cheap first tests, each a superset of its guard's condition (a non-finite
// component makes the sum of all nine non-finite). In a healthy state, nearly every pass, this
// sweep is all the particle and wall guards cost; otherwise check_guards' own loops find and
// report the first fault in their order. Before, those two loops over the particles took about
// three quarters of a pass (perf annotate of apps/scenes/compression_small.prm with the guards
// every step), the pair loop most of the rest.
bool particles_may_fail(const System& system, const GuardLimits& limits) {
  const ParticleStore& p = system.particles();
  const double dt2 = system.time_step() * system.time_step();
  const auto& walls = system.walls();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position[i];
    const Vec3& v = p.velocity[i];
    if (!std::isfinite(x.sum() + v.sum() + p.angular_velocity[i].sum())) return true;
    const double r = p.radius[i];
    const double reach = limits.max_step_travel * r;
    if (v.squaredNorm() * dt2 > reach * reach) return true;
    if (!p.is_grain(i)) continue;
    for (const auto& w : walls.planes) {
      const double d = w.distance(x);
      if (d < -r || r - d > limits.max_overlap * r) return true;
    }
    for (const auto& cy : walls.cylinders) {
      if (x.z() < cy.z_min || x.z() > cy.z_max) continue;
      const double dx = x.x() - cy.center.x(), dy = x.y() - cy.center.y();
      if (dx * dx + dy * dy > (cy.radius + r) * (cy.radius + r)) return true;
    }
  }
  return false;
}
}  // namespace

std::string GuardReport::message(std::uint64_t step) const {
  std::ostringstream s;
  s.precision(6);
  s << what << " at step " << step << ": particle " << particle << " at (" << position.x() << ", " << position.y()
    << ", " << position.z() << ") m: " << detail << " (" << suggestion << ")";
  return s.str();
}

std::optional<GuardReport> check_guards(const System& system, const GuardLimits& limits) {
  const ParticleStore& p = system.particles();
  const double dt = system.time_step();
  auto report = [&](const char* what, std::size_t i, std::string detail, const char* suggestion) {
    GuardReport r;
    r.what = what;
    r.particle = p.global_id[i];
    r.position = p.position[i];
    r.detail = std::move(detail);
    r.suggestion = suggestion;
    return std::optional<GuardReport>(r);
  };
  const bool particles_suspect = particles_may_fail(system, limits);
  for (std::size_t i = 0; particles_suspect && i < p.size(); ++i) {
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() || !p.angular_velocity[i].allFinite())
      return report("non-finite", i, "position, velocity or spin is not finite",
                    "the run became unstable: lower Numerics/time step safety (or Numerics/fixed time step) or Numerics/time "
                    "step update interval");
    // travel = |v| dt / r > limit, compared squared: the guards run every few steps over every
    // particle and pair, and a square root or a hypot per item is most of their cost.
    const double reach = limits.max_step_travel * p.radius[i];
    if (p.velocity[i].squaredNorm() * dt * dt <= reach * reach) continue;
    const double travel = p.velocity[i].norm() * dt / p.radius[i];
    if (travel > limits.max_step_travel)
      return report("runaway motion", i,
                    "speed " + num(p.velocity[i].norm()) + " m/s moves it " + num(travel) +
                        " of its radius per step (limit " + num(limits.max_step_travel) + ")",
                    "kinetic energy is running away: lower Numerics/time step safety (or Numerics/fixed time step), "
                    "raise Numerics/local damping, or release fragment overlaps over more Breakage/fragment release "
                    "steps");
  }
  const bool origins_known = p.has_breakage_arrays();
  const auto& pairs = system.pair_list();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& c = pairs[k];
    // overlap = r_i + r_j - |x_j - x_i| > limit r_min <=> |x_j - x_i| < r_i + r_j - limit r_min,
    // compared squared first: most pairs of the lists are far from it.
    const double r_min = std::min(p.radius[c.i], p.radius[c.j]);
    const double closest = p.radius[c.i] + p.radius[c.j] - limits.max_overlap * r_min;
    if (!(closest > 0.0) || !((p.position[c.j] - p.position[c.i]).squaredNorm() < closest * closest)) continue;
    const double overlap = p.radius[c.i] + p.radius[c.j] - (p.position[c.j] - p.position[c.i]).norm();
    if (!(overlap > limits.max_overlap * r_min)) continue;
    // Pieces of one original grain start inside it, and a fragment inherits its parent's
    // overlaps with the parent's siblings while they are released: exempt.
    if (origins_known && p.origin[c.i] == p.origin[c.j] && (p.generation[c.i] > 0 || p.generation[c.j] > 0))
      continue;
    if (system.pair_released_part(k) > 0.0) continue;  // an overlap being released on purpose
    // A grain loaded beyond its strength breaks at the next breakage check; until then its
    // contacts' overlaps are what the law gives for the load, however deep. Under a chain of
    // large grains at high stress such a grain is a small fragment: one of 39 um carrying the
    // 16.9 N of a chain of 1.6 mm grains at 28 MPa (apps/scenes/oedometer_silica.prm) is pressed
    // U = (F/c)^(2/3) = 0.92 of its radius into its neighbour by Hertz alone (c = 2G sqrt(2R~)/
    // (3(1-nu)), the PFC law), at q ~ 0.9 F/d^2 = 10 GPa against a 37 % strength of 1.3 GPa at
    // its size. Exempt it.
    const std::size_t smaller = p.radius[c.i] <= p.radius[c.j] ? c.i : c.j;
    if (origins_known && std::isfinite(p.strength[smaller]) &&
        contact_octahedral_stress(system, smaller) > limits.strength_factor * p.strength[smaller])
      continue;
    // A grain held in balance by its other contacts carries this contact's force statically:
    // the overlap is the law's answer to a load the packing puts on it, U = (F/c)^(2/3) for
    // Hertz, however deep that is for a small grain between large ones (dust of 12 um between
    // 0.63 mm grains at 26 MPa carries 1.27 N at U = 0.76 r). Grains driven through each other
    // by an unstable step or an impact are not in balance: at the deepest point of an impact
    // the one contact's force is the whole net force, |F_net| = |F_c|. Exempt the grain when
    // |F_net + m g| < kBalancedFraction |F_c|.
    const double contact_force = system.pair_force(k).norm();
    const double net_force = (p.force[smaller] + p.mass[smaller] * system.settings().gravity).norm();
    if (net_force < kBalancedFraction * contact_force) continue;
    const auto [gid_i, gid_j] = system.pair_global_ids(k);
    return report("deep overlap", smaller,
                    "overlaps particle " + std::to_string(p.radius[c.i] <= p.radius[c.j] ? gid_j : gid_i) +
                        " by " + num(overlap / r_min) + " of the smaller radius (limit " + num(limits.max_overlap) +
                        "; radii " + num(r_min) + " and " + num(std::max(p.radius[c.i], p.radius[c.j])) +
                        " m, contact force " + num(contact_force) + " N, net force on it " + num(net_force) +
                        " N)",
                    "contacts too soft for the load or the step too large: raise the contact stiffness, lower "
                    "Numerics/time step safety or the loading rate; fragments of grains split under high stress "
                    "press into their neighbours by about half their radius: raise Numerics/guard overlap");
  }
  const auto& walls = system.walls();
  for (std::size_t i = 0; particles_suspect && i < p.size(); ++i) {
    if (!p.is_grain(i)) continue;  // boundary balls touch no wall (the membrane wraps the platens)
    const Vec3& x = p.position[i];
    const double r = p.radius[i];
    for (const auto& w : walls.planes) {
      const double d = w.distance(x);
      if (d < -r)
        return report("escaped", i, "its centre is " + num(-d) + " m beyond wall '" + w.name + "'",
                      "a wall moved through the grains or they were pushed through: lower the platen speed "
                      "(Oedometer/max platen speed) or Numerics/time step safety, or raise the wall stiffness");
      if (r - d > limits.max_overlap * r)
        return report("deep overlap", i,
                      "overlaps wall '" + w.name + "' by " + num((r - d) / r) + " of its radius (limit " +
                          num(limits.max_overlap) + ")",
                      "the wall is too soft for the load or moves too fast: raise Container/wall normal "
                      "stiffness, lower the platen speed or Numerics/time step safety");
    }
    for (const auto& cy : walls.cylinders) {
      if (x.z() < cy.z_min || x.z() > cy.z_max) continue;
      const double dx = x.x() - cy.center.x(), dy = x.y() - cy.center.y();
      if (dx * dx + dy * dy <= (cy.radius + r) * (cy.radius + r)) continue;
      const double rho = std::hypot(dx, dy);
      if (rho > cy.radius + r)
        return report("escaped", i, "its centre is " + num(rho - cy.radius) + " m outside cylinder '" + cy.name + "'",
                      "grains were pushed through the lateral wall: raise Container/wall normal stiffness or lower "
                      "Numerics/time step safety");
    }
  }
  return std::nullopt;
}

}  // namespace demfe::dem
