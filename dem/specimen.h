// Specimen generation (DESIGN §6 "Specimen"): particle sizes for a target voids ratio and the
// radius-expansion procedure that packs them into a cylinder between platens.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dem/measurements.h"
#include "dem/system.h"

namespace demfe::dem {

// Diameters [m] of equal spheres filling solid volume V_s = V/(1+e): the count is rounded and
// the diameter adjusted so that the solid volume is exact.
std::vector<double> monodisperse_diameters(double d0, double container_volume, double voids_ratio);

// Continuous grading: by mass a straight line in log d fixed by d10 and d60 (C_u = d60/d10),
// applied over the whole curve, starting at d_min. Passing fraction
//   P(d) = 0.1 + 0.5 ln(d/d10)/ln(C_u),  so d10 = d_min C_u^0.2, d_max = d_min C_u^2,
// i.e. ln d uniform by mass on [d_min, d_max]; the number density is then proportional to d^-4.
// Diameters are drawn until the solid volume V/(1+e) is reached, then scaled by a common
// factor (within one particle's volume of 1) so that it is exact. Seeded.
std::vector<double> continuous_grading_diameters(double d_min, double uniformity, double container_volume,
                                                 double voids_ratio, std::mt19937_64& rng);

// Diameters [m] read from a text file with header "d_m", one diameter per line, used as given
// (throws std::runtime_error naming the file and line).
std::vector<double> diameters_from_file(const std::string& path);

struct RadiusExpansionSettings {
  double initial_fraction = 0.2;    // particles created at this fraction of their size [-]
  unsigned increments = 100;        // expansion increments [-]
  unsigned cycles_per_increment = 50;  // steps between increments [-]
  double relaxation_ratio = 1e-3;   // final relaxation until the unbalanced-force ratio is below [-]
  unsigned max_relaxation_steps = 20000;
  unsigned max_placement_attempts = 1000;  // random tries per particle [-]
};

struct RadiusExpansionReport {
  std::size_t particles = 0;
  std::uint64_t steps = 0;
  double voids_ratio = 0.0;          // from volumes
  double residual_mean_stress = 0.0; // trace/3 of the average stress tensor [Pa]
  double unbalanced_ratio = 0.0;
};

// Creates the particles (diameters given) at random non-overlapping positions inside the
// cylinder `region` at initial_fraction of their size, then expands them to full size over the
// increments, cycling the system in between, and relaxes. The system must hold the container
// walls; particles use `material`. Throws std::runtime_error when a particle cannot be placed.
RadiusExpansionReport expand_radii(System& system, const std::vector<double>& diameters,
                                   const CylinderRegion& region, int material,
                                   const RadiusExpansionSettings& settings, std::mt19937_64& rng);

// Cycles until the unbalanced-force ratio falls below `ratio` (at least `min_steps`) or
// max_steps pass; returns the steps taken.
std::uint64_t relax(System& system, double ratio, std::uint64_t max_steps, std::uint64_t min_steps = 100);

// Packing files: CSV with header "x_m,y_m,z_m,r_m", one particle per line (SI units).
struct PackedSphere {
  Vec3 position;
  double radius;
};
std::vector<PackedSphere> read_packing(const std::string& path);
void write_packing(const std::string& path, const ParticleStore& p);

}  // namespace demfe::dem
