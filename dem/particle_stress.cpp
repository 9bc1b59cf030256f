#include "dem/particle_stress.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace demfe::dem {

void add_contact_stress(Mat3& stress, const Vec3& arm, const Vec3& force, double radius) {
  const double volume = 4.0 / 3.0 * M_PI * radius * radius * radius;
  const Mat3 outer = arm * force.transpose();
  stress -= (0.5 / volume) * (outer + outer.transpose());
}

void add_pair_contact_stress(const System& system, std::size_t c, std::size_t particle, Mat3& stress) {
  const ParticleStore& p = system.particles();
  const std::uint32_t i = system.pair_list()[c].i, j = system.pair_list()[c].j;
  // The contact point lies on the line of centres in the middle of the overlap.
  const Vec3 d = p.position[j] - p.position[i];
  const double dist = d.norm();
  if (dist == 0.0) return;
  const Vec3 n = d / dist;
  const double overlap = p.radius[i] + p.radius[j] - dist;
  const Vec3& f = system.pair_force(c);  // on j
  if (particle == i)
    add_contact_stress(stress, (p.radius[i] - 0.5 * overlap) * n, -f, p.radius[i]);
  else
    add_contact_stress(stress, -(p.radius[j] - 0.5 * overlap) * n, f, p.radius[j]);
}

void particle_stresses(const System& system, std::vector<Mat3>& stress,
                       const std::vector<BoundaryContact>& boundary_contacts) {
  if (!system.contact_lists_current())
    throw std::logic_error("particle_stresses: the contact lists are stale; call compute_forces() first");
  const ParticleStore& p = system.particles();
  stress.assign(p.size(), Mat3::Zero());
  const auto& pairs = system.pair_list();
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    if (system.pair_force(c).squaredNorm() == 0.0) continue;
    add_pair_contact_stress(system, c, pairs[c].i, stress[pairs[c].i]);
    add_pair_contact_stress(system, c, pairs[c].j, stress[pairs[c].j]);
  }
  for (const auto& wc : system.wall_contacts())
    if (wc.force_on_particle.squaredNorm() > 0.0)
      add_contact_stress(stress[wc.particle], wc.arm, wc.force_on_particle, p.radius[wc.particle]);
  // Intact bonds act at their contact point (middle of the gap or overlap).
  system.bonds().for_each_load(p, [&](std::size_t ia, std::size_t ib, const Vec3& xc, const Vec3& f) {
    add_contact_stress(stress[ia], xc - p.position[ia], -f, p.radius[ia]);
    add_contact_stress(stress[ib], xc - p.position[ib], f, p.radius[ib]);
  });
  for (const BoundaryContact& bc : boundary_contacts) {
    const std::size_t i = p.index_of(bc.particle);
    if (i == ParticleStore::npos)
      throw std::invalid_argument("particle_stresses: a boundary contact names particle " +
                                  std::to_string(bc.particle) + ", which is not in the store");
    add_contact_stress(stress[i], bc.arm, bc.force, p.radius[i]);
  }
}

PrincipalStresses principal_stresses(const Mat3& stress) {
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(stress);
  // Eigen sorts ascending; the major (most compressive) stress comes first here.
  PrincipalStresses ps;
  for (int k = 0; k < 3; ++k) {
    ps.values(k) = solver.eigenvalues()(2 - k);
    ps.directions.col(k) = solver.eigenvectors().col(2 - k);
  }
  return ps;
}

double octahedral_shear_stress(const Vec3& s) {
  return std::sqrt((s(0) - s(1)) * (s(0) - s(1)) + (s(1) - s(2)) * (s(1) - s(2)) +
                   (s(0) - s(2)) * (s(0) - s(2))) / 3.0;
}

}  // namespace demfe::dem
