// Contact laws (DESIGN §3 "Contact laws"), used for sphere–sphere and sphere–wall alike.
//
// A law is a small value type: `pair` combines two materials, `prepare` turns that and the
// effective radius into per-contact Coefficients (cached in the contact list at each rebuild),
// `respond` gives force and stiffnesses at an overlap. The force loop is a template on the law
// type, so the law is chosen once per loop (std::visit on ContactLaw) and there is no virtual call
// per contact. To add a law: write a struct with the members of LinearSpring, add it to the
// ContactLaw variant and to contact_law_names().
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "dem/material.h"
#include "dem/types.h"

namespace demfe::dem {

// Overlap-independent coefficients of one contact (law-specific meaning, see each law).
struct Coefficients {
  double normal = 0.0;
  double shear = 0.0;
};

// Normal response of a contact at overlap U > 0.
struct NormalResponse {
  double force = 0.0;              // F_n [N], compressive positive
  double tangent_stiffness = 0.0;  // dF_n/dU [N/m], used for the critical time step
  double shear_stiffness = 0.0;    // k_s [N/m] for the incremental shear update
  double strain_energy = 0.0;      // elastic energy stored in the normal spring [J]
};

// Linear springs: K_n = k_nA k_nB/(k_nA + k_nB), same for k_s; F_n = K_n U (PFC3D linear model).
struct LinearSpring {
  static constexpr const char* name = "linear";
  struct PairConstants {
    double kn = 0.0;  // series normal stiffness [N/m]
    double ks = 0.0;  // series shear stiffness [N/m]
  };
  static PairConstants pair(const Material& a, const Material& b) {
    return {a.normal_stiffness * b.normal_stiffness / (a.normal_stiffness + b.normal_stiffness),
            a.shear_stiffness * b.shear_stiffness / (a.shear_stiffness + b.shear_stiffness)};
  }
  // A rigid wall has the wall material's own stiffness in series with the ball's.
  static PairConstants wall_pair(const Material& ball, const Material& wall) {
    return pair(ball, wall);
  }
  // Everything of a contact that does not change with the overlap, prepared once per pair.
  static Coefficients prepare(const PairConstants& c, double /*r_eff*/) { return {c.kn, c.ks}; }
  static NormalResponse respond(const Coefficients& c, double overlap) {
    NormalResponse r;
    r.force = c.normal * overlap;
    r.tangent_stiffness = c.normal;
    r.shear_stiffness = c.shear;
    r.strain_energy = 0.5 * c.normal * overlap * overlap;
    return r;
  }
};

// Hertz–Mindlin as in PFC3D (Itasca 2005):
//   K_n = 2<G> sqrt(2 R~) / (3 (1 - <nu>)) sqrt(U),  F_n = K_n U,  tangent k_n = 1.5 K_n,
//   k_s = 2 (<G>^2 3 (1 - <nu>) R~)^(1/3) / (2 - <nu>) |F_n|^(1/3),
//   R~ = 2 R_A R_B / (R_A + R_B) for two balls, R~ = R for ball–wall (ball's G and nu).
// For two equal spheres this is exactly Hertz's F = (4/3) E* sqrt(R*) U^(3/2).
struct HertzMindlin {
  static constexpr const char* name = "hertz_mindlin";
  struct PairConstants {
    double shear_modulus = 0.0;  // <G> [Pa]
    double poisson_ratio = 0.0;  // <nu> [-]
  };
  static PairConstants pair(const Material& a, const Material& b) {
    return {0.5 * (a.shear_modulus + b.shear_modulus), 0.5 * (a.poisson_ratio + b.poisson_ratio)};
  }
  static PairConstants wall_pair(const Material& ball, const Material& /*wall*/) {
    return {ball.shear_modulus, ball.poisson_ratio};
  }
  // With c = 2<G> sqrt(2 R~)/(3(1 - <nu>)):  F_n = c U^(3/2), k_n = 1.5 c U^(1/2), and since
  // |F_n|^(1/3) = c^(1/3) U^(1/2),  k_s = c_s U^(1/2) with
  // c_s = 2 (<G>^2 3 (1 - <nu>) R~)^(1/3) c^(1/3) / (2 - <nu>): one square root per contact.
  static Coefficients prepare(const PairConstants& pc, double r_eff) {
    const double G = pc.shear_modulus, nu = pc.poisson_ratio;
    const double c = 2.0 * G * std::sqrt(2.0 * r_eff) / (3.0 * (1.0 - nu));
    const double cs = 2.0 * std::cbrt(G * G * 3.0 * (1.0 - nu) * r_eff) * std::cbrt(c) / (2.0 - nu);
    return {c, cs};
  }
  static NormalResponse respond(const Coefficients& c, double overlap) {
    const double sqrt_u = std::sqrt(overlap);
    NormalResponse r;
    r.force = c.normal * sqrt_u * overlap;
    r.tangent_stiffness = 1.5 * c.normal * sqrt_u;
    r.shear_stiffness = c.shear * sqrt_u;
    r.strain_energy = 0.4 * r.force * overlap;  // integral of c U^(3/2) dU = (2/5) F U
    return r;
  }
};

using ContactLaw = std::variant<LinearSpring, HertzMindlin>;

inline std::vector<std::string> contact_law_names() {
  return {LinearSpring::name, HertzMindlin::name};
}

inline ContactLaw make_contact_law(const std::string& name) {
  if (name == LinearSpring::name) return LinearSpring{};
  if (name == HertzMindlin::name) return HertzMindlin{};
  throw std::invalid_argument("unknown contact law '" + name + "'");
}

// Effective radius R~ of a ball pair as defined by the PFC Hertz model.
inline double pfc_effective_radius(double ra, double rb) { return 2.0 * ra * rb / (ra + rb); }

// Everything a contact needs besides its law constants.
struct ContactKinematics {
  Vec3 normal;             // unit normal pointing from body A to body B
  double overlap;          // U > 0 [m]
  Vec3 relative_velocity;  // velocity of B minus velocity of A at the contact point [m/s]
  double mass_eff;         // m_A m_B/(m_A + m_B) (or m_B against a wall) [kg]
  double friction;         // Coulomb coefficient of the pair
};

struct ContactResult {
  Vec3 force_on_b = Vec3::Zero();  // force on B [N]; A receives the opposite
  double tangent_stiffness = 0.0;  // for the time step [N/m]
  double shear_stiffness = 0.0;    // [N/m]
  double strain_energy = 0.0;      // normal + shear spring energy [J]
  double slip_dissipation = 0.0;   // energy dissipated by Coulomb sliding in this step [J]
  double viscous_dissipation = 0.0;  // energy dissipated by viscous contact damping [J]
};

// Resolves one contact for one step of length dt. `shear_force` is the contact's history
// (force on B), updated in place:
//   1. rotate the old shear force into the current contact plane, keeping its magnitude;
//   2. add the increment  dF_s = -k_s dU_s,  dU_s = V_s dt  (V_s: tangential relative velocity);
//   3. cap at the Coulomb limit  |F_s| <= mu F_n  (sliding).
// Optional viscous dashpots (critical ratio beta): F_d = -2 beta sqrt(m k) V in normal and shear.
// with_energy = false skips the strain energy and the dissipations (left zero), which only the
// energy accounting reads.
template <class Law, bool with_energy = true>
[[gnu::always_inline]] inline ContactResult resolve_contact(const Coefficients& coefficients, const ContactKinematics& k,
                                     double dt, double viscous_ratio, Vec3& shear_force) {
  ContactResult out;
  const NormalResponse nr = Law::respond(coefficients, k.overlap);
  const Vec3& n = k.normal;

  // 1. Rotate the history into the new plane (remove the normal part, restore the magnitude).
  //    Squared norms keep this at one square root.
  const double old_sq = shear_force.squaredNorm();
  if (old_sq > 0.0) {
    shear_force -= shear_force.dot(n) * n;
    const double new_sq = shear_force.squaredNorm();
    if (new_sq > 0.0)
      shear_force *= std::sqrt(old_sq / new_sq);
    else
      shear_force.setZero();
  }
  // 2. Incremental shear.
  const double vn = k.relative_velocity.dot(n);
  const Vec3 vs = k.relative_velocity - vn * n;
  shear_force -= nr.shear_stiffness * dt * vs;
  // 3. Coulomb limit (compared squared; the square root only when sliding).
  const double limit = k.friction * nr.force;
  const double mag_sq = shear_force.squaredNorm();
  if (mag_sq > limit * limit) {
    const double mag = std::sqrt(mag_sq);
    if (with_energy && nr.shear_stiffness > 0.0)
      out.slip_dissipation = limit * (mag - limit) / nr.shear_stiffness;
    shear_force *= limit / mag;
  }

  // Normal force on B points along +n (repulsion, B is pushed away from A).
  double fn = nr.force;
  Vec3 fs_damp = Vec3::Zero();
  if (viscous_ratio > 0.0) {
    const double cn = 2.0 * viscous_ratio * std::sqrt(k.mass_eff * nr.tangent_stiffness);
    const double cs = 2.0 * viscous_ratio * std::sqrt(k.mass_eff * nr.shear_stiffness);
    // A dashpot may not pull the bodies together: the total normal force stays compressive.
    const double fdn = std::max(-cn * vn, -fn);
    fn += fdn;
    fs_damp = -cs * vs;
    if (with_energy) out.viscous_dissipation = -(fdn * vn + fs_damp.dot(vs)) * dt;
  }
  out.force_on_b = fn * n + shear_force + fs_damp;
  out.tangent_stiffness = nr.tangent_stiffness;
  out.shear_stiffness = nr.shear_stiffness;
  if (with_energy) {
    out.strain_energy = nr.strain_energy;
    if (nr.shear_stiffness > 0.0)
      out.strain_energy += 0.5 * shear_force.squaredNorm() / nr.shear_stiffness;
  }
  return out;
}

}  // namespace demfe::dem
